#include "tools/synthetic.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

namespace roverloop::synth {

cv::Mat texture(cv::Size size, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  cv::Mat acc(size, CV_32F, cv::Scalar(0));
  // octaves of value noise: random grids upsampled with cubic interpolation
  float amp = 1.f, total = 0.f;
  for (int cell = 64; cell >= 2; cell /= 2) {
    cv::Mat grid(size.height / cell + 3, size.width / cell + 3, CV_32F);
    for (int y = 0; y < grid.rows; ++y)
      for (int x = 0; x < grid.cols; ++x) grid.at<float>(y, x) = u(rng);
    cv::Mat up;
    cv::resize(grid, up, cv::Size(grid.cols * cell, grid.rows * cell), 0, 0, cv::INTER_CUBIC);
    acc += amp * up(cv::Rect(cell, cell, size.width, size.height));
    total += amp;
    amp *= 0.75f;
  }
  acc /= total;
  // pebbles: dark and bright blobs give corners at the pixel scale
  const int n = size.area() / 400;
  for (int i = 0; i < n; ++i) {
    const cv::Point c(static_cast<int>(u(rng) * size.width),
                      static_cast<int>(u(rng) * size.height));
    const cv::Size ax(1 + static_cast<int>(u(rng) * 4), 1 + static_cast<int>(u(rng) * 4));
    const float v = u(rng) < 0.5f ? 0.1f : 0.9f;
    cv::ellipse(acc, c, ax, u(rng) * 180.0, 0, 360, cv::Scalar(v), cv::FILLED, cv::LINE_8);
  }
  // a camera-like point spread: band-limited, so sub-pixel shifts are well defined
  cv::GaussianBlur(acc, acc, cv::Size(0, 0), 0.7);
  cv::Mat out;
  cv::normalize(acc, acc, 0, 255, cv::NORM_MINMAX);
  acc.convertTo(out, CV_8U);
  return out;
}

SceneRenderer::SceneRenderer(const Scene& scene) : scene_(scene) {
  for (const Plane& p : scene_.planes) {
    // texture big enough for the plane's extent, or the view at frame 0 with margin
    cv::Size2d m = p.extent_m.empty() ? cv::Size2d(2.0 * p.z_m * scene_.size.width / scene_.f_px,
                                                   2.0 * p.z_m * scene_.size.height / scene_.f_px)
                                      : p.extent_m.size();
    const int w = std::max(64, static_cast<int>(std::ceil(m.width * p.texture_px_per_m)) + 8);
    const int h = std::max(64, static_cast<int>(std::ceil(m.height * p.texture_px_per_m)) + 8);
    cv::Mat t = texture(cv::Size(w, h), p.seed);
    if (p.contrast != 1.0) t.convertTo(t, CV_8U, p.contrast, 128.0 * (1.0 - p.contrast));
    textures_.push_back(t);
  }
}

cv::Mat SceneRenderer::render(int frame) const {
  const cv::Point3d cam = scene_.velocity_m_per_frame * frame;
  cv::Mat out(scene_.size, CV_8U, cv::Scalar(0));
  for (size_t i = 0; i < scene_.planes.size(); ++i) {
    const Plane& p = scene_.planes[i];
    const double z = p.z_m - cam.z;
    if (z <= 0.05) continue;
    // image pixel q -> world X = (q - c) z / f + cam -> texture pixel (X - X0) * ppm
    const cv::Point2d origin = p.extent_m.empty()
                                   ? cv::Point2d(-0.5 * textures_[i].cols / p.texture_px_per_m,
                                                 -0.5 * textures_[i].rows / p.texture_px_per_m)
                                   : p.extent_m.tl();
    const double k = z / scene_.f_px * p.texture_px_per_m;
    cv::Matx23d inv(k, 0, (cam.x - origin.x) * p.texture_px_per_m - k * scene_.c.x,  //
                    0, k, (cam.y - origin.y) * p.texture_px_per_m - k * scene_.c.y);
    cv::Mat layer;
    cv::warpAffine(textures_[i], layer, inv, scene_.size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_REFLECT);
    if (p.extent_m.empty()) {
      layer.copyTo(out);
    } else {
      cv::Mat mask(textures_[i].size(), CV_8U, cv::Scalar(255)), warped;
      cv::warpAffine(mask, warped, inv, scene_.size, cv::INTER_NEAREST | cv::WARP_INVERSE_MAP,
                     cv::BORDER_CONSTANT, cv::Scalar(0));
      layer.copyTo(out, warped);
    }
  }
  return out;
}

cv::Point2d SceneRenderer::true_foe() const {
  const cv::Point3d& v = scene_.velocity_m_per_frame;
  return scene_.c + cv::Point2d(scene_.f_px * v.x / v.z, scene_.f_px * v.y / v.z);
}

double SceneRenderer::ttc_frames(int plane, int frame) const {
  const cv::Point3d& v = scene_.velocity_m_per_frame;
  return (scene_.planes[plane].z_m - v.z * frame) / v.z;
}

Scene rock_on_left_scene(int side) {
  Scene s;
  s.fps = 7.0;
  s.velocity_m_per_frame = {0.0, 0.0, 0.3 / s.fps};
  Plane far;
  far.z_m = 12.0;
  far.texture_px_per_m = 60.0;
  far.seed = 11;
  far.contrast = 0.35;
  Plane rock;
  rock.z_m = 2.6;
  // a 0.5 m wide rock whose inner edge is 0.1 m from the line of travel
  rock.extent_m = side < 0 ? cv::Rect2d(-0.6, -0.25, 0.5, 0.5) : cv::Rect2d(0.1, -0.25, 0.5, 0.5);
  rock.texture_px_per_m = 300.0;
  rock.seed = 23;
  s.planes = {far, rock};
  return s;
}

cv::Mat translated(const cv::Mat& tex, cv::Size size, cv::Point2d shift) {
  const cv::Point2d o((tex.cols - size.width) / 2.0, (tex.rows - size.height) / 2.0);
  cv::Matx23d m(1, 0, -o.x + shift.x, 0, 1, -o.y + shift.y);
  cv::Mat out;
  cv::warpAffine(tex, out, m, size, cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

}  // namespace roverloop::synth
