// Exact motion ground truth between two rendered frames of a static scene: dense optical flow
// (from the depth of frame t-1 and the two camera poses, occluded pixels invalid), the focus of
// expansion of the camera's translation and the time to contact of every pixel.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <optional>

#include "sim/renderer.h"

namespace roverloop::sim {

struct FlowTruth {
  cv::Mat flow;   // CV_32FC2 at the pixels of frame t-1: position in t minus position in t-1
  cv::Mat valid;  // CV_8U, 255 where the flow is known (seen in both frames, not sky)
};

struct TruthParams {
  double occlusion_rel = 0.03;  // a point is occluded in frame t when it lies this much (relative)
  double occlusion_abs_m = 0.02;  // plus this much behind the surface frame t sees there
};

// Flow from frame t-1 (depth, ids, pose) to frame t (depth, pose). Rover pixels (rigidly mounted
// with the camera) have zero flow.
FlowTruth flow_truth(const Intrinsics& K, const cv::Mat& rays, const CameraImage& prev,
                     const Eigen::Isometry3d& X_WC_prev, const CameraImage& now,
                     const Eigen::Isometry3d& X_WC_now, const TruthParams& p = {});

// The focus of expansion in frame t of the camera's translation since frame t-1, in pixels
// (distortion applied); none when the camera does not move forward.
std::optional<Eigen::Vector2d> foe_truth(const Intrinsics& K, const Eigen::Isometry3d& X_WC_prev,
                                         const Eigen::Isometry3d& X_WC_now);

// Time to contact (s) at each pixel of frame t: depth over the rate at which the point's depth
// shrinks, from the motion between the frames; +inf where the point does not approach, 0 for sky.
cv::Mat ttc_truth(const cv::Mat& rays, const CameraImage& now, const Eigen::Isometry3d& X_WC_prev,
                  const Eigen::Isometry3d& X_WC_now, double dt_s);

// Middlebury .flo (the format of cv::readOpticalFlow); invalid pixels get 1e10 as that format
// says for unknown flow. Throws std::runtime_error when the file cannot be written.
void write_flo(const std::string& path, const FlowTruth& f);

// Colour coding of flow (hue = direction, saturation = magnitude / max_px, black = invalid),
// BGR; max_px 0 = the largest valid magnitude.
cv::Mat colourise_flow(const FlowTruth& f, double max_px = 0);

}  // namespace roverloop::sim
