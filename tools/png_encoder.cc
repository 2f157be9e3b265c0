#include "tools/png_encoder.h"

#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <csetjmp>

namespace roverloop {

namespace {

void append(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<unsigned char>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}

void no_flush(png_structp) {}

// libpng reports errors by longjmp: only this frame, whose locals are trivial, is left by it.
bool write_png(png_structp png, png_infop info, const cv::Mat& image, int level,
               std::vector<unsigned char>* out, png_bytep* rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_write_fn(png, out, append, no_flush);
  if (level == kPngFast) {
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_compression_level(png, Z_BEST_SPEED);
    png_set_compression_strategy(png, Z_RLE);
  } else {
    png_set_compression_level(png, level);
    png_set_compression_strategy(png, Z_DEFAULT_STRATEGY);
  }
  const int channels = image.channels();
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.cols),
               static_cast<png_uint_32>(image.rows), image.depth() == CV_8U ? 8 : 16,
               channels == 1   ? PNG_COLOR_TYPE_GRAY
               : channels == 3 ? PNG_COLOR_TYPE_RGB
                               : PNG_COLOR_TYPE_RGB_ALPHA,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_set_bgr(png);                                // OpenCV keeps blue first; PNG wants red
  if (image.depth() == CV_16U) png_set_swap(png);  // PNG's samples are big-endian
  png_write_image(png, rows);
  png_write_end(png, info);
  return true;
}

}  // namespace

bool encode_png(const cv::Mat& image, int level, std::vector<unsigned char>& out) {
  out.clear();
  const int channels = image.channels();
  if (image.empty() || (image.depth() != CV_8U && image.depth() != CV_16U) ||
      (channels != 1 && channels != 3 && channels != 4))
    return false;
  std::vector<png_bytep> rows(static_cast<size_t>(image.rows));
  for (int r = 0; r < image.rows; ++r)  // libpng copies each row before it transforms it
    rows[static_cast<size_t>(r)] = const_cast<png_bytep>(image.ptr<unsigned char>(r));
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  const bool ok =
      info && write_png(png, info, image,
                        level == kPngFast ? level : std::clamp(level, kPngLevelMin, kPngLevelMax),
                        &out, rows.data());
  png_destroy_write_struct(&png, info ? &info : nullptr);
  if (!ok) out.clear();
  return ok;
}

}  // namespace roverloop
