// Writes a camera sequence with its ground truth in the formats the field reads: PNG frames,
// 16-bit depth (mm) and instance ids, Middlebury .flo flow with a validity mask, TUM poses,
// OpenCV FileStorage intrinsics, the true FOE and rock TTCs per frame, and a contact sheet.
// Used by `roverloop render` and `roverloop record`.
//
// The files are written on a thread of their own, behind a bounded queue: PNG compression, the
// flow ground truth and the video encoder overlap with the next frames' rendering, and memory
// stays flat however long the sequence.
#pragma once

#include <Eigen/Geometry>
#include <condition_variable>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "sim/ground_truth.h"
#include "sim/renderer.h"
#include "tools/output_file.h"
#include "tools/video_writer.h"

namespace roverloop {

struct SequenceOptions {
  std::string rgb_dir = "rgb";  // `render` writes rgb/, `record` frames/
  bool gray = true;             // gray/ (what the navigator reads)
  bool video = false;           // video.mp4
  bool npy_depth = false;       // depth_npy/*.npy (float32 metres) besides the PNGs
  double fps = 7.0;
  int expected_frames = 0;  // spreads the contact sheet's 4 rows over them (0: the first 4)
  int queue_frames = 4;     // frames waiting for the writer at most; add() waits beyond it
};

// zlib level of every PNG: 1, its fastest (about 5 % larger files than level 3 and a third of
// its time), so that the writer keeps up with the camera.
constexpr int kPngCompression = 1;

class SequenceWriter {
 public:
  // Creates the folders; throws InputError when `dir` cannot be written.
  SequenceWriter(std::string dir, const sim::Intrinsics& K, SequenceOptions o);
  // Without finish() (an error on the way): the frames queued are dropped, the thread stops.
  ~SequenceWriter();
  SequenceWriter(const SequenceWriter&) = delete;
  SequenceWriter& operator=(const SequenceWriter&) = delete;

  // The next frame at time t: images, pose, and (from the second frame) the flow from the
  // previous frame, the true FOE and the true TTC of each visible rock (median over its pixels).
  // Copies the image and queues it for the writer. Throws the writer's InputError (a file that
  // could not be written) at the next add() or finish() after it happened.
  void add(double t_s, const sim::CameraImage& img, const Eigen::Isometry3d& X_WC);
  // Waits for the queued frames, writes camera.yaml and contact_sheet.png, closes the video and
  // puts poses.txt and foe_ttc.csv in place; returns the number of frames. Throws InputError
  // naming a file that could not be written.
  int finish();

  const std::string& dir() const { return dir_; }

 private:
  struct Frame {
    double t_s;
    sim::CameraImage img;
    Eigen::Isometry3d X_WC;
  };
  std::string path(const std::string& sub, int index, const char* ext) const;
  void write(const Frame& fr);  // on the writer thread
  void run();                   // the writer thread's loop
  void stop();                  // ends the thread after the frames queued (or at once: abort_)
  void rethrow_writer_error();
  std::string dir_;
  sim::Intrinsics K_;
  SequenceOptions o_;
  cv::Mat rays_;
  std::unique_ptr<OutputFile> poses_, foe_ttc_;
  std::unique_ptr<VideoWriter> video_;
  int index_ = 0;
  sim::CameraImage prev_;
  Eigen::Isometry3d prev_X_WC_ = Eigen::Isometry3d::Identity();
  double prev_t_ = 0;
  std::vector<cv::Mat> sheet_;  // rows: RGB | depth | instances | flow

  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Frame> queue_;
  bool closing_ = false, abort_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: it starts once everything it uses exists
};

cv::Mat colourise_depth(const cv::Mat& depth_m);  // turbo, 0..20 m, black = none
cv::Mat colourise_ids(const cv::Mat& ids);        // a colour per id, terrain grey, sky black

}  // namespace roverloop
