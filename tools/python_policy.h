// drive.mode = python: a Python callable drives the rover. The interpreter is embedded in the
// command, so `run`, `regress` and `sweep` give a Python driver the same process isolation,
// outcomes and summaries as the built-in navigator.
#pragma once

#include <memory>
#include <string>

#include "nav/navigator.h"
#include "sim/episode.h"

namespace roverloop {

class PythonPolicy {
 public:
  // Starts the interpreter, puts the scenario file's folder first on sys.path and imports
  // `spec` ("module:function"). Throws InputError naming the scenario file, drive.python and
  // Python's error when the module or the function cannot be found.
  PythonPolicy(const std::string& spec, const std::string& scenario_file);
  ~PythonPolicy();
  PythonPolicy(const PythonPolicy&) = delete;
  PythonPolicy& operator=(const PythonPolicy&) = delete;

  // Calls the function with the frame's Observation (the Python API's) and returns its
  // (forward, turn). Throws InputError when it raises or returns anything else.
  nav::Command operator()(const nav::Frame& sensors, const sim::CameraImage& image);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The episode's driver for run_episode(): for drive.mode = python a PythonPolicy, created in
// `keep` (which must outlive the episode); for the other modes none (the built-in navigator).
sim::Policy python_policy(const sim::Scenario& s, const std::string& scenario_file,
                          std::unique_ptr<PythonPolicy>& keep);

}  // namespace roverloop
