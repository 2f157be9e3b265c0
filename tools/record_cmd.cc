// `roverloop record SCENARIO --out DIR`: synthetic Mars video with exact ground truth. The
// rover drives (navigator or drive.script) while every camera frame is written with its depth,
// instance ids, flow from the previous frame, pose, the true FOE and rock TTCs, in the formats
// the field reads. --vary and --seeds make one sequence per combination, with an index.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sim/episode.h"
#include "sim/scenario_file.h"
#include "tools/cli_checks.h"
#include "tools/commands.h"
#include "tools/episode_io.h"
#include "tools/input_error.h"
#include "tools/output_file.h"
#include "tools/python_policy.h"
#include "tools/run_status.h"
#include "tools/scenario_io.h"
#include "tools/sequence_writer.h"
#include "tools/sweep.h"

namespace roverloop {
namespace fs = std::filesystem;

namespace {

struct RecordOptions {
  std::string scenario = "scenarios/default.yaml";
  std::vector<std::string> set, vary;
  std::string out = "runs/record";
  std::string seeds;   // "0..4" or "1,5,9"; empty: the scenario's seed
  std::string preset;  // webcam or hazcam
  double duration_s = 0;
  int frames = 0;
  bool npy = false, no_video = false;
};

// "a,b,c" -> the values, as strings; throws InputError naming the option.
std::vector<std::string> parse_values(const std::string& opt, const std::string& text) {
  std::vector<std::string> v;
  std::stringstream ss(text);
  for (std::string x; std::getline(ss, x, ',');)
    if (!x.empty()) v.push_back(x);
  if (v.empty()) throw InputError(opt + " '" + text + "': no values");
  return v;
}

std::vector<std::string> preset_overrides(const std::string& p) {
  if (p.empty() || p == "webcam")  // the paper's webcam (docs/domain.md section 4)
    return p.empty() ? std::vector<std::string>{}
                     : std::vector<std::string>{"camera.width_px=352", "camera.height_px=280",
                                                "camera.hfov_deg=50", "camera.fps=7"};
  if (p == "hazcam")  // MER Hazcam-like: 124 deg over 1024 px (2.1 mrad/px)
    return {"camera.width_px=1024", "camera.height_px=1024", "camera.hfov_deg=124"};
  if (p == "hazcam-half")  // the same optics downscaled to 512 x 512
    return {"camera.width_px=512", "camera.height_px=512", "camera.hfov_deg=124"};
  throw InputError("--preset " + p + ": use webcam, hazcam or hazcam-half");
}

// The preset's, then --set, then --duration (so the scenario's range for limits.max_time_s
// applies to it too)
std::vector<std::string> base_overrides(const RecordOptions& o) {
  std::vector<std::string> set = preset_overrides(o.preset);
  set.insert(set.end(), o.set.begin(), o.set.end());
  if (o.duration_s > 0) {
    std::ostringstream d;
    d.precision(17);
    d << "limits.max_time_s=" << o.duration_s;
    set.push_back(d.str());
  }
  return set;
}

void write_rocks_csv(const fs::path& path, const sim::World& w) {
  std::ostringstream f;
  f << "id,x_m,y_m,z_m,diameter_m,height_m,angular,explicit\n";
  for (const sim::Rock& r : w.rocks())
    f << r.id << ',' << r.base.x() << ',' << r.base.y() << ',' << r.base.z() << ',' << r.diameter_m
      << ',' << r.height_m << ',' << r.angular << ',' << r.explicit_rock << '\n';
  write_file(path.string(), f.str());
}

// The inside of a quoted CSV field: its quotes doubled (RFC 4180).
std::string csv_quoted(const std::string& s) {
  std::string q;
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q;
}

struct Sequence {
  std::vector<std::string> overrides;  // from --vary and --seeds
  fs::path dir;
};

// What a recording writes into its folder (meta.json first: it says whether the rest is whole),
// and the folders of the sequences of --vary and --seeds.
const std::vector<std::string> kRecordOutputs = {"meta.json",
                                                 "frames",
                                                 "rgb",
                                                 "gray",
                                                 "depth",
                                                 "depth_npy",
                                                 "instances",
                                                 "flow",
                                                 "flow_valid",
                                                 "poses.txt",
                                                 "foe_ttc.csv",
                                                 "camera.yaml",
                                                 "contact_sheet.png",
                                                 "video.mp4",
                                                 "video.avi",
                                                 "video.part.mp4",
                                                 "video.part.avi",
                                                 "trajectory.csv",
                                                 "rocks.csv",
                                                 "index.json",
                                                 "index.csv"};
const char* const kSequenceFolders = "seq_[0-9]{4}";

// What each file of a sequence holds, in words, for meta.json.
nlohmann::json conventions() {
  return {
      {"frames", "frames/NNNNNN.png: 8-bit RGB as the camera saw it, sensor noise included"},
      {"depth", "depth/NNNNNN.png: 16-bit, millimetres along the optical axis, 0 = no surface"},
      {"flow",
       "flow/NNNNNN.flo (Middlebury, cv::readOpticalFlow): at each pixel of frame t-1, its "
       "position in frame t minus its position in frame t-1, in pixels, x right, y down; "
       "unknown flow is 1e10 and flow_valid/NNNNNN.png is 0 there (occluded, sky, out of view)"},
      {"instances",
       "instances/NNNNNN.png: 16-bit ids, terrain 0, rocks 1..n (rocks.csv), rover "
       "60000, sky 65535"},
      {"poses",
       "poses.txt: TUM 'timestamp tx ty tz qx qy qz qw', camera in world; camera "
       "frame x right, y down, z forward; world z up"},
      {"foe_ttc",
       "foe_ttc.csv: true FOE of the camera translation since the previous frame "
       "(px) and each visible rock's true TTC (median over its pixels, s)"}};
}

nlohmann::json record_one(const RecordOptions& o, const Sequence& q, bool tty) {
  std::vector<std::string> set = base_overrides(o);
  set.insert(set.end(), q.overrides.begin(), q.overrides.end());
  sim::Scenario sc = load_scenario(o.scenario, set, true);
  std::unique_ptr<SequenceWriter> seq;
  SequenceOptions so;
  so.rgb_dir = "frames";
  so.gray = false;
  so.video = !o.no_video;
  so.npy_depth = o.npy;
  so.fps = sc.camera.fps;
  so.expected_frames =
      o.frames > 0 ? o.frames : static_cast<int>(sc.limits.max_time_s * sc.camera.fps);
  int written = 0;
  sim::Scorecard score(sc);  // every recording says how trackable its frames are
  auto observer = [&](const sim::FrameView& v) {
    score.add(v);
    if (!seq) {
      seq = std::make_unique<SequenceWriter>(q.dir.string(), v.K, so);
      write_rocks_csv(q.dir / "rocks.csv", v.world);
    }
    seq->add(v.row.t_s, v.image, v.X_WC);
    ++written;
    if (tty && written % 10 == 0)
      std::fprintf(stderr, "\rrecord: %s  frame %d  t %.1f s", q.dir.filename().c_str(), written,
                   v.row.t_s);
    return (o.frames <= 0 || written < o.frames) && stop_signal() == 0;
  };
  sim::EpisodeResult res;
  std::unique_ptr<PythonPolicy> keep;
  try {
    res = sim::run_episode(sc, observer, {}, sim::Renderer::Outputs::kGroundTruth,
                           python_policy(sc, o.scenario, keep));
  } catch (const InputError&) {  // names its file already (the Python driver, the outputs)
    throw;
  } catch (const std::exception& e) {
    throw InputError(o.scenario + ": " + e.what());
  }
  if (tty) std::fprintf(stderr, "\n");
  // stopped by SIGINT or SIGTERM (not by --frames, nor with its last frame): interrupted
  const bool by_observer = res.cause.rfind("the observer ended", 0) == 0;  // (sim/episode.cc)
  const int stopped_by = by_observer && !(o.frames > 0 && written >= o.frames) ? stop_signal() : 0;
  if (stopped_by) {
    res.outcome = "interrupted";
    res.cause = std::string("interrupted by ") + signal_name(stopped_by) + " after " +
                std::to_string(written) + " frames";
  }
  if (seq) seq->finish();
  write_trajectory_csv((q.dir / "trajectory.csv").string(), res.trajectory);
  const sim::Intrinsics K = sim::Intrinsics::from(sc.camera);
  nlohmann::json meta;
  meta["scenario_file"] = o.scenario;
  meta["overrides"] = set;
  meta["seed"] = sc.seed;
  meta["scenario"] = sim::dump_scenario(sc);
  meta["scenario_hash"] = scenario_hash(sc);
  meta["versions"] = library_versions(res.gl_info);
  meta["frames"] = written;
  meta["duration_s"] = res.end_time_s;
  meta["outcome"] = res.outcome;
  meta["cause"] = res.cause;
  meta["status"] = stopped_by ? kStatusInterrupted : kStatusComplete;
  if (stopped_by) meta["interrupted_by"] = signal_name(stopped_by);
  meta["score"] = score_json(score.summary(res.metrics.distance_m));
  meta["camera"] = {{"width", K.width}, {"height", K.height}, {"fx", K.fx},
                    {"fy", K.fy},       {"cx", K.cx},         {"cy", K.cy},
                    {"k1", K.k1},       {"k2", K.k2},         {"fps", sc.camera.fps}};
  meta["conventions"] = conventions();
  write_json((q.dir / "meta.json").string(), meta);
  return {{"dir", q.dir.filename().string()},
          {"overrides", q.overrides},
          {"seed", sc.seed},
          {"frames", written},
          {"outcome", res.outcome},
          {"status", meta["status"]},
          {"duration_s", res.end_time_s},
          {"wall_s", res.timing.wall_s},
          {"score", meta["score"]}};
}

// The sequences: the product of every --vary axis and the seeds, each as --set overrides, each
// loaded before anything is written.
std::vector<Sequence> plan_sequences(const RecordOptions& o) {
  std::vector<Overrides> combos{{}};
  auto axis = [&](const std::string& path, const std::vector<std::string>& values) {
    std::vector<Overrides> a;
    for (const std::string& v : values) a.push_back({{path, v}});
    extend_product(combos, a);
  };
  for (const std::string& v : o.vary) {
    const size_t eq = v.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError("--vary '" + v + "': give path.to.field=v1,v2,...");
    axis(v.substr(0, eq), parse_values("--vary " + v.substr(0, eq), v.substr(eq + 1)));
  }
  if (!o.seeds.empty()) {  // a range A..B as in sweep files, or a list, as sweep --seeds
    std::vector<std::string> seeds;
    for (int sd : parse_seed_option(o.seeds, "--seeds")) seeds.push_back(std::to_string(sd));
    axis("seed", seeds);
  }
  // as --set overrides
  std::vector<std::vector<std::string>> sets;
  for (const Overrides& c : combos) {
    sets.emplace_back();
    for (const auto& [p, val] : c) sets.back().push_back(p + "=" + val);
  }
  // every combination loads before anything is written
  for (const auto& c : sets) {
    std::vector<std::string> set = base_overrides(o);
    set.insert(set.end(), c.begin(), c.end());
    load_scenario(o.scenario, set, true);
  }
  std::vector<Sequence> seqs;
  for (size_t i = 0; i < sets.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "seq_%04zu", i);
    seqs.push_back({sets[i], sets.size() == 1 ? fs::path(o.out) : fs::path(o.out) / name});
  }
  return seqs;
}

// `current_dir` is the folder being written (so that an error marks it failed).
int run_record(const RecordOptions& o, std::string& current_dir) {
  if (o.frames < 0) throw InputError("--frames must be 0 (no limit) or more");
  const std::vector<Sequence> seqs = plan_sequences(o);
  refuse_other_outputs(o.out, "record", {kEpisodeFolder});
  // an earlier recording's frames, sequences or video would pass for this one's
  const int removed = remove_earlier_outputs(o.out, kRecordOutputs, kSequenceFolders);
  if (removed)
    std::fprintf(stderr,
                 "record: removed %d file(s) and folder(s) of an earlier recording from %s\n",
                 removed, o.out.c_str());
  install_stop_handlers();  // SIGINT, SIGTERM: the sequence ends after the frame under way
  const bool tty = isatty(fileno(stderr));
  nlohmann::json index = nlohmann::json::array();
  for (size_t i = 0; i < seqs.size() && stop_signal() == 0; ++i) {
    make_output_folder(seqs[i].dir.string());
    current_dir = seqs[i].dir.string();
    if (seqs.size() > 1)
      std::fprintf(stderr, "record: sequence %zu/%zu %s\n", i + 1, seqs.size(),
                   nlohmann::json(seqs[i].overrides).dump().c_str());
    index.push_back(record_one(o, seqs[i], tty));
    const nlohmann::json& e = index.back();
    const int n = e["frames"];
    const double wall = e["wall_s"];
    std::printf("%s: %d frames in %.1f s (%.1f frames/s, world and renderer set-up included), %s\n",
                seqs[i].dir.string().c_str(), n, wall, wall > 0 ? n / wall : 0.0,
                e["outcome"].get<std::string>().c_str());
    if (seqs.size() == 1) print_score(e["score"]);
  }
  if (seqs.size() > 1) {
    write_json((fs::path(o.out) / "index.json").string(), index);
    std::ostringstream csv;
    csv << "dir,seed,frames,outcome,overrides\n";
    for (const auto& e : index)
      csv << e["dir"].get<std::string>() << ',' << e["seed"] << ',' << e["frames"] << ','
          << e["outcome"].get<std::string>() << ",\"" << csv_quoted(e["overrides"].dump())
          << "\"\n";
    write_file((fs::path(o.out) / "index.csv").string(), csv.str());
  }
  if (stop_signal()) {
    std::printf(
        "interrupted by %s: %zu of %zu sequence(s) recorded, the last one up to its "
        "frame under way (meta.json status: interrupted)\n",
        signal_name(stop_signal()), index.size(), seqs.size());
    return kInterruptedStatusBase + stop_signal();
  }
  return 0;
}

}  // namespace

