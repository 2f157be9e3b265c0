#include "sim/ground_truth.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace roverloop::sim {

FlowTruth flow_truth(const Intrinsics& K, const cv::Mat& rays, const CameraImage& prev,
                     const Eigen::Isometry3d& X_WC_prev, const CameraImage& now,
                     const Eigen::Isometry3d& X_WC_now, const TruthParams& p) {
  const int w = K.width, h = K.height;
  FlowTruth f;
  f.flow.create(h, w, CV_32FC2);
  f.valid.create(h, w, CV_8U);
  const Eigen::Isometry3d X_21 = X_WC_now.inverse() * X_WC_prev;  // frame t-1 -> frame t
  for (int v = 0; v < h; ++v) {
    const cv::Vec2f* ray = rays.ptr<cv::Vec2f>(v);
    const float* z1 = prev.depth_m.ptr<float>(v);
    const uint16_t* id = prev.instances.ptr<uint16_t>(v);
    cv::Vec2f* out = f.flow.ptr<cv::Vec2f>(v);
    uint8_t* ok = f.valid.ptr<uint8_t>(v);
    for (int u = 0; u < w; ++u) {
      out[u] = cv::Vec2f(0, 0);
      ok[u] = 0;
      if (id[u] == kRoverId) {  // moves with the camera
        ok[u] = 255;
        continue;
      }
      if (id[u] == kSkyId || z1[u] <= 0) continue;
      const Eigen::Vector3d p1(ray[u][0] * z1[u], ray[u][1] * z1[u], z1[u]);
      const Eigen::Vector3d p2 = X_21 * p1;
      if (p2.z() <= 0) continue;
      const Eigen::Vector2d q = K.project(p2);
      if (q.x() < 0 || q.y() < 0 || q.x() > w - 1 || q.y() > h - 1) continue;
      // visible in frame t: the point is not behind what frame t sees around it (the farthest of
      // the four pixels around q, so that steep depth gradients at grazing view do not count)
      const int iu = std::min(static_cast<int>(q.x()), w - 2);
      const int iv = std::min(static_cast<int>(q.y()), h - 2);
      float seen = 0;
      for (int k = 0; k < 4; ++k)
        seen = std::max(seen, now.depth_m.at<float>(iv + k / 2, iu + k % 2));
      if (seen <= 0 || p2.z() > seen * (1 + p.occlusion_rel) + p.occlusion_abs_m) continue;
      out[u] = cv::Vec2f(static_cast<float>(q.x() - u), static_cast<float>(q.y() - v));
      ok[u] = 255;
    }
  }
  return f;
}

std::optional<Eigen::Vector2d> foe_truth(const Intrinsics& K, const Eigen::Isometry3d& X_WC_prev,
                                         const Eigen::Isometry3d& X_WC_now) {
  // the camera's displacement, in frame t: from where it was to where it is
  const Eigen::Vector3d T = -(X_WC_now.inverse() * X_WC_prev).translation();
  if (T.z() <= 1e-9 || T.z() < 1e-3 * T.norm()) return std::nullopt;
  return K.project(T);
}

cv::Mat ttc_truth(const cv::Mat& rays, const CameraImage& now, const Eigen::Isometry3d& X_WC_prev,
                  const Eigen::Isometry3d& X_WC_now, double dt_s) {
  const int w = now.depth_m.cols, h = now.depth_m.rows;
  cv::Mat ttc(h, w, CV_32F);
  const Eigen::Isometry3d X_12 = X_WC_prev.inverse() * X_WC_now;  // frame t -> frame t-1
  for (int v = 0; v < h; ++v) {
    const cv::Vec2f* ray = rays.ptr<cv::Vec2f>(v);
    const float* z2 = now.depth_m.ptr<float>(v);
    float* out = ttc.ptr<float>(v);
    for (int u = 0; u < w; ++u) {
      if (z2[u] <= 0) {
        out[u] = 0;
        continue;
      }
      const Eigen::Vector3d p2(ray[u][0] * z2[u], ray[u][1] * z2[u], z2[u]);
      const double z1 = (X_12 * p2).z();
      const double rate = (z1 - z2[u]) / dt_s;  // depth shrinking per second
      out[u] =
          rate > 1e-9 ? static_cast<float>(z2[u] / rate) : std::numeric_limits<float>::infinity();
    }
  }
  return ttc;
}

void write_flo(const std::string& path, const FlowTruth& f) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) throw std::runtime_error(path + ": cannot write the flow file");
  const float tag = 202021.25f;  // "PIEH"
  const int32_t w = f.flow.cols, h = f.flow.rows;
  bool ok = std::fwrite(&tag, 4, 1, file) == 1 && std::fwrite(&w, 4, 1, file) == 1 &&
            std::fwrite(&h, 4, 1, file) == 1;
  std::vector<float> row(static_cast<size_t>(w) * 2);
  for (int v = 0; v < h && ok; ++v) {
    for (int u = 0; u < w; ++u) {
      const bool known = f.valid.at<uint8_t>(v, u) != 0;
      const cv::Vec2f d = f.flow.at<cv::Vec2f>(v, u);
      row[2 * u] = known ? d[0] : 1e10f;
      row[2 * u + 1] = known ? d[1] : 1e10f;
    }
    ok = std::fwrite(row.data(), sizeof(float), row.size(), file) == row.size();
  }
  if (std::fclose(file) != 0 || !ok) throw std::runtime_error(path + ": writing the flow failed");
}

cv::Mat colourise_flow(const FlowTruth& f, double max_px) {
  const int w = f.flow.cols, h = f.flow.rows;
  if (max_px <= 0)
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u)
        if (f.valid.at<uint8_t>(v, u))
          max_px = std::max(max_px, static_cast<double>(cv::norm(f.flow.at<cv::Vec2f>(v, u))));
  max_px = std::max(max_px, 1e-6);
  cv::Mat out(h, w, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      if (!f.valid.at<uint8_t>(v, u)) continue;
      const cv::Vec2f d = f.flow.at<cv::Vec2f>(v, u);
      const double hue = (std::atan2(-d[1], -d[0]) / M_PI + 1) * 3;  // 0..6
      const double sat = std::min(1.0, std::hypot(d[0], d[1]) / max_px);
      const int sector = static_cast<int>(hue) % 6;
      const double frac = hue - std::floor(hue);
      double rgb[3];
      const double p = 1 - sat, q = 1 - sat * frac, t = 1 - sat * (1 - frac);
      switch (sector) {
        case 0:
          rgb[0] = 1, rgb[1] = t, rgb[2] = p;
          break;
        case 1:
          rgb[0] = q, rgb[1] = 1, rgb[2] = p;
          break;
        case 2:
          rgb[0] = p, rgb[1] = 1, rgb[2] = t;
          break;
        case 3:
          rgb[0] = p, rgb[1] = q, rgb[2] = 1;
          break;
        case 4:
          rgb[0] = t, rgb[1] = p, rgb[2] = 1;
          break;
        default:
          rgb[0] = 1, rgb[1] = p, rgb[2] = q;
          break;
      }
      out.at<cv::Vec3b>(v, u) =
          cv::Vec3b(static_cast<uint8_t>(255 * rgb[2]), static_cast<uint8_t>(255 * rgb[1]),
                    static_cast<uint8_t>(255 * rgb[0]));
    }
  return out;
}

}  // namespace roverloop::sim
