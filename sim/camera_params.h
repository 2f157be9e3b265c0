// The rover's webcam (docs/domain.md sections 3 and 4): mount, optics, sun, haze and sensor noise.
#pragma once

#include "config/fields.h"

namespace roverloop::sim {

struct CameraParams {
  int width_px = 352, height_px = 280;  // the paper's webcam
  double hfov_deg = 50.0;               // docs/domain.md section 4: fx = fy ~377 px at 352 px
  double fps = 7.0;                     // the paper's measured rate
  double mount_x_m = 0.13, mount_y_m = 0.0, mount_z_m = 0.16;  // in the chassis frame (centre)
  double tilt_deg = 12.0;                                      // down from the chassis x axis
  double sun_azimuth_deg = 135.0;                              // from +x, counter-clockwise
  double sun_elevation_deg = 35.0;
  // dust: extinction exp(-tau d / 100 m), tau 0.3-1 (docs/domain.md section 3)
  double haze_optical_depth = 0.5;
  double read_noise_grey = 1.5;  // Gaussian read noise, grey levels (seeded)
  double near_m = 0.05, far_m = 60.0;
  // sensor model
  double gain = 1.0;               // exposure x gain on the rendered radiance
  double electrons_per_grey = 20;  // shot noise: sigma = sqrt(grey / this); 0 = none
  int motion_blur_subframes = 1;   // 1 = no blur; N renders averaged over the exposure
  double exposure_ms = 30;         // shutter open time (motion blur)
  double k1 = 0.0, k2 = 0.0;       // radial distortion (Brown: r' = r (1 + k1 r^2 + k2 r^4))
  // band limit (docs/camera.md): texture components fade out as their cells shrink from the
  // start size to the end size in pixels; then an optics blur before the sensor noise
  double texture_fade_start_px = 2.5;
  double texture_fade_end_px = 1.0;
  double psf_sigma_px = 0.35;  // Gaussian point-spread function of the lens, sigma; 0 = none
  // rendering cost
  // terrain level of detail: the coarsest grid whose height error projects under this; 0 = full
  // detail. 3 px keeps stock LK's flow errors as at 2 px (docs/camera.md) for 36 % fewer
  // terrain triangles, 0.7 ms a frame (docs/benchmarks.md).
  double lod_error_px = 3.0;
  double rock_min_px = 1.0;      // rocks that project smaller than this are not drawn; 0 = all
  double rock_coarse_px = 12.0;  // ... smaller than this are drawn as a coarse hull; 0 = never
  int shadow_map_px = 2048;      // baked sun shadow map side; 0 = no shadows
  int light_map_px = 2048;       // baked terrain light map side, over the whole terrain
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
  v.field({"gain", 0.05, 20, "", "exposure x gain"}, p.gain);
  v.field({"electrons_per_grey", 0, 1e5, "e-/grey", "shot noise scale (0 = no shot noise)"},
          p.electrons_per_grey);
  v.field({"motion_blur_subframes", 1, 32, "", "renders averaged per frame (1 = no blur)"},
          p.motion_blur_subframes);
  v.field({"exposure_ms", 0, 1000, "ms", "exposure time for motion blur"}, p.exposure_ms);
  v.field({"k1", -1, 1, "", "radial distortion r^2 coefficient"}, p.k1);
  v.field({"k2", -1, 1, "", "radial distortion r^4 coefficient"}, p.k2);
  v.field({"texture_fade_start_px", 0.1, 64, "px",
           "texture cells smaller than this on screen start to fade to their mean"},
          p.texture_fade_start_px);
  v.field({"texture_fade_end_px", 0.05, 64, "px",
           "texture cells smaller than this on screen are gone (below fade start)"},
          p.texture_fade_end_px);
  v.field({"psf_sigma_px", 0, 5, "px", "lens blur: Gaussian sigma before the sensor (0 = none)"},
          p.psf_sigma_px);
  v.field({"lod_error_px", 0, 64, "px",
           "terrain level of detail: largest projected height error (0 = full detail)"},
          p.lod_error_px);
  v.field({"rock_min_px", 0, 64, "px", "smallest rock drawn, projected diameter (0 = all)"},
          p.rock_min_px);
  v.field({"rock_coarse_px", 0, 256, "px",
           "rocks projecting smaller are drawn with a coarse hull (0 = never)"},
          p.rock_coarse_px);
  v.field({"shadow_map_px", 0, 8192, "px", "baked shadow map size (0 = no shadows)"},
          p.shadow_map_px);
  v.field({"light_map_px", 16, 8192, "px", "baked terrain light map size (over the terrain)"},
          p.light_map_px);
}

}  // namespace roverloop::sim
