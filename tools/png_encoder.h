// PNG files with libpng alone. OpenCV's imgcodecs would do it too, but it links about 200 more
// shared libraries (GDAL, GDCM, OpenEXR ...) whose loading costs every process about 0.15 s;
// the simulator's own outputs (frames, depth, ids, maps) are all PNG.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace roverloop {

// zlib's levels: 0 stores, 9 packs hardest.
constexpr int kPngLevelMin = 0, kPngLevelMax = 9;
// No level asked for: zlib's fastest level with its run-length strategy, every row filtered by
// its left neighbour's difference (what cv::imwrite does without IMWRITE_PNG_COMPRESSION).
constexpr int kPngFast = -1;

// Encodes `image` (CV_8U or CV_16U; 1, 3 or 4 channels in OpenCV's BGR(A) order) as a PNG at
// zlib level `level` (kPngFast, or 0-9; clamped) into `out`: the bytes cv::imencode(".png")
// gives for the same image and IMWRITE_PNG_COMPRESSION level (or none for kPngFast). Returns
// false, with `out` empty, for any other type or an empty image.
bool encode_png(const cv::Mat& image, int level, std::vector<unsigned char>& out);

}  // namespace roverloop
