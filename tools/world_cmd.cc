// `roverloop world`: the generated world's statistics and an export of the whole scene, and
// `roverloop assets`: regenerates the shipped meshes (rover model, rock library).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <opencv2/imgproc.hpp>

#include "sim/random.h"
#include "sim/rock_field.h"
#include "sim/scenario_file.h"
#include "sim/world.h"
#include "tools/commands.h"
#include "tools/input_error.h"
#include "tools/output_file.h"
#include "tools/scenario_io.h"

namespace roverloop {
namespace fs = std::filesystem;

namespace {

// sim::export_meshes into a private folder beside `path` (under the final file name, so that
// the companions it names, an OBJ's .mtl or a glTF's .bin, keep their names), then each file
// through a checked write: the companions first, the file asked for last. Assimp's own writer
// does not notice a full disk.
void export_checked(const std::vector<sim::NamedMesh>& meshes, const std::string& path) {
  const fs::path target(path);
  const fs::path stage = target.parent_path() /
                         ("." + target.filename().string() + ".export-" + std::to_string(getpid()));
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{stage};
  std::error_code ec;
  fs::create_directories(stage, ec);
  if (ec)
    throw InputError(path + ": cannot write beside it (" + ec.message() +
                     "); choose another folder");
  const std::string staged = (stage / target.filename()).string();
  try {
    sim::export_meshes(meshes, staged);
  } catch (const std::runtime_error& e) {  // its messages name the staged file: name the user's
    std::string what = e.what();
    for (size_t at = what.find(staged); at != std::string::npos;
         at = what.find(staged, at + path.size()))
      what.replace(at, staged.size(), path);
    throw InputError(what);
  }
  auto install = [&](const fs::path& from, const std::string& to) {
    std::ifstream in(from, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    if (!in.good() && !in.eof()) throw InputError(from.string() + ": cannot read back the export");
    write_file(to, bytes);
  };
  for (const auto& e : fs::directory_iterator(stage))
    if (e.path().filename() != target.filename())
      install(e.path(), (target.parent_path() / e.path().filename()).string());
  install(stage / target.filename(), path);
}

void print_world(const sim::World& w) {
  const sim::WorldScenario& s = w.scenario();
  const sim::Terrain& t = w.terrain();
  const double side = 2 * t.half_size() - s.world.rocks.d_max_m;
  const double area = side * side;
  std::printf("scenario: %s (seed %d)\n", s.name.c_str(), s.seed);
  std::printf(
      "terrain: %.0f x %.0f m at %.2f m (%d^2 samples), heights %.2f .. %.2f m, RMS slope "
      "%.1f deg at 1 m, %.1f deg at 10 m, %zu craters\n",
      2 * t.half_size(), 2 * t.half_size(), t.spacing(), t.samples(), t.min_height(),
      t.max_height(), t.rms_slope_deg(1.0), t.rms_slope_deg(10.0), t.craters().size());
  int random = 0, angular = 0;
  for (const sim::Rock& r : w.rocks()) random += !r.explicit_rock, angular += r.angular;
  std::printf("rocks: %zu (%d drawn, %zu explicit, %d angular), k = %.3f, D %.2f .. %.2f m\n",
              w.rocks().size(), random, w.rocks().size() - random, angular, s.world.rocks.k,
              s.world.rocks.d_min_m, s.world.rocks.d_max_m);
  if (s.world.rocks.random) {
    const double n_expected =
        area * (sim::gr_number_per_m2(s.world.rocks.k, s.world.rocks.d_min_m) -
                sim::gr_number_per_m2(s.world.rocks.k, s.world.rocks.d_max_m));
    std::printf("expected count %.0f +- %.0f (Poisson) over %.0f m^2\n", n_expected,
                std::sqrt(n_expected), area);
    std::vector<double> edges;
    for (double d = s.world.rocks.d_min_m; d < s.world.rocks.d_max_m - 1e-9; d *= 1.6)
      edges.push_back(d);
    edges.push_back(s.world.rocks.d_max_m);
    std::printf("%-16s %7s %12s %12s\n", "D bin (m)", "count", "cover", "F_k expected");
    double tr = 0, te = 0;
    for (const sim::CoverBin& b : sim::cover_by_bin(w.rocks(), s.world.rocks.k, area, edges)) {
      std::printf("%5.2f .. %-7.2f %7d %11.4f%% %11.4f%%\n", b.d_lo, b.d_hi, b.count,
                  100 * b.realised, 100 * b.expected);
      tr += b.realised;
      te += b.expected;
    }
    std::printf("%-16s %7s %11.4f%% %11.4f%%\n", "total", "", 100 * tr, 100 * te);
  }
  std::printf("rover: %.1f kg, %.2f x %.2f m, gravity %.2f m/s^2, physics %d Hz\n", s.rover.mass_kg,
              s.rover.length_m, s.rover.gauge_m, s.world.gravity_mps2, s.physics.rate_hz);
}

// every mesh of the scene in world coordinates
std::vector<sim::NamedMesh> scene_meshes(const sim::World& w) {
  std::vector<sim::NamedMesh> out;
  out.push_back({"terrain", w.terrain().mesh(1), {0.65f, 0.43f, 0.35f}});
  sim::Mesh rocks;
  for (const sim::Rock& r : w.rocks())
    sim::append_transformed(rocks, r.mesh, w.rock_pose(r).cast<float>());
  if (!rocks.indices.empty()) out.push_back({"rocks", rocks, {0.37f, 0.34f, 0.36f}});
  sim::Mesh rover;
  sim::append_transformed(rover, w.rover_mesh(), w.rover().X_WB.cast<float>());
  out.push_back({"rover", rover, {0.85f, 0.85f, 0.8f}});
  return out;
}

// top-down map: terrain height as grey hillshade, rocks as discs (darker = taller), the start
cv::Mat top_down_map(const sim::World& w, double px_per_m) {
  const sim::Terrain& t = w.terrain();
  const int size = static_cast<int>(2 * t.half_size() * px_per_m);
  cv::Mat map(size, size, CV_8UC3);
  auto to_px = [&](double x, double y) {
    return cv::Point(static_cast<int>((x + t.half_size()) * px_per_m),
                     static_cast<int>((t.half_size() - y) * px_per_m));
  };
  for (int r = 0; r < size; ++r)
    for (int c = 0; c < size; ++c) {
      const double x = c / px_per_m - t.half_size(), y = t.half_size() - r / px_per_m;
      const Eigen::Vector3d n = t.normal(x, y);
      const double shade = std::clamp(0.7 + 1.2 * (n.x() * -0.6 + n.y() * 0.6), 0.0, 1.0);
      map.at<cv::Vec3b>(r, c) =
          cv::Vec3b(static_cast<uchar>(90 * shade + 40), static_cast<uchar>(109 * shade + 50),
                    static_cast<uchar>(167 * shade + 60));
    }
  for (const sim::Rock& rk : w.rocks()) {
    const int g = std::clamp(static_cast<int>(120 - 200 * rk.height_m), 20, 120);
    cv::circle(map, to_px(rk.base.x(), rk.base.y()),
               std::max(1, static_cast<int>(0.5 * rk.diameter_m * px_per_m)),
               cv::Scalar(g, g, g + 10), cv::FILLED, cv::LINE_AA);
  }
  const sim::StartPose& s = w.scenario().rover.start;
  const double yaw = s.yaw_deg * M_PI / 180.0;
  cv::arrowedLine(map, to_px(s.x_m, s.y_m), to_px(s.x_m + std::cos(yaw), s.y_m + std::sin(yaw)),
                  cv::Scalar(255, 255, 255), 2, cv::LINE_AA, 0, 0.3);
  return map;
}

struct WorldOptions {
  std::string scenario = "scenarios/default.yaml";
  std::vector<std::string> set;
  std::string export_path;
  std::string map_path;
  bool dump = false;
};

int run_world(const WorldOptions& o) {
  const sim::Scenario sc = load_scenario(o.scenario, o.set, false);
  if (o.dump) {
    std::cout << sim::dump_scenario(sc);
    return 0;
  }
  std::unique_ptr<sim::World> built;
  try {
    built = std::make_unique<sim::World>(sc);
  } catch (const std::exception& e) {  // bad parameters, unreadable assets, no OSMesa
    throw InputError(o.scenario + ": " + e.what());
  }
  const sim::World& world = *built;
  print_world(world);
  // both places checked (their folders created) before either is written
  if (!o.map_path.empty()) check_writable(o.map_path);
  if (!o.export_path.empty()) check_writable(o.export_path);
  if (!o.map_path.empty()) {
    write_image(o.map_path, top_down_map(world, 20.0), kPngFast, Sync::kDurable);
    std::printf("wrote %s\n", o.map_path.c_str());
  }
  if (!o.export_path.empty()) {
    try {
      export_checked(scene_meshes(world), o.export_path);
    } catch (const std::runtime_error& e) {
      throw InputError(std::string("--export ") + e.what());
    }
    std::printf("wrote %s\n", o.export_path.c_str());
  }
  return 0;
}

// the rover model: chassis, two tracks, a mast and the camera head (body frame: x forward,
// z up, origin at the chassis centre; default dimensions of sim::RoverParams)
sim::Mesh rover_model() {
  const sim::RoverParams p;
  sim::Mesh m;
  const float hb = static_cast<float>(0.5 * p.body_height_m);
  sim::append_box(
      m, {0, 0, 0},
      {float(0.5 * p.length_m) - 0.01f, float(0.5 * (p.gauge_m - p.track_width_m)), hb});
  const float track_h = static_cast<float>(0.5 * (p.body_height_m + p.clearance_m));
  for (float side : {-1.f, 1.f})
    sim::append_box(m, {0, side * float(0.5 * p.gauge_m), hb - track_h},
                    {float(0.5 * p.length_m) + 0.02f, float(0.5 * p.track_width_m), track_h});
  sim::append_box(m, {0.12f, 0, hb + 0.05f}, {0.01f, 0.01f, 0.05f});   // mast
  sim::append_box(m, {0.13f, 0, hb + 0.11f}, {0.02f, 0.03f, 0.015f});  // camera head
  return m;
}

int run_assets(const std::string& dir) {
  make_output_folder((fs::path(dir) / "rocks").string());
  export_checked({{"rover", rover_model(), {0.85f, 0.85f, 0.8f}}},
                 (fs::path(dir) / "rover.obj").string());
  std::mt19937_64 rng = sim::make_rng(2024, "asset rocks");
  for (int i = 0; i < 8; ++i) {
    sim::Rock r;
    sim::make_rock_shape(1.0, 0.5, 0.0, i % 3 == 0, rng, r);
    char name[32];
    std::snprintf(name, sizeof name, "rock_%02d.obj", i);
    export_checked({{"rock", r.mesh, {0.37f, 0.34f, 0.36f}}},
                   (fs::path(dir) / "rocks" / name).string());
  }
  std::printf("wrote %s/rover.obj and 8 rocks in %s/rocks/\n", dir.c_str(), dir.c_str());
  return 0;
}

}  // namespace

void add_world_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<WorldOptions>();
  CLI::App* c = app.add_subcommand("world",
                                   "Generate a scenario's world: print its statistics "
                                   "(rock count, cover per size bin against F_k), export it");
  c->add_option("scenario", o->scenario, "scenario file")->capture_default_str();
  c->add_option("--set", o->set, "override a field: path.to.field=value (repeatable)");
  c->add_option("--export", o->export_path,
                "write the scene (terrain, rocks, rover): .glb .gltf .obj .ply .stl");
  c->add_option("--map", o->map_path, "write a top-down map of the world (PNG, 20 px/m)");
  c->add_flag("--dump-config", o->dump,
              "print the fully resolved world and rover sections and exit");
  c->callback([o, &exit_code] { exit_code = run_world(*o); });

  auto dir = std::make_shared<std::string>("assets");
  CLI::App* a = app.add_subcommand("assets",
                                   "Regenerate the shipped meshes: assets/rover.obj and "
                                   "the rock library assets/rocks/*.obj");
  a->add_option("--out", *dir, "output folder")->capture_default_str();
  a->callback([dir, &exit_code] { exit_code = run_assets(*dir); });
}

}  // namespace roverloop
