#include "tools/sequence_writer.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "tools/input_error.h"
#include "tools/output_file.h"

namespace roverloop {
namespace fs = std::filesystem;

cv::Mat colourise_depth(const cv::Mat& d) {
  cv::Mat n, c;
  d.convertTo(n, CV_8U, 255.0 / 20.0);  // 0..20 m
  cv::applyColorMap(n, c, cv::COLORMAP_TURBO);
  c.setTo(cv::Scalar(0, 0, 0), d == 0);
  return c;
}

cv::Mat colourise_ids(const cv::Mat& ids) {
  cv::Mat c(ids.size(), CV_8UC3);
  for (int r = 0; r < ids.rows; ++r)
    for (int k = 0; k < ids.cols; ++k) {
      const uint32_t id = ids.at<uint16_t>(r, k);
      const uint32_t h = id * 2654435761u;
      c.at<cv::Vec3b>(r, k) = id == 0 ? cv::Vec3b(60, 60, 60)
                              : id == sim::kSkyId
                                  ? cv::Vec3b(0, 0, 0)
                                  : cv::Vec3b(h & 255, (h >> 8) & 255, (h >> 16) & 255);
    }
  return c;
}

namespace {

void write_npy(const std::string& path, const cv::Mat& f32) {
  OutputFile out(path, Sync::kRename);
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" +
                       std::to_string(f32.rows) + ", " + std::to_string(f32.cols) + "), }";
  header.append(63 - (10 + header.size()) % 64, ' ');  // pad so the data starts at 64 bytes
  header += '\n';
  const uint16_t len = static_cast<uint16_t>(header.size());
  out.write(std::string_view("\x93NUMPY\x01\x00", 8));
  out.write(std::string_view(reinterpret_cast<const char*>(&len), 2));
  out.write(header);
  for (int r = 0; r < f32.rows; ++r)
    out.write(std::string_view(reinterpret_cast<const char*>(f32.ptr<float>(r)),
                               static_cast<size_t>(f32.cols) * sizeof(float)));
  out.commit();
}

void imwrite_or_throw(const std::string& path, const cv::Mat& m) {
  write_image(path, m, kPngCompression);
}

}  // namespace

SequenceWriter::SequenceWriter(std::string dir, const sim::Intrinsics& K, SequenceOptions o)
    : dir_(std::move(dir)), K_(K), o_(std::move(o)), rays_(K.rays()) {
  std::vector<std::string> subs = {o_.rgb_dir, "depth", "instances", "flow", "flow_valid"};
  if (o_.gray) subs.push_back("gray");
  if (o_.npy_depth) subs.push_back("depth_npy");
  make_output_folder(dir_);
  for (const std::string& s : subs) make_output_folder((fs::path(dir_) / s).string());
  poses_ = std::make_unique<OutputFile>((fs::path(dir_) / "poses.txt").string());
  foe_ttc_ = std::make_unique<OutputFile>((fs::path(dir_) / "foe_ttc.csv").string());
  *poses_ << "# timestamp tx ty tz qx qy qz qw (camera in world, TUM format)\n";
  *foe_ttc_ << "frame,time_s,foe_x_px,foe_y_px,rock_id,rock_ttc_s,rock_pixels\n";
  if (o_.video)
    video_ = std::make_unique<VideoWriter>((fs::path(dir_) / "video.mp4").string(), o_.fps);
  thread_ = std::thread([this] { run(); });
}

SequenceWriter::~SequenceWriter() {
  {
    std::lock_guard lock(mutex_);
    abort_ = true;
  }
  stop();
}

void SequenceWriter::stop() {
  {
    std::lock_guard lock(mutex_);
    closing_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void SequenceWriter::run() {
  std::unique_lock lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return !queue_.empty() || closing_ || abort_; });
    if (abort_ || queue_.empty()) return;  // aborted, or closing with nothing left
    const Frame fr = std::move(queue_.front());
    lock.unlock();
    std::exception_ptr error;
    try {
      write(fr);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    queue_.pop_front();  // only now: the frame under way counts against the queue's bound
    if (error) {
      error_ = error;
      abort_ = true;  // no frame after a failed one: the sequence would have a gap
    }
    changed_.notify_all();
  }
}

void SequenceWriter::rethrow_writer_error() {
  std::lock_guard lock(mutex_);
  if (error_) std::rethrow_exception(error_);
}

void SequenceWriter::add(double t_s, const sim::CameraImage& img, const Eigen::Isometry3d& X_WC) {
  Frame fr{t_s,
           {img.rgb.clone(), o_.gray ? img.gray.clone() : cv::Mat(), img.depth_m.clone(),
            img.instances.clone()},
           X_WC};
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] {
    return error_ || static_cast<int>(queue_.size()) < std::max(1, o_.queue_frames);
  });
  if (error_) std::rethrow_exception(error_);
  queue_.push_back(std::move(fr));
  lock.unlock();
  changed_.notify_all();
}