void add_record_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<RecordOptions>();
  CLI::App* c = app.add_subcommand(
      "record",
      "Record synthetic Mars video with ground truth (depth, flow, ids, poses, FOE, TTC)");
  c->add_option("scenario", o->scenario, "scenario file")->capture_default_str();
  c->add_option("--set", o->set, "override a field: path.to.field=value (repeatable)");
  c->add_option("--out", o->out, "output folder")->capture_default_str();
  c->add_option("--duration", o->duration_s, "simulated seconds (default: limits.max_time_s)")
      ->check(finite_positive());
  c->add_option("--frames", o->frames, "stop after this many frames (0 = no limit)")
      ->check(finite_in(0, std::numeric_limits<int>::max()));
  c->add_option("--vary", o->vary,
                "one sequence per value: path.to.field=v1,v2,... (repeatable, combined)");
  c->add_option("--seeds", o->seeds, "seeds, A..B or a,b,c (one sequence each)");
  c->add_option("--preset", o->preset,
                "camera preset: webcam, hazcam (1024 px, 124 deg), hazcam-half");
  c->add_flag("--npy", o->npy, "also write depth as float32 NumPy .npy (metres)");
  c->add_flag("--no-video", o->no_video, "do not write video.mp4");
  c->callback([o, &exit_code] {
    std::string current_dir;
    try {
      exit_code = run_record(*o, current_dir);
    } catch (const std::exception& e) {
      if (!current_dir.empty())
        mark_failed((fs::path(current_dir) / "meta.json").string(), e.what());
      throw;
    }
  });
}

}  // namespace roverloop
