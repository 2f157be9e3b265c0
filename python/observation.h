// What a Python driver sees of one camera frame, shared by the `roverloop` module and the
// embedded interpreter of drive.mode = python: an Observation with NumPy views of the frame's
// images (read-only, over copies the observation owns, so later frames never change them), the
// sensors, and lazily computed ground truth.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "nav/navigator.h"
#include "sim/camera_image.h"
#include "sim/camera_model.h"
#include "sim/ground_truth.h"

namespace roverloop::python {
namespace py = pybind11;

// A read-only NumPy array over a cv::Mat's pixels; the array keeps the pixels alive (no copy).
inline py::array mat_array(const cv::Mat& m) {
  if (m.empty()) return py::array(py::dtype("uint8"), std::vector<py::ssize_t>{0, 0});
  py::dtype dtype;
  switch (m.depth()) {
    case CV_8U:
      dtype = py::dtype("uint8");
      break;
    case CV_16U:
      dtype = py::dtype("uint16");
      break;
    case CV_32F:
      dtype = py::dtype("float32");
      break;
    default:
      throw std::logic_error("mat_array: an image type the API does not hand out");
  }
  std::vector<py::ssize_t> shape{m.rows, m.cols},
      strides{static_cast<py::ssize_t>(m.step[0]), static_cast<py::ssize_t>(m.elemSize())};
  if (m.channels() > 1) {
    shape.push_back(m.channels());
    strides.push_back(static_cast<py::ssize_t>(m.elemSize1()));
  }
  auto* keep = new cv::Mat(m);
  py::capsule owner(keep, [](void* p) { delete static_cast<cv::Mat*>(p); });
  py::array a(dtype, shape, strides, m.data, owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

// The renderer's ground truth of one frame, computed on first access: depth and ids as rendered,
// flow from the previous frame's depth and the two poses, the FOE and the per-pixel TTC.
class GroundTruth {
 public:
  struct Frame {
    sim::CameraImage image;  // depth_m and instances filled
    Eigen::Isometry3d X_WC;
    double t_s = 0;
  };
  GroundTruth(std::shared_ptr<const Frame> now, std::shared_ptr<const Frame> prev,
              sim::Intrinsics K, std::shared_ptr<const cv::Mat> rays)
      : now_(std::move(now)), prev_(std::move(prev)), K_(std::move(K)), rays_(std::move(rays)) {}

  static std::vector<std::string> keys() {
    return {"depth_m", "instances", "flow", "flow_valid", "foe", "ttc"};
  }

  py::object get(const std::string& key) {
    if (key == "depth_m") return mat_array(now_->image.depth_m);
    if (key == "instances") return mat_array(now_->image.instances);
    if (key == "flow" || key == "flow_valid" || key == "foe" || key == "ttc") {
      if (!prev_) return py::none();  // the first frame has no motion
      if (key == "foe") {
        const auto foe = sim::foe_truth(K_, prev_->X_WC, now_->X_WC);
        return foe ? py::object(py::make_tuple(foe->x(), foe->y())) : py::none();
      }
      if (key == "ttc") {
        if (ttc_.empty())
          ttc_ =
              sim::ttc_truth(*rays_, now_->image, prev_->X_WC, now_->X_WC, now_->t_s - prev_->t_s);
        return mat_array(ttc_);
      }
      if (!flow_)
        flow_ = sim::flow_truth(K_, *rays_, prev_->image, prev_->X_WC, now_->image, now_->X_WC);
      return mat_array(key == "flow" ? flow_->flow : flow_->valid);
    }
    throw py::key_error(key + " is not ground truth: " +
                        "depth_m, instances, flow, flow_valid, "
                        "foe or ttc");
  }

 private:
  std::shared_ptr<const Frame> now_, prev_;
  sim::Intrinsics K_;
  std::shared_ptr<const cv::Mat> rays_;
  std::optional<sim::FlowTruth> flow_;
  cv::Mat ttc_;
};

struct Observation {
  int64_t frame = 0;
  double t_s = 0;
  cv::Mat gray, rgb;  // copies owned by the observation
  std::optional<std::array<double, 3>> gyro_radps;
  std::optional<double> heading_rad, speed_mps;
  std::shared_ptr<GroundTruth> gt;  // null when the episode renders colour only
};

inline Observation make_observation(int64_t frame, const nav::Frame& sensors,
                                    const sim::CameraImage& image) {
  Observation o;
  o.frame = frame;
  o.t_s = sensors.t_s;
  o.gray = image.gray.clone();
  o.rgb = image.rgb.clone();
  if (sensors.gyro_radps) {
    const cv::Vec3d& w = *sensors.gyro_radps;
    o.gyro_radps = std::array<double, 3>{w[0], w[1], w[2]};
  }
  o.heading_rad = sensors.heading_rad;
  o.speed_mps = sensors.speed_mps;
  return o;
}

// Registers GroundTruth and Observation in `m`, local to that module: the embedded interpreter
// and the extension module can both be loaded in one process.
inline void bind_observation(py::module_& m) {
  py::class_<GroundTruth, std::shared_ptr<GroundTruth>>(
      m, "GroundTruth", py::module_local(),
      "The renderer's ground truth of one frame, a read-only mapping computed on access:\n"
      "  depth_m (float32 HxW, metres along the optical axis, 0 = sky), instances (uint16 HxW:\n"
      "  terrain 0, rocks 1..n, rover 60000, sky 65535), flow (float32 HxWx2 at the previous\n"
      "  frame's pixels: position now minus position then), flow_valid (uint8, 255 where known),\n"
      "  foe ((x, y) px of the translation since the previous frame, or None), ttc (float32 HxW,\n"
      "  seconds; inf where a point does not approach). The motion keys are None on frame 0.")
      .def("__getitem__", &GroundTruth::get)
      .def("__contains__",
           [](const GroundTruth&, const std::string& k) {
             for (const std::string& key : GroundTruth::keys())
               if (k == key) return true;
             return false;
           })
      .def("__len__", [](const GroundTruth&) { return GroundTruth::keys().size(); })
      .def("__iter__", [](const GroundTruth&) { return py::iter(py::cast(GroundTruth::keys())); })
      .def("keys", [](const GroundTruth&) { return GroundTruth::keys(); })
      .def("get", [](GroundTruth& g, const std::string& k) { return g.get(k); })
      .def("__repr__", [](const GroundTruth&) {
        return std::string(
            "<roverloop.GroundTruth: depth_m, instances, flow, flow_valid, foe, ttc>");
      });
  py::class_<Observation>(m, "Observation", py::module_local(),
                          "One camera frame as a driver sees it. Images are read-only NumPy "
                          "arrays that stay valid after later steps.")
      .def_readonly("frame", &Observation::frame, "frame number, from 0")
      .def_readonly("t_s", &Observation::t_s, "simulated time of the frame (s)")
      .def_property_readonly(
          "gray", [](const Observation& o) { return mat_array(o.gray); },
          "uint8 HxW: what the built-in navigator gets")
      .def_property_readonly(
          "rgb", [](const Observation& o) { return mat_array(o.rgb); },
          "uint8 HxWx3, RGB order, sensor noise included")
      .def_property_readonly(
          "gyro_radps",
          [](const Observation& o) -> py::object {
            if (!o.gyro_radps) return py::none();
            const auto& w = *o.gyro_radps;
            return py::make_tuple(w[0], w[1], w[2]);
          },
          "the camera's mean angular rate since the previous frame (rad/s, camera "
          "frame: x right, y down, z forward); None on frame 0")
      .def_readonly("heading_rad", &Observation::heading_rad,
                    "heading sensor, counter-clockwise from world +x (rad)")
      .def_readonly("speed_mps", &Observation::speed_mps,
                    "wheel odometry: the belts' mean speed since the previous frame (m/s); None "
                    "on frame 0")
      .def_property_readonly(
          "gt",
          [](const Observation& o) -> py::object {
            if (!o.gt)
              throw std::runtime_error(
                  "this episode renders colour only: ground truth needs "
                  "roverloop.Episode(scenario, ground_truth=True) (a drive.mode = python driver "
                  "in `roverloop run` gets none)");
            return py::cast(o.gt);
          },
          "the frame's ground truth (a GroundTruth mapping); needs ground_truth=True")
      .def("__repr__", [](const Observation& o) {
        return "<roverloop.Observation frame " + std::to_string(o.frame) + " t " +
               std::to_string(o.t_s) + " s " + std::to_string(o.gray.cols) + "x" +
               std::to_string(o.gray.rows) + ">";
      });
}

}  // namespace roverloop::python
