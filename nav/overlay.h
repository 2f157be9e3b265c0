// Draws a Decision over its frame, like the paper's Fig. 2 and Fig. 5: corners, clusters in
// distinct colours with their mean TTC, flow vectors, the FOE, the target and the command.
#pragma once

#include <opencv2/core.hpp>

#include "nav/navigator.h"

namespace roverloop::nav {

struct OverlayStyle {
  int scale = 2;           // output pixels per input pixel (text needs room)
  double flow_gain = 3.0;  // flow vectors are drawn this many times longer
};

// `image` is the frame the decision was made on (gray or BGR); `out` receives a BGR image.
void draw_overlay(const cv::Mat& image, const Decision& d, cv::Mat& out,
                  const OverlayStyle& style = {});

// The colour of cluster `i` (BGR), shared with other views of the same run.
cv::Scalar cluster_colour(int i);

}  // namespace roverloop::nav
