#include "tools/python_policy.h"

#include <pybind11/embed.h>

#include <cmath>
#include <filesystem>

#include "python/observation.h"
#include "tools/input_error.h"

namespace py = pybind11;

PYBIND11_EMBEDDED_MODULE(_roverloop_driver, m) { roverloop::python::bind_observation(m); }

namespace roverloop {

namespace {

// The interpreter roverloop was built against (ROVERLOOP_PYTHON, Debian's python3): its prefix
// and so its NumPy, whatever `python3` comes first on PATH. Python's signal handlers stay off:
// SIGINT and SIGTERM end an episode the command's way (tools/run_status.h). The standard
// library comes from its files, as /usr/bin/python3 takes it.
PyConfig* interpreter_config(PyConfig& c) {
  PyConfig_InitPythonConfig(&c);
  c.install_signal_handlers = 0;
  c.use_frozen_modules = 0;  // the frozen `site` lacks Debian's dist-packages folders
  const PyStatus s = PyConfig_SetBytesString(&c, &c.program_name, ROVERLOOP_PYTHON);
  if (PyStatus_Exception(s)) throw std::runtime_error("cannot configure the Python interpreter");
  return &c;
}

}  // namespace

struct PythonPolicy::Impl {
  PyConfig config;
  py::scoped_interpreter interpreter{interpreter_config(config), 0, nullptr, false};
  py::object function;
  std::string where;  // "FILE: drive.python = SPEC", for messages
  int64_t frame = 0;
};

PythonPolicy::PythonPolicy(const std::string& spec, const std::string& scenario_file)
    : impl_(std::make_unique<Impl>()) {
  Impl& p = *impl_;
  p.where = scenario_file + ": drive.python = '" + spec + "'";
  const size_t colon = spec.rfind(':');
  const std::string module = spec.substr(0, colon), function = spec.substr(colon + 1);
  try {
    py::module_::import("_roverloop_driver");  // the Observation type
    const std::string folder =
        std::filesystem::absolute(scenario_file).parent_path().lexically_normal().string();
    py::module_::import("sys").attr("path").attr("insert")(0, folder);
    p.function = py::module_::import(module.c_str()).attr(function.c_str());
  } catch (const py::error_already_set& e) {
    throw InputError(p.where + ": " + e.what() +
                     " (the module is looked up in the scenario file's folder, then on "
                     "Python's path; write module:function)");
  }
  if (!PyCallable_Check(p.function.ptr()))
    throw InputError(p.where + ": " + function + " is not callable");
}

PythonPolicy::~PythonPolicy() {
  if (impl_) impl_->function = py::object();  // released before the interpreter stops
}

nav::Command PythonPolicy::operator()(const nav::Frame& sensors, const sim::CameraImage& image) {
  Impl& p = *impl_;
  const int64_t frame = p.frame++;
  const std::string at = p.where + " at frame " + std::to_string(frame);
  py::object r;
  try {
    r = p.function(python::make_observation(frame, sensors, image));
  } catch (const py::error_already_set& e) {
    throw InputError(at + " raised " + e.what());
  }
  std::pair<double, double> c;
  try {
    c = r.cast<std::pair<double, double>>();
  } catch (const py::cast_error&) {
    throw InputError(at + ": returned " + std::string(py::repr(r)) +
                     ", not (forward, turn): return two numbers");
  }
  if (!std::isfinite(c.first) || !std::isfinite(c.second))
    throw InputError(at + ": returned a non-finite command; return finite (forward, turn)");
  return {c.first, c.second};
}

sim::Policy python_policy(const sim::Scenario& s, const std::string& scenario_file,
                          std::unique_ptr<PythonPolicy>& keep) {
  if (s.drive.mode != "python") return {};
  keep = std::make_unique<PythonPolicy>(s.drive.python, scenario_file);
  PythonPolicy* policy = keep.get();
  return
      [policy](const nav::Frame& f, const sim::CameraImage& image) { return (*policy)(f, image); };
}

}  // namespace roverloop
