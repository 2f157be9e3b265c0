// `roverloop sweep SPEC --out DIR`: obstacle-avoidance success rates across parameters.
// `roverloop sweep merge DIR... --out DIR`: one summary from the shards of one sweep.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <thread>
#include <tuple>

#include "tools/cli_checks.h"
#include "tools/commands.h"
#include "tools/episode_io.h"
#include "tools/episode_runner.h"
#include "tools/input_error.h"
#include "tools/output_file.h"
#include "tools/scenario_io.h"
#include "tools/subprocess.h"
#include "tools/sweep.h"
#include "tools/sweep_records.h"

namespace roverloop {
namespace fs = std::filesystem;

namespace {

struct SweepOptions {
  static constexpr double kMinMemoryLimitMb = 256;       // less: no episode can start
  static constexpr double kMaxMemoryLimitMb = 16 << 20;  // 16 TiB
  std::string spec;
  std::string out;
  int jobs = 0;  // 0: one per core; 1 .. kMaxJobs
  bool resume = false, plan = false;
  bool no_bake_cache = false;  // each episode bakes its light (else one world's share it)
  std::string shard = "0/1";
  double memory_limit_mb = 4096;  // 0: none; else kMinMemoryLimitMb .. kMaxMemoryLimitMb
  std::string launcher;           // a command each episode runs under
  SweepCli cli;                   // --set and --seeds
  std::vector<std::string> merge_dirs;
};

std::pair<int, int> parse_shard(const std::string& s) {
  int i = -1, n = -1;
  char slash = 0;
  std::istringstream in(s);
  in >> i >> slash >> n;
  if (!in || slash != '/' || n < 1 || i < 0 || i >= n || !in.eof())
    throw InputError("--shard " + s + ": give I/N with 0 <= I < N, e.g. --shard 3/8");
  return {i, n};
}

// The checked records of a sweep's episodes.jsonl (tools/sweep_records.h); what was dropped is
// said on stderr.
std::vector<nlohmann::json> read_records(const SweepSpec& spec, const fs::path& p, bool repair) {
  const EpisodeLog log = read_episode_log(p, repair);
  check_episode_log(spec, log, p.string());
  if (log.duplicates)
    std::fprintf(stderr, "sweep: %s: %zu duplicated record(s) dropped%s\n", p.c_str(),
                 log.duplicates, repair ? " from the file" : "");
  if (log.torn_bytes)
    std::fprintf(stderr, "sweep: %s: an unfinished last line (%zu bytes) %s\n", p.c_str(),
                 log.torn_bytes, repair ? "cut off" : "ignored");
  return log.records;
}

// Appends one line and makes it durable before the next episode counts as done.
void append_durably(const fs::path& p, const nlohmann::json& j) {
  const std::string line = j.dump() + "\n";
  const int fd = open(p.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) throw InputError(p.string() + ": cannot append");
  const bool ok = write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
  fsync(fd);
  close(fd);
  if (!ok) throw InputError(p.string() + ": write failed (disk full?)");
}

std::string python() { return fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3"; }

// The summary, its table and its plots; the exit status: 1 when an episode did not run to an
// outcome (said under the table), else 0.
int finish(const SweepSpec& spec, const fs::path& dir, const std::vector<nlohmann::json>& recs) {
  write_file((dir / "summary.csv").string(), summary_csv(spec, recs));
  std::cout << summary_table(spec, recs);
  const std::string unfinished = unfinished_note(recs);
  std::cout << unfinished;
  const std::string script = std::string(ROVERLOOP_SOURCE_DIR) + "/tools/sweep_plot.py";
  const std::string cmd =
      python() + " " + script + " " + (dir / "summary.csv").string() + " " + dir.string() + " 2>&1";
  const int st = std::system(cmd.c_str());
  std::printf("wrote %s/summary.csv%s\n", dir.c_str(),
              st == 0 ? ", success_rate.png, outcomes.png"
                      : " (no plots: python3-matplotlib is missing; apt-get install "
                        "python3-matplotlib)");
  return unfinished.empty() ? 0 : 1;
}

// The episode folders of `n` of the sweep's `all` episodes, MB at most (SweepSpec::log_mb).
double log_mb(const SweepSpec& spec, size_t n, size_t all) {
  return spec.log_mb * static_cast<double>(n) / static_cast<double>(std::max<size_t>(1, all));
}

// "850 MB", "21.1 GB"
std::string size_text(double mb) {
  char b[32];
  if (mb < 1000)
    std::snprintf(b, sizeof b, "%.0f MB", mb);
  else
    std::snprintf(b, sizeof b, "%.1f GB", mb / 1000);
  return b;
}

void print_plan(const SweepSpec& spec, size_t all, size_t mine, int shard, int shards, int jobs) {
  // closed loop on this machine: ~12x real time per core (docs/benchmarks.md)
  const double est_s = static_cast<double>(mine) * spec.max_time_s / 12.0 / jobs;
  std::printf("sweep %s (%s): %zu configurations x %zu seeds = %zu episodes", spec.name.c_str(),
              spec.hash.c_str(), spec.configs.size(), spec.seeds.size(), all);
  if (shards > 1) std::printf(", shard %d/%d: %zu", shard, shards, mine);
  std::printf(
      "\nat most %.0f s per episode of simulated time; estimate <= %.1f min with %d jobs "
      "at ~12x real time per core (episodes that end early take less)\n",
      spec.max_time_s, est_s / 60, jobs);
  std::printf(
      "each episode keeps its folder (its perception log, map and trajectory): at most "
      "about %s in all\n",
      size_text(log_mb(spec, mine, all)).c_str());
}

// A sweep whose episode folders may not fit on the output's disk says so before it runs (it runs
// all the same: most episodes end before their limit).
void warn_if_short_of_space(const SweepSpec& spec, const fs::path& dir, size_t to_run, size_t all) {
  std::error_code ec;
  const fs::space_info space = fs::space(dir, ec);
  const double need_mb = log_mb(spec, to_run, all);
  const double free_mb = static_cast<double>(space.available) / 1e6;
  if (ec || need_mb <= free_mb) return;
  std::fprintf(stderr,
               "sweep: warning: each episode keeps its perception log, up to about %s for these "
               "%zu episodes (%.0f MB per simulated minute with vision, %.0f with the oracle), "
               "and %s has %s free; if it fills, the episodes after that fail, and --resume runs "
               "them again once there is room\n",
               size_text(need_mb).c_str(), to_run, SweepSpec::kLogMbPerMin,
               SweepSpec::kOracleLogMbPerMin, dir.c_str(), size_text(free_mb).c_str());
}

// The output folder checked to be this sweep's (or new) and labelled with it; returns the
// results it already holds, each checked against the sweep as it is now.
std::vector<nlohmann::json> open_output(const SweepOptions& o, const SweepSpec& spec, int shard,
                                        int shards, size_t all) {
  if (o.out.empty()) throw InputError("--out DIR is required (where episodes.jsonl goes)");
  const fs::path dir(o.out);
  const fs::path meta = dir / "sweep.json", log = dir / "episodes.jsonl";
  nlohmann::json identity = {{"name", spec.name}, {"file", fs::absolute(spec.file).string()},
                             {"hash", spec.hash}, {"shard", shard},
                             {"shards", shards},  {"episodes", all}};
  if (!spec.cli.set.empty()) identity["set"] = spec.cli.set;  // for merge to load it again
  if (!spec.cli.seeds.empty()) identity["seeds"] = spec.cli.seeds;
  if (fs::exists(meta)) {
    std::ifstream in(meta);
    const nlohmann::json old = nlohmann::json::parse(in);
    if (old["hash"] != spec.hash || old["shard"] != shard || old["shards"] != shards)
      throw InputError(o.out + " holds another sweep or shard (" + old["file"].get<std::string>() +
                       ", shard " + std::to_string(old["shard"].get<int>()) + "/" +
                       std::to_string(old["shards"].get<int>()) + "); choose another --out");
  }
  if (!o.resume && fs::exists(log) && fs::file_size(log) > 0)
    throw InputError(o.out +
                     " already has results: add --resume to finish it, or choose "
                     "another --out");
  // checked before this folder is labelled with the sweep: its results must be this sweep's
  std::vector<nlohmann::json> records = read_records(spec, log, true);
  make_output_folder((dir / "episodes").string());
  write_json(meta.string(), identity);
  return records;
}

EpisodeSpec episode_spec(const SweepSpec& spec, const SweepEpisode& e, const fs::path& dir,
                         const SweepOptions& o, const std::vector<std::string>& launcher) {
  const SweepConfig& c = spec.configs[static_cast<size_t>(e.config)];
  EpisodeSpec es;
  es.scenario = c.scenario;
  es.set = spec.set;
  for (const auto& [p, v] : c.params) es.set.push_back(p + "=" + v);
  es.set.push_back("seed=" + std::to_string(e.seed));
  es.dir = dir / "episodes" / e.key();
  es.score = spec.score;
  es.timeout_s = spec.timeout_s;
  es.memory_limit_mb = o.memory_limit_mb;
  es.launcher = launcher;
  if (!o.no_bake_cache && spec.configs.size() > 1) es.bake_cache = dir / "bake-cache";
  return es;
}

// Seed by seed, so that the configurations of one world find its baked light in the cache (which
// keeps only the newest entries): each seed's first configuration of a scenario bakes, and the
// others of that seed come `jobs` places later, once it has (episodes start in this order, `jobs`
// at a time).
void order_for_bake_cache(std::vector<SweepEpisode>& todo, const SweepSpec& spec, int jobs) {
  std::map<std::string, int> first_config;  // per scenario file
  for (const SweepConfig& c : spec.configs) first_config.emplace(c.scenario, c.id);
  std::map<int, int> seed_rank;
  for (const SweepEpisode& e : todo) seed_rank.emplace(e.seed, 0);
  int rank = 0;
  for (auto& [seed, r] : seed_rank) r = rank++;
  auto place = [&](const SweepEpisode& e) {
    const bool bakes =
        first_config[spec.configs[static_cast<size_t>(e.config)].scenario] == e.config;
    return std::make_tuple(seed_rank[e.seed] + (bakes ? 0 : jobs), bakes ? 0 : 1, e.config);
  };
  std::stable_sort(todo.begin(), todo.end(), [&](const SweepEpisode& a, const SweepEpisode& b) {
    return place(a) < place(b);
  });
}

// The progress line: a bar on a terminal, a line per episode in a log.
class SweepProgress {
 public:
  SweepProgress(size_t shard_total, size_t to_run, const std::vector<nlohmann::json>& done)
      : total_(shard_total),
        to_run_(to_run),
        tty_(isatty(fileno(stderr))),
        t0_(std::chrono::steady_clock::now()) {
    for (const auto& r : done) successes_ += r["outcome"] == "success";
  }
  void add(const nlohmann::json& rec, size_t total_done) {
    ++finished_;
    successes_ += rec["outcome"] == "success";
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double eta = el / finished_ * static_cast<double>(to_run_ - finished_);
    const double rate = 100.0 * successes_ / std::max<size_t>(1, total_done);
    if (tty_) {
      const int width = 30,
                fill = static_cast<int>(width * total_done / std::max<size_t>(1, total_));
      std::fprintf(stderr, "\r[%s%s] %zu/%zu  success %.0f %%  ETA %.0f s   ",
                   std::string(static_cast<size_t>(fill), '#').c_str(),
                   std::string(static_cast<size_t>(width - fill), '.').c_str(), total_done, total_,
                   rate, eta);
    } else {
      std::fprintf(stderr, "sweep: %zu/%zu done, success %.0f %%, ETA %.0f s\n", total_done, total_,
                   rate, eta);
    }
  }
  void end() const {
    if (tty_) std::fprintf(stderr, "\n");
  }

 private:
  size_t total_, to_run_, finished_ = 0, successes_ = 0;
  bool tty_;
  std::chrono::steady_clock::time_point t0_;
};

int run_sweep(const SweepOptions& o) {
  const SweepSpec spec = load_sweep(o.spec, o.cli);
  const auto [shard, shards] = parse_shard(o.shard);
  if (o.memory_limit_mb > 0 && o.memory_limit_mb < SweepOptions::kMinMemoryLimitMb)
    throw InputError("--memory-limit-mb " + std::to_string(o.memory_limit_mb) +
                     ": too little for any episode to start; give 0 (no limit) or at least " +
                     std::to_string(static_cast<int>(SweepOptions::kMinMemoryLimitMb)));
  const std::vector<std::string> launcher = parse_launcher(o.launcher);
  const std::vector<SweepEpisode> all = spec.episodes();
  std::vector<SweepEpisode> mine;
  for (const SweepEpisode& e : all)
    if (e.index % shards == shard) mine.push_back(e);
  const int jobs = episode_parallelism(o.jobs);
  if (o.plan) {
    print_plan(spec, all.size(), mine.size(), shard, shards, jobs);
    return 0;
  }
  std::vector<nlohmann::json> records = open_output(o, spec, shard, shards, all.size());
  const fs::path dir(o.out), log = dir / "episodes.jsonl";
  // a resumed sweep runs again the episodes that did not run to an outcome (the disk was full,
  // a crash has been fixed): their records leave the log first
  const size_t recorded = records.size();
  std::erase_if(records, [](const nlohmann::json& r) { return !ran_to_outcome(r); });
  if (records.size() < recorded) {
    write_episode_log(log, records);
    std::fprintf(stderr, "sweep: %zu episode(s) that did not run to an outcome run again\n",
                 recorded - records.size());
  }
  std::map<std::string, bool> done;
  for (const auto& r : records) done[r["key"]] = true;
  std::vector<SweepEpisode> todo;
  for (const SweepEpisode& e : mine)
    if (!done.count(e.key())) todo.push_back(e);
  order_for_bake_cache(todo, spec, jobs);
  const fs::path cache = dir / "bake-cache";
  std::error_code ec;
  fs::remove_all(cache, ec);  // a cache is one sweep's (another build may have written it)
  std::fprintf(stderr, "sweep %s: %zu episodes in this shard, %zu done, %zu to run, %d at a time\n",
               spec.name.c_str(), mine.size(), mine.size() - todo.size(), todo.size(), jobs);
  warn_if_short_of_space(spec, dir, todo.size(), all.size());

  // meshes, GL context and programs made once here, not once per forked episode (a scenario
  // that does not load is its episodes' error)
  std::set<std::string> files;
  std::vector<sim::Scenario> scenarios;
  for (const SweepEpisode& e : todo) {
    const std::string& file = spec.configs[static_cast<size_t>(e.config)].scenario;
    if (!files.insert(file).second) continue;
    try {
      scenarios.push_back(load_scenario(file, spec.set, true));
    } catch (const std::exception&) {
    }
  }
  prepare_episodes(scenarios, launcher);
  std::vector<Job> list;
  std::vector<EpisodeSpec> specs;
  for (const SweepEpisode& e : todo) {
    specs.push_back(episode_spec(spec, e, dir, o, launcher));
    list.push_back(episode_job(specs.back()));
  }
  SweepProgress progress(mine.size(), todo.size(), records);
  run_jobs(list, jobs, [&](size_t i, const ProcessResult& pr) {
    const SweepEpisode& e = todo[i];
    const SweepConfig& c = spec.configs[static_cast<size_t>(e.config)];
    nlohmann::json rec = {{"index", e.index},   {"key", e.key()},         {"config", e.config},
                          {"seed", e.seed},     {"scenario", c.scenario}, {"config_hash", c.hash},
                          {"wall_s", pr.wall_s}};
    nlohmann::json params = nlohmann::json::object();
    for (const auto& [p, v] : c.params) params[p] = v;
    rec["params"] = params;
    rec.update(episode_record(specs[i], pr));
    append_durably(log, rec);
    records.push_back(rec);
    progress.add(rec, records.size());
  });
  progress.end();
  fs::remove_all(cache, ec);
  return finish(spec, dir, records);
}

int run_merge(const SweepOptions& o) {
  if (o.merge_dirs.empty()) throw InputError("sweep merge: give the shard folders");
  if (o.out.empty()) throw InputError("sweep merge: --out DIR is required");
  std::string file, hash;
  SweepCli cli;  // the shards' --set and --seeds, as their sweep.json recorded them
  std::map<int, nlohmann::json> by_index;
  std::vector<fs::path> logs;
  std::set<int> shards_seen;
  int shards = 0;
  for (const std::string& d : o.merge_dirs) {
    std::ifstream in(fs::path(d) / "sweep.json");
    if (!in) throw InputError(d + ": no sweep.json here; is it a sweep's --out folder?");
    const nlohmann::json m = nlohmann::json::parse(in);
    if (hash.empty()) {
      hash = m["hash"];
      file = m["file"];
      shards = m["shards"];
      if (m.contains("set")) cli.set = m["set"].get<std::vector<std::string>>();
      if (m.contains("seeds")) cli.seeds = m["seeds"];
    } else if (m["hash"] != hash) {
      const std::string other = m["file"].get<std::string>();
      throw InputError(
          d + " is a shard of another sweep (" +
          (other == file ? other + ", edited since or run with other --set or --seeds" : other) +
          "; hash " + m["hash"].get<std::string>() + " != " + hash +
          "): merge the shards of one sweep");
    }
    shards_seen.insert(m["shard"].get<int>());
    logs.push_back(fs::path(d) / "episodes.jsonl");
  }
  const SweepSpec spec = load_sweep(file, cli);
  if (spec.hash != hash)
    throw InputError(file + " has changed since the shards ran (hash " + spec.hash + " != " + hash +
                     ")");
  for (const fs::path& l : logs)
    for (const nlohmann::json& r : read_records(spec, l, false))
      by_index.emplace(r["index"].get<int>(), r);  // a shard given twice counts once
  const size_t total = spec.episodes().size();
  if (by_index.size() != total)
    std::fprintf(stderr, "sweep merge: %zu of %zu episodes present (%zu shards of %d given)\n",
                 by_index.size(), total, shards_seen.size(), shards);
  const fs::path dir(o.out);
  make_output_folder(o.out);
  std::vector<nlohmann::json> records;
  for (const auto& [i, r] : by_index) records.push_back(r);
  write_episode_log(dir / "episodes.jsonl", records);
  write_json((dir / "sweep.json").string(), {{"name", spec.name},
                                             {"file", file},
                                             {"hash", hash},
                                             {"merged_from", o.merge_dirs},
                                             {"episodes", total}});
  const int unfinished = finish(spec, dir, records);
  return by_index.size() == total ? unfinished : 1;
}

}  // namespace

void add_sweep_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* c = app.add_subcommand(
      "sweep", "Run a parameter sweep (isolated episodes, durable results, Wilson intervals)");
  c->add_option("spec", o->spec, "sweep file (YAML)");
  c->add_option("--out", o->out,
                "output folder: episodes.jsonl, summary.csv, plots (required unless --plan)");
  c->add_option("-j,--jobs", o->jobs, "episodes at once (default: all cores)")
      ->check(finite_in(0, kMaxJobs));
  c->add_flag("--resume", o->resume,
              "run only the episodes missing from --out, and those that did not run to an outcome");
  c->add_flag("--no-bake-cache", o->no_bake_cache,
              "bake the camera's light in every episode (by default the configurations of one "
              "world share it, through --out's bake-cache/, removed at the end)");
  c->add_flag("--plan", o->plan, "print the number of episodes and a time estimate, run nothing");
  c->add_option("--shard", o->shard, "run the I-th of N deterministic slices: I/N")
      ->capture_default_str();
  c->add_option("--launcher", o->launcher,
                "run each episode under this command, split at spaces (e.g. 'nice -n 10')");
  c->add_option("--set", o->cli.set,
                "override a field in every episode, after the file's set: path.to.field=value "
                "(repeatable; part of the sweep's identity)");
  c->add_option("--seeds", o->cli.seeds,
                "seeds in place of the file's: A..B or a,b,c (part of the sweep's identity)");
  c->add_option("--memory-limit-mb", o->memory_limit_mb,
                "address-space limit per episode (0 = none)")
      ->capture_default_str()
      ->check(finite_in(0, SweepOptions::kMaxMemoryLimitMb));
  CLI::App* m = c->add_subcommand("merge", "Merge the output folders of a sweep's shards");
  m->add_option("dirs", o->merge_dirs, "shard output folders")->required();
  m->add_option("--out", o->out, "merged output folder")->required();
  m->callback([o, &exit_code] { exit_code = run_merge(*o); });
  c->callback([o, c, m, &exit_code] {
    if (m->parsed()) return;
    if (o->spec.empty()) throw InputError("sweep: give a sweep file (see scenarios/sweeps/)");
    exit_code = run_sweep(*o);
  });
}

}  // namespace roverloop
