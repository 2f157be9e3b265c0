#include "sim/attitude_sensors.h"

#include <cmath>

#include "sim/random.h"

namespace roverloop::sim {

AttitudeSensors::AttitudeSensors(const SensorParams& p, uint64_t seed)
    : p_(p), rng_(make_rng(seed, "attitude sensors")) {
  for (int i = 0; i < 3; ++i) bias_[i] = p_.gyro_bias_radps * normal();
}

Eigen::Vector3d AttitudeSensors::gyro(const Eigen::Vector3d& true_radps, double dt_s) {
  const double walk = p_.gyro_bias_walk_radps_rts * std::sqrt(dt_s);
  const double white = p_.gyro_noise_density_radps_rthz / std::sqrt(dt_s);
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    bias_[i] += walk * normal();
    out[i] = true_radps[i] + bias_[i] + white * normal();
  }
  return out;
}

double AttitudeSensors::heading(double yaw_rad) {
  const double noisy = yaw_rad + p_.heading_noise_deg * M_PI / 180.0 * normal();
  return std::remainder(noisy, 2 * M_PI);
}

}  // namespace roverloop::sim
