// `roverloop render`: what the rover's camera sees — the start view, or N frames while driving
// straight ahead at top speed — with depth, instance ids, poses and intrinsics.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgproc.hpp>

#include "sim/renderer.h"
#include "sim/world.h"
#include "tools/commands.h"
#include "tools/input_error.h"
#include "tools/run_status.h"
#include "tools/scenario_io.h"
#include "tools/sequence_writer.h"

namespace roverloop {
namespace fs = std::filesystem;

namespace {

// What a render writes in its folder (SequenceWriter's files, with render's options).
const std::vector<std::string> kRenderOutputs = {
    "rgb",        "gray",      "depth",       "instances",   "flow",
    "flow_valid", "poses.txt", "foe_ttc.csv", "camera.yaml", "contact_sheet.png"};

struct RenderOptions {
  std::string scenario = "scenarios/default.yaml";
  std::vector<std::string> set;
  std::string out = "runs/render";
  int frames = 1;
};

int run_render(const RenderOptions& o) {
  if (o.frames < 1) throw InputError("--frames must be 1 or more");
  const sim::Scenario sc = load_scenario(o.scenario, o.set, false);
  std::unique_ptr<sim::World> world;
  std::unique_ptr<sim::Renderer> cam;
  try {
    world = std::make_unique<sim::World>(sc);
    cam = std::make_unique<sim::Renderer>(sc.camera, *world, static_cast<uint64_t>(sc.seed));
  } catch (const std::exception& e) {  // bad parameters, unreadable assets, no OSMesa
    throw InputError(o.scenario + ": " + e.what());
  }
  std::printf("GL: %s\n", cam->gl_info().c_str());
  refuse_other_outputs(o.out, "render", {kEpisodeFolder, kRecordingFolder});
  // an earlier render's frames beyond this one's would pass for this one's
  const int removed = remove_earlier_outputs(o.out, kRenderOutputs);
  if (removed)
    std::fprintf(stderr, "render: removed %d file(s) and folder(s) of an earlier render from %s\n",
                 removed, o.out.c_str());
  SequenceOptions so;
  so.expected_frames = o.frames;
  SequenceWriter seq(o.out, cam->intrinsics(), so);
  const Eigen::Isometry3d X_BC = sim::camera_in_body(sc.camera);
  const int ticks_per_frame =
      std::max(1, static_cast<int>(std::lround(sc.physics.rate_hz / sc.camera.fps)));
  sim::CameraImage img;
  for (int f = 0; f < o.frames; ++f) {
    if (f > 0)
      for (int t = 0; t < ticks_per_frame; ++t) {
        world->set_tracks(sc.rover.max_speed_mps, sc.rover.max_speed_mps);
        world->step();
      }
    const Eigen::Isometry3d X_WB = world->rover().X_WB;
    cam->render(X_WB * X_BC, X_WB, img);
    seq.add(world->time_s(), img, X_WB * X_BC);
  }
  seq.finish();
  std::printf(
      "wrote %d frames to %s (rgb/ gray/ depth/ instances/ flow/ flow_valid/ poses.txt "
      "foe_ttc.csv camera.yaml contact_sheet.png)\n",
      o.frames, o.out.c_str());
  return 0;
}

}  // namespace

void add_render_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* c = app.add_subcommand("render",
                                   "Render what the rover's camera sees (OSMesa, headless): "
                                   "RGB, grey, depth, instance ids, flow, poses, intrinsics");
  c->add_option("scenario", o->scenario, "scenario file")->capture_default_str();
  c->add_option("--set", o->set, "override a field: path.to.field=value (repeatable)");
  c->add_option("--out", o->out, "output folder")->capture_default_str();
  c->add_option("--frames", o->frames, "frames to render while driving straight at top speed")
      ->capture_default_str();
  c->callback([o, &exit_code] { exit_code = run_render(*o); });
}

}  // namespace roverloop
