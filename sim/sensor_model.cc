#include "sim/sensor_model.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <type_traits>

#include "sim/random.h"

namespace roverloop::sim {

SensorModel::SensorModel(const CameraParams& p, uint64_t seed) : p_(p), noise_(seed) {
  std::normal_distribution<float> normal(0.f, 1.f);
  normal_table_.resize(4096);
  for (float& z : normal_table_) z = normal(noise_);
  for (int level = 0; level < 256; ++level)
    sigma_of_level_.push_back(static_cast<float>(
        std::sqrt(p.read_noise_grey * p.read_noise_grey +
                  (p.electrons_per_grey > 0 ? level / p.electrons_per_grey : 0.0))));
  for (int s = 0; s < 256; ++s) {
    exposed_of_input_.push_back(static_cast<float>(s) * static_cast<float>(p.gain));
    sigma_of_input_.push_back(
        sigma_of_level_[std::clamp(static_cast<int>(exposed_of_input_.back()), 0, 255)]);
  }
}

cv::Mat SensorModel::lens(const cv::Mat& colour) {
  if (p_.psf_sigma_px <= 0) return colour;
  cv::GaussianBlur(colour, blurred_, cv::Size(), p_.psf_sigma_px, p_.psf_sigma_px,
                   cv::BORDER_REPLICATE);
  return blurred_;
}

void SensorModel::expose(const cv::Mat& colour, CameraImage& out) {
  CV_Assert(colour.isContinuous() && colour.cols == p_.width_px && colour.rows == p_.height_px &&
            colour.channels() >= 3);
  if (colour.depth() == CV_8U)
    expose(colour.ptr<unsigned char>(), colour.channels(), out);
  else if (colour.depth() == CV_32F)
    expose(colour.ptr<float>(), colour.channels(), out);
  else
    CV_Error(cv::Error::StsUnsupportedFormat, "sensor: colour must be CV_8U or CV_32F");
}

// Standard normal draws come from the table, indexed by 12 bits of a hash of (this frame's key
// from the generator, pixel): one hash gives a pixel's three draws.
template <class T>
void SensorModel::expose(const T* colour, int channels, CameraImage& out) {
  const int w = p_.width_px, h = p_.height_px;
  out.rgb.create(h, w, CV_8UC3);
  out.gray.create(h, w, CV_8UC1);
  const bool noisy = p_.read_noise_grey > 0 || p_.electrons_per_grey > 0;
  const float gain = static_cast<float>(p_.gain);
  const uint64_t key = noise_();
  const float* table = normal_table_.data();
  const float* sigma = sigma_of_level_.data();
  const float* exposed = exposed_of_input_.data();  // (an 8-bit input's)
  const float* sigma_of_input = sigma_of_input_.data();
  for (int r = 0; r < h; ++r) {
    const T* src = colour + static_cast<size_t>(r) * w * channels;
    unsigned char* dst = out.rgb.ptr<unsigned char>(r);
    unsigned char* grey = out.gray.ptr<unsigned char>(r);
    for (int c = 0; c < w; ++c) {
      uint64_t bits = noisy ? splitmix64(key + static_cast<uint64_t>(r) * w + c) : 0;
      int q[3];
      for (int k = 0; k < 3; ++k) {
        float v, sd;
        if constexpr (std::is_same_v<T, unsigned char>) {
          v = exposed[src[channels * c + k]];
          sd = sigma_of_input[src[channels * c + k]];
        } else {
          v = static_cast<float>(src[channels * c + k]) * gain;
          sd = sigma[std::clamp(static_cast<int>(v), 0, 255)];
        }
        if (noisy) {
          v += sd * table[bits & 0xfff];
          bits >>= 12;
        }
        q[k] = static_cast<int>(std::clamp(v, 0.f, 255.f) + 0.5f);
        dst[3 * c + k] = static_cast<unsigned char>(q[k]);
      }
      // ITU-R BT.601 luma in 14-bit fixed point, the weights of cv::COLOR_RGB2GRAY
      grey[c] = static_cast<unsigned char>((4899 * q[0] + 9617 * q[1] + 1868 * q[2] + 8192) >> 14);
    }
  }
}

}  // namespace roverloop::sim
