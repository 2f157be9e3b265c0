// The rover's webcam (DOMAIN.md sections 3 and 4): mount, optics, sun, haze and sensor noise.
#pragma once

#include "nav/fields.h"

namespace roverloop::sim {

struct CameraParams {
  int width_px = 352, height_px = 280;  // the paper's webcam
  double hfov_deg = 50.0;               // DOMAIN.md 4: fx = fy ~377 px at 352 px
  double fps = 7.0;                     // the paper's measured rate
  double mount_x_m = 0.13, mount_y_m = 0.0, mount_z_m = 0.16;  // in the chassis frame (centre)
  double tilt_deg = 12.0;                                      // down from the chassis x axis
  double sun_azimuth_deg = 135.0;                              // from +x, counter-clockwise
  double sun_elevation_deg = 35.0;
  double haze_optical_depth = 0.5;  // DOMAIN.md 3: 0.3-1; extinction exp(-tau d / 100 m)
  double read_noise_grey = 1.5;     // Gaussian read noise, grey levels (seeded)
  double near_m = 0.05, far_m = 60.0;
};
template <class V>
void visit_fields(CameraParams& p, V& v) {
  v.field({"width_px", 16, 4096, "px", "image width"}, p.width_px);
  v.field({"height_px", 16, 4096, "px", "image height"}, p.height_px);
  v.field({"hfov_deg", 10, 170, "deg", "horizontal field of view"}, p.hfov_deg);
  v.field({"fps", 0.5, 120, "Hz", "frame rate"}, p.fps);
  v.field({"mount_x_m", -2, 2, "m", "camera position in the chassis frame, x"}, p.mount_x_m);
  v.field({"mount_y_m", -2, 2, "m", "camera position in the chassis frame, y"}, p.mount_y_m);
  v.field({"mount_z_m", -2, 2, "m", "camera position in the chassis frame, z"}, p.mount_z_m);
  v.field({"tilt_deg", -45, 60, "deg", "downward tilt"}, p.tilt_deg);
  v.field({"sun_azimuth_deg", -360, 360, "deg", "sun azimuth from +x"}, p.sun_azimuth_deg);
  v.field({"sun_elevation_deg", 1, 90, "deg", "sun elevation"}, p.sun_elevation_deg);
  v.field({"haze_optical_depth", 0, 10, "", "dust optical depth"}, p.haze_optical_depth);
  v.field({"read_noise_grey", 0, 50, "grey", "Gaussian read noise"}, p.read_noise_grey);
  v.field({"near_m", 0.01, 1, "m", "near clipping distance"}, p.near_m);
  v.field({"far_m", 5, 1000, "m", "far clipping distance"}, p.far_m);
}

}  // namespace roverloop::sim
