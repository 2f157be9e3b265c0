// Focus of expansion by least squares on the flow vectors (the paper's eq. 3, solved by SVD).
//
// Each flow vector (u, v) at (x, y) defines a line through (x, y) along (u, v), and the FOE lies
// on all of them. The row of the line constraint, normalised by n = |(u, v)|, is
//   a = -v / n,  b = u / n,  c = (u y - v x) / n,   [a b] . FOE = c,
// so each residual is the point-to-line distance in pixels. The paper's printed eq. 4
// (a = -y/n, b = -x/n) is a misprint: it returns the wrong point on exact radial flow
// (docs/domain.md section 6). Outliers are trimmed by iterated refits.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "config/fields.h"

namespace roverloop::nav {

struct FoeParams {
  // shorter vectors carry no direction (docs/domain.md section 6: ~0.3 px)
  double min_flow_px = 0.3;
  int min_vectors = 6;             // fewer usable vectors: degenerate
  double min_conditioning = 0.02;  // smaller / larger eigenvalue of A^T A below this: the lines
                                   // are near-parallel (pure rotation or sideways motion)
  int trim_iterations = 3;         // refits after dropping outliers
  double trim_factor = 3.0;        // outlier: distance > trim_factor * median distance ...
  double trim_min_px = 1.0;        // ... and > trim_min_px
};

template <class V>
void visit_fields(FoeParams& p, V& v) {
  v.field({"min_flow_px", 0, 100, "px", "vectors shorter than this are not used"}, p.min_flow_px);
  v.field({"min_vectors", 2, 10000, "", "fewer usable vectors make the FOE degenerate"},
          p.min_vectors);
  v.field({"min_conditioning", 0, 1, "", "eigenvalue ratio below which lines are near-parallel"},
          p.min_conditioning);
  v.field({"trim_iterations", 0, 20, "", "outlier-trimming refits"}, p.trim_iterations);
  v.field({"trim_factor", 1, 100, "", "outlier distance in medians"}, p.trim_factor);
  v.field({"trim_min_px", 0, 1000, "px", "outlier distance floor"}, p.trim_min_px);
}

enum class FoeStatus { kOk, kTooFewVectors, kNoMotion, kNearParallel };
const char* to_string(FoeStatus s);

struct FoeResult {
  cv::Point2f foe{0.f, 0.f};  // pixels; may lie outside the image
  bool ok = false;
  FoeStatus status = FoeStatus::kTooFewVectors;
  double residual_px = 0.0;   // RMS point-to-line distance over the vectors used
  int vectors_in = 0;         // vectors offered
  int vectors_used = 0;       // vectors in the final fit (long enough, not trimmed)
  bool expanding = true;      // flow points away from the FOE (forward motion)
  double conditioning = 0.0;  // smaller / larger eigenvalue of the normal matrix
};

// Flow vectors as (previous position, current position) pairs.
struct FlowVector {
  cv::Point2f from, to;
};

class FoeEstimator {
 public:
  // The parameters must pass config::check_ranges(params, "foe") (the navigator checks all of its
  // parameters once).
  explicit FoeEstimator(const FoeParams& params);
  void estimate(const std::vector<FlowVector>& flow, FoeResult& out);
  void reserve(size_t vectors);  // later calls with at most this many vectors allocate nothing

 private:
  bool solve(cv::Point2f& foe, double& conditioning) const;
  FoeParams p_;
  struct Row {
    double a, b, c;
  };
  std::vector<Row> rows_;
  std::vector<unsigned char> use_;
  std::vector<double> dist_, median_;
};

}  // namespace roverloop::nav