std::string SequenceWriter::path(const std::string& sub, int index, const char* ext) const {
  char name[32];
  std::snprintf(name, sizeof name, "%06d.%s", index, ext);
  return (fs::path(dir_) / sub / name).string();
}

void SequenceWriter::write(const Frame& fr) {
  const double t_s = fr.t_s;
  const sim::CameraImage& img = fr.img;
  const Eigen::Isometry3d& X_WC = fr.X_WC;
  const int f = index_++;
  cv::Mat bgr;
  cv::cvtColor(img.rgb, bgr, cv::COLOR_RGB2BGR);
  imwrite_or_throw(path(o_.rgb_dir, f, "png"), bgr);
  if (o_.gray) imwrite_or_throw(path("gray", f, "png"), img.gray);
  cv::Mat mm;
  img.depth_m.convertTo(mm, CV_16U, 1000.0);  // saturates beyond 65.535 m; 0 = none
  imwrite_or_throw(path("depth", f, "png"), mm);
  if (o_.npy_depth) write_npy(path("depth_npy", f, "npy"), img.depth_m);
  imwrite_or_throw(path("instances", f, "png"), img.instances);
  if (video_) video_->write(bgr);
  const Eigen::Quaterniond q(X_WC.rotation());
  char line[256];
  std::snprintf(line, sizeof line, "%.6f %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n", t_s,
                X_WC.translation().x(), X_WC.translation().y(), X_WC.translation().z(), q.x(),
                q.y(), q.z(), q.w());
  *poses_ << line;

  // contact sheet rows: frames 0, 1, the middle and the last expected one (or the first four)
  const int n = o_.expected_frames;
  const bool sheet_row =
      n >= 4 ? (f == 0 || f == 1 || f == n / 2 || f == n - 1) : sheet_.size() < 4;
  cv::Mat flow_colour(img.rgb.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  if (f > 0) {
    const sim::FlowTruth flow = sim::flow_truth(K_, rays_, prev_, prev_X_WC_, img, X_WC);
    sim::write_flo(path("flow", f, "flo"), flow);
    imwrite_or_throw(path("flow_valid", f, "png"), flow.valid);
    if (sheet_row) flow_colour = sim::colourise_flow(flow);
    const auto foe = sim::foe_truth(K_, prev_X_WC_, X_WC);
    const cv::Mat ttc = sim::ttc_truth(rays_, img, prev_X_WC_, X_WC, t_s - prev_t_);
    std::map<uint16_t, std::vector<float>> by_rock;
    for (int v = 0; v < ttc.rows; ++v)
      for (int u = 0; u < ttc.cols; ++u) {
        const uint16_t id = img.instances.at<uint16_t>(v, u);
        if (id != 0 && id < sim::kRoverId) by_rock[id].push_back(ttc.at<float>(v, u));
      }
    char foe_txt[64] = ",";
    if (foe) std::snprintf(foe_txt, sizeof foe_txt, "%.3f,%.3f", foe->x(), foe->y());
    auto row = [&](const std::string& rest) {
      std::ostringstream os;
      os << f << ',' << t_s << ',' << foe_txt << ',' << rest << '\n';
      foe_ttc_->write(os.str());
    };
    if (by_rock.empty()) row(",,0");
    for (auto& [id, v] : by_rock) {
      std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
      row(std::to_string(id) + "," + std::to_string(v[v.size() / 2]) + "," +
          std::to_string(v.size()));
    }
  }
  if (sheet_row) {
    cv::Mat row;
    cv::hconcat(std::vector<cv::Mat>{bgr, colourise_depth(img.depth_m),
                                     colourise_ids(img.instances), flow_colour},
                row);
    sheet_.push_back(row);
  }
  prev_ = img;  // the frame's own copies (add() made them)
  prev_X_WC_ = X_WC;
  prev_t_ = t_s;
}

int SequenceWriter::finish() {
  stop();
  rethrow_writer_error();
  // OpenCV's FileStorage in memory (it cannot report a failed write), then a checked write
  cv::FileStorage fsw(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fsw << "image_width" << K_.width << "image_height" << K_.height;
  fsw << "camera_matrix" << (cv::Mat_<double>(3, 3) << K_.fx, 0, K_.cx, 0, K_.fy, K_.cy, 0, 0, 1);
  fsw << "distortion_coefficients" << (cv::Mat_<double>(1, 5) << K_.k1, K_.k2, 0, 0, 0);
  write_file((fs::path(dir_) / "camera.yaml").string(), fsw.releaseAndGetString());
  if (!sheet_.empty()) {
    cv::Mat sheet;
    cv::vconcat(sheet_, sheet);
    imwrite_or_throw((fs::path(dir_) / "contact_sheet.png").string(), sheet);
  }
  if (video_) video_->close();
  poses_->commit();
  foe_ttc_->commit();
  return index_;
}

}  // namespace roverloop
