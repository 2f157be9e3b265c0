#include "tools/python_policy.h"

#include <pybind11/embed.h>

#include <cmath>
#include <cstdlib>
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

// One interpreter for the process, started by the first policy: NumPy and other extension
// modules do not survive a restart, and `record --seeds` makes a policy per sequence.
void start_interpreter() {
  static PyConfig config;
  static const py::scoped_interpreter interpreter{interpreter_config(config), 0, nullptr, false};
  // a forked episode ends with quick_exit (no static destructors): what the policy printed is
  // written out all the same
  static const bool flushed_at_quick_exit =
      std::at_quick_exit([] {
        const PyGILState_STATE g = PyGILState_Ensure();
        PyRun_SimpleString("import sys\nsys.stdout.flush()\nsys.stderr.flush()\n");
        PyGILState_Release(g);
      }) == 0;
  (void)flushed_at_quick_exit;
}

// Python's error in one line: its type and message, and where it was raised.
std::string describe(const py::error_already_set& e) {
  std::string s = py::str(e.type().attr("__name__")).cast<std::string>() + ": " +
                  py::str(e.value()).cast<std::string>();
  try {
    if (e.trace()) {
      const py::list frames = py::module_::import("traceback").attr("extract_tb")(e.trace());
      if (!frames.empty()) {
        const py::object last = frames[frames.size() - 1];
        s += " (" + py::str(last.attr("filename")).cast<std::string>() + ":" +
             py::str(last.attr("lineno")).cast<std::string>() + ")";
      }
    }
  } catch (const std::exception&) {  // no place, then
  }
  return s;
}

}  // namespace

struct PythonPolicy::Impl {
  py::object function;
  std::string where;  // "FILE: drive.python = SPEC", for messages
  int64_t frame = 0;
};

PythonPolicy::PythonPolicy(const std::string& spec, const std::string& scenario_file)
    : impl_(std::make_unique<Impl>()) {
  start_interpreter();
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
    throw InputError(p.where + ": " + describe(e) +
                     "; the module is looked up in the scenario file's folder, then on "
                     "Python's path; write module:function");
  }
  if (!PyCallable_Check(p.function.ptr()))
    throw InputError(p.where + ": " + function + " is not callable");
}

PythonPolicy::~PythonPolicy() {
  if (impl_) impl_->function = py::object();  // released while the interpreter runs
}

nav::Command PythonPolicy::operator()(const nav::Frame& sensors, const sim::CameraImage& image) {
  Impl& p = *impl_;
  const int64_t frame = p.frame++;
  const auto at = [&] { return p.where + " at frame " + std::to_string(frame); };
  py::object r;
  try {
    r = p.function(python::make_observation(frame, sensors, image));
  } catch (const py::error_already_set& e) {
    throw InputError(at() + " raised " + describe(e));
  }
  std::pair<double, double> c;
  try {
    c = r.cast<std::pair<double, double>>();
  } catch (const py::cast_error&) {
    throw InputError(at() + ": returned " + std::string(py::repr(r)) +
                     ", not (forward, turn): return two numbers");
  }
  for (const double v : {c.first, c.second})
    if (!std::isfinite(v) || std::abs(v) > 1)
      throw InputError(at() + ": returned (" + std::to_string(c.first) + ", " +
                       std::to_string(c.second) +
                       "); return (forward, turn), each a finite number in -1 .. 1");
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
