// The rover's attitude sensors as the navigator reads them: a MEMS rate gyro integrated over each
// frame interval, and a heading sensor (a sun sensor or a fused compass). The model and its
// defaults are in docs/domain.md, section 7.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>

#include "sim/world_params.h"

namespace roverloop::sim {

class AttitudeSensors {
 public:
  // The draws come from the stream "attitude sensors" of `seed` (the scenario seed); the bias
  // starts at a draw of N(0, gyro_bias_radps) per axis.
  AttitudeSensors(const SensorParams& p, uint64_t seed);

  // The gyro's reading of the mean angular rate `true_radps` (sensor axes) over the `dt_s`
  // since the previous reading: the truth, plus the bias, which walks by
  // N(0, gyro_bias_walk_radps_rts^2 dt) per axis, plus white noise whose mean over the interval
  // has the standard deviation gyro_noise_density_radps_rthz / sqrt(dt).
  Eigen::Vector3d gyro(const Eigen::Vector3d& true_radps, double dt_s);

  // The heading sensor's reading of the true heading `yaw_rad`: plus white noise of
  // heading_noise_deg, wrapped to (-pi, pi].
  double heading(double yaw_rad);

  const Eigen::Vector3d& bias_radps() const { return bias_; }

 private:
  double normal() { return unit_(rng_); }
  SensorParams p_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
  Eigen::Vector3d bias_;
};

}  // namespace roverloop::sim
