// A top-down map of a world: terrain relief as shading, rocks as discs (hazards outlined), the
// goal, the path so far coloured by behaviour and the rover's footprint. North (+y) is up.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "sim/episode.h"

namespace roverloop {

class MapView {
 public:
  // A square map of `px` pixels covering the whole terrain.
  MapView(const sim::World& world, const sim::Scenario& s, int px);
  // The background with the path up to `path` and the rover at X_WB (BGR).
  cv::Mat draw(const std::vector<sim::TrajectoryRow>& path, const Eigen::Isometry3d& X_WB) const;
  cv::Point to_px(double x, double y) const;

 private:
  cv::Mat background_;
  double half_, scale_;  // metres; px per metre
  sim::RoverParams rover_;
};

cv::Scalar behaviour_colour(nav::Behaviour b);  // BGR, shared with the overlay legend

}  // namespace roverloop
