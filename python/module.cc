// The `roverloop` Python module (its compiled part, roverloop._core): load a scenario with the
// CLI's strict loader, step an episode a camera frame at a time, read frames and ground truth
// as NumPy arrays, run the built-in navigator on any grey image. python/roverloop/__init__.py
// re-exports it; python/roverloop/__init__.pyi types it.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>

#include "python/observation.h"
#include "sim/episode.h"
#include "sim/scenario_file.h"
#include "tools/episode_io.h"
#include "tools/input_error.h"
#include "tools/perception_log.h"
#include "tools/scenario_io.h"

namespace roverloop::python {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

py::object to_python(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

struct Scenario {
  sim::Scenario s;
  std::string file;
};

Scenario load(const std::string& path, const std::vector<std::string>& overrides) {
  try {
    return {load_scenario(path, overrides, true), path};
  } catch (const InputError& e) {
    throw py::value_error(e.what());
  }
}

// The navigator's decision of one frame: the command, the behaviour and, as to_dict(), every
// intermediate result in perception.jsonl's schema.
struct Decision {
  nav::Decision d;
};

// A command as the tracks take it: each of forward and turn within -1 .. 1.
Decision command_decision(double forward, double turn) {
  for (const double v : {forward, turn})
    if (!std::isfinite(v) || std::abs(v) > 1)
      throw py::value_error(
          "a command is forward and turn, each a finite number in -1 .. 1; got (" +
          std::to_string(forward) + ", " + std::to_string(turn) + ")");
  Decision d;
  d.d.command = {forward, turn};
  return d;
}

class Navigator {
 public:
  explicit Navigator(const nav::NavParams& p) : nav_(p) {}
  Decision step(const py::array& image, double t_s, std::optional<std::array<double, 3>> gyro,
                std::optional<double> heading, std::optional<double> speed) {
    if (image.ndim() != 2 || !image.dtype().is(py::dtype::of<uint8_t>()) || image.size() == 0)
      throw py::value_error("Navigator.step: gray must be a non-empty 2-D uint8 image (H x W)");
    const auto gray = py::array_t<uint8_t, py::array::c_style>::ensure(image);
    nav::Frame f;
    f.gray = cv::Mat(static_cast<int>(gray.shape(0)), static_cast<int>(gray.shape(1)), CV_8UC1,
                     const_cast<uint8_t*>(gray.data()))
                 .clone();
    f.t_s = t_s;
    if (gyro) f.gyro_radps = cv::Vec3d((*gyro)[0], (*gyro)[1], (*gyro)[2]);
    f.heading_rad = heading;
    f.speed_mps = speed;
    py::gil_scoped_release free;
    return {nav_.step(f)};
  }
  void set_target(double x, double y) {
    nav_.set_target(cv::Point2f(static_cast<float>(x), static_cast<float>(y)));
  }

 private:
  nav::Navigator nav_;
};

class Episode {
 public:
  Episode(const Scenario& sc, std::optional<int> seed, bool ground_truth)
      : sc_(sc), gt_(ground_truth) {
    if (seed) {
      if (*seed < 0) throw py::value_error("Episode: seed must be >= 0");
      sc_.s.seed = *seed;
    }
  }

  Observation reset() {
    {
      py::gil_scoped_release free;
      ep_.reset();
      ep_ = std::make_unique<sim::Episode>(
          sc_.s, gt_ ? sim::Renderer::Outputs::kGroundTruth : sim::Renderer::Outputs::kColour);
      if (gt_ && !rays_) rays_ = std::make_shared<const cv::Mat>(ep_->intrinsics().rays());
      prev_.reset();
    }
    Observation o = observe();
    returned_ = Clock::now();
    return o;
  }

  py::tuple step(const Decision& d) {
    if (!ep_) throw std::runtime_error("Episode.step: call reset() first");
    if (ep_->done())
      throw std::runtime_error("Episode.step: the episode has ended (" + ep_->outcome() +
                               "); call reset() for a new one");
    ep_->add_driver_time(seconds_since(returned_));  // the driver's time since the last step
    py::dict info;
    bool fresh = false;
    {
      py::gil_scoped_release free;
      last_row_ = ep_->decide(d.d);
      fresh = !ep_->done() && ep_->advance();
    }
    const sim::TrajectoryRow& r = last_row_;
    info["frame"] = r.frame;
    info["t_s"] = r.t_s;
    info["x_m"] = r.x_m;
    info["y_m"] = r.y_m;
    info["z_m"] = r.z_m;
    info["yaw_deg"] = r.yaw_deg;
    info["speed_mps"] = r.speed_mps;
    info["behaviour"] = nav::to_string(r.behaviour);
    py::object outcome = py::none();
    if (ep_->done()) {
      outcome = py::str(ep_->outcome());
      info["cause"] = ep_->cause();
    }
    py::tuple result =
        py::make_tuple(fresh ? py::cast(observe()) : py::cast(last_obs_), outcome, info);
    returned_ = Clock::now();
    return result;
  }

  Navigator navigator() const {
    if (!ep_) throw std::runtime_error("Episode.navigator: call reset() first");
    Navigator n(ep_->nav_params());
    if (const auto click = ep_->target_click()) n.set_target(click->x, click->y);
    return n;
  }

  py::object summary() const {
    if (!ep_) throw std::runtime_error("Episode.summary: call reset() first");
    return to_python(summary_json(ep_->result(), sc_.s, sc_.file));
  }

  void write(const std::string& dir) const {
    if (!ep_) throw std::runtime_error("Episode.write: call reset() first");
    const sim::EpisodeResult res = ep_->result();
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw py::value_error(dir + ": cannot create the folder (" + ec.message() + ")");
    try {
      write_trajectory_csv((fs::path(dir) / "trajectory.csv").string(), res.trajectory);
      write_json((fs::path(dir) / "summary.json").string(), summary_json(res, sc_.s, sc_.file));
    } catch (const InputError& e) {
      throw py::value_error(e.what());
    }
  }

  py::object outcome() const {
    return ep_ && ep_->done() ? py::object(py::str(ep_->outcome())) : py::none();
  }
  const Scenario& scenario() const { return sc_; }

 private:
  Observation observe() {
    Observation o = make_observation(ep_->frame(), ep_->sensors(), ep_->image());
    if (gt_) {
      auto now = std::make_shared<GroundTruth::Frame>();
      now->image.depth_m = ep_->image().depth_m.clone();
      now->image.instances = ep_->image().instances.clone();
      now->X_WC = ep_->X_WC();
      now->t_s = ep_->sensors().t_s;
      o.gt = std::make_shared<GroundTruth>(now, prev_, ep_->intrinsics(), rays_);
      prev_ = now;
    }
    last_obs_ = o;
    return o;
  }

  Scenario sc_;
  bool gt_;
  std::unique_ptr<sim::Episode> ep_;
  std::shared_ptr<const cv::Mat> rays_;
  std::shared_ptr<const GroundTruth::Frame> prev_;
  Observation last_obs_;
  sim::TrajectoryRow last_row_;
  Clock::time_point returned_ = Clock::now();  // when step() or reset() last returned
};

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "roverloop's simulator and navigator (the compiled part of the roverloop package)";
  m.attr("__version__") = roverloop_version();
  bind_observation(m);

  m.def(
      "run",
      [](const Scenario& sc, std::optional<int> seed) {
        Scenario s = sc;
        if (seed) s.s.seed = *seed;
        sim::EpisodeResult r;
        try {
          py::gil_scoped_release free;
          r = sim::run_episode(s.s);
        } catch (const std::invalid_argument& e) {
          throw py::value_error(s.file + ": " + e.what());
        }
        return to_python(summary_json(r, s.s, s.file));
      },
      py::arg("scenario"), py::arg("seed") = py::none(),
      "Runs a whole episode with the built-in navigator in C++ (what `roverloop run` does, "
      "without its files) and returns the summary.json dict.");

  py::class_<Scenario>(m, "Scenario",
                       "A scenario: defaults, then the file, then the overrides, checked as "
                       "`roverloop run` checks it.")
      .def_static("load", &load, py::arg("path"), py::arg("overrides") = std::vector<std::string>{},
                  "Loads a scenario file with KEY=VALUE overrides (as --set). Raises ValueError "
                  "naming the file, the line and the key for bad input.")
      .def_property(
          "seed", [](const Scenario& s) { return s.s.seed; },
          [](Scenario& s, int seed) {
            if (seed < 0) throw py::value_error("seed must be >= 0");
            s.s.seed = seed;
          },
          "the seed every random draw derives from")
      .def_property_readonly(
          "name", [](const Scenario& s) { return s.s.name; }, "the scenario's name")
      .def_property_readonly(
          "file", [](const Scenario& s) { return s.file; }, "the file it was loaded from")
      .def_property_readonly(
          "size",
          [](const Scenario& s) {
            return py::make_tuple(s.s.camera.width_px, s.s.camera.height_px);
          },
          "the camera's image size (width, height) in pixels")
      .def(
          "dump", [](const Scenario& s) { return sim::dump_scenario(s.s); },
          "the fully resolved scenario as YAML (what --dump-config prints)")
      .def("__repr__", [](const Scenario& s) {
        return "<roverloop.Scenario " + s.file + " seed " + std::to_string(s.s.seed) + ">";
      });

  py::class_<Decision>(m, "Decision",
                       "A driver's decision for one frame. From Navigator.step it carries every "
                       "intermediate result; Decision(forward, turn) is a bare command.")
      .def(py::init(&command_decision), py::arg("forward"), py::arg("turn"))
      .def_property_readonly(
          "forward", [](const Decision& d) { return d.d.command.forward; },
          "forward command, -1 .. 1 of the top speed")
      .def_property_readonly(
          "turn", [](const Decision& d) { return d.d.command.turn; },
          "turn command, -1 .. 1; positive turns left")
      .def_property_readonly(
          "behaviour", [](const Decision& d) { return std::string(nav::to_string(d.d.behaviour)); },
          "cruise, avoid, track, stop or heading")
      .def_property_readonly(
          "reason", [](const Decision& d) { return std::string(d.d.reason); }, "why, in words")
      .def(
          "to_dict", [](const Decision& d) { return to_python(perception_json(d.d)); },
          "corners, flow, clusters, FOE, TTC and the behaviour in perception.jsonl's schema")
      .def("__repr__", [](const Decision& d) {
        std::ostringstream os;
        os.precision(3);
        os << std::fixed << "<roverloop.Decision " << nav::to_string(d.d.behaviour) << " forward "
           << d.d.command.forward << " turn " << d.d.command.turn << ">";
        return os.str();
      });

  py::class_<Navigator>(m, "Navigator",
                        "The built-in navigator (corners, k-means, pyramidal LK, FOE, TTC, "
                        "behaviours) on any sequence of grey images.")
      .def(py::init([](const Scenario& s) { return Navigator(s.s.nav); }), py::arg("scenario"),
           "A navigator with the scenario's nav parameters as written (its camera intrinsics "
           "included; Episode.navigator() gives the simulated camera's).")
      .def("step", &Navigator::step, py::arg("gray"), py::arg("t_s"), py::arg("gyro") = py::none(),
           py::arg("heading") = py::none(), py::arg("speed") = py::none(),
           "Processes one frame: gray uint8 HxW, its time in s, the gyro's rate (rad/s, camera "
           "frame), a heading (rad) and odometry speed (m/s) when known. Returns a Decision.")
      .def("set_target", &Navigator::set_target, py::arg("x"), py::arg("y"),
           "Designates a target at a pixel of the next frame (an operator's click).");

  py::class_<Episode>(m, "Episode",
                      "One closed-loop episode stepped a camera frame at a time, with the "
                      "schedule and latency of `roverloop run`.")
      .def(py::init<const Scenario&, std::optional<int>, bool>(), py::arg("scenario"),
           py::arg("seed") = py::none(), py::arg("ground_truth") = false,
           "seed overrides the scenario's; ground_truth=True renders depth and ids with every "
           "frame (slower) so that Observation.gt can be read.")
      .def("reset", &Episode::reset,
           "Builds the world and the camera and returns the first Observation.")
      .def("step", &Episode::step, py::arg("decision"),
           "Applies a Decision to the current frame and runs to the next one. Returns "
           "(observation, outcome or None, info); info holds the decided frame's pose and "
           "behaviour (frame, t_s, x_m, y_m, z_m, yaw_deg, speed_mps, behaviour) and, at the "
           "end, the cause. An Episode is used from one thread at a time.")
      .def(
          "step",
          [](Episode& e, double forward, double turn) {
            return e.step(command_decision(forward, turn));
          },
          py::arg("forward"), py::arg("turn"), "step(Decision(forward, turn))")
      .def("navigator", &Episode::navigator,
           "A Navigator set up as `roverloop run` sets it: the simulated camera's intrinsics, "
           "height and tilt, and the target goal's click.")
      .def("summary", &Episode::summary, "the same dict as run's summary.json")
      .def("write", &Episode::write, py::arg("folder"),
           "Writes summary.json and trajectory.csv as `roverloop run` does.")
      .def_property_readonly("outcome", &Episode::outcome, "the outcome once ended, else None")
      .def_property_readonly("scenario", &Episode::scenario, py::return_value_policy::copy,
                             "a copy of the episode's scenario");
}

}  // namespace roverloop::python
