// Output files whose every write is checked, written so that a reader never finds half of one.
//
// A regular file (or a name that does not exist yet) is written under a temporary name beside
// it and renamed over it once complete: the old file, or no file, until then; the whole new
// one after. With Sync::kDurable the data (and the folder entry) reach the disk first, so the
// rename cannot outlive the data in a power cut. A name that resolves to something that is not
// a regular file (a device such as /dev/null or /dev/stdout, a pipe) is written in place.
//
// Every failure (cannot create, a short write, a full disk, a failed close) is an InputError
// naming the file, the system's reason and the fix; nothing counts as written unless commit()
// returned.
#pragma once

#include <opencv2/core.hpp>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "tools/png_encoder.h"

namespace roverloop {

enum class Sync {
  kDurable,  // fsync the file and its folder before and after the rename (summaries, metadata)
  kRename,   // rename only: atomic for readers, not across a power cut (per-frame images)
};

class OutputFile {
 public:
  // Opens the temporary file (or the target in place); throws InputError when it cannot.
  explicit OutputFile(std::string path, Sync sync = Sync::kDurable);
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  // Not committed: the temporary file is removed and the target stays as it was.
  ~OutputFile();

  // Appends; buffered. Throws InputError on a failed write.
  void write(std::string_view data);
  template <class T>
  OutputFile& operator<<(const T& v) {
    if constexpr (std::is_convertible_v<const T&, std::string_view>) {
      write(std::string_view(v));
    } else {
      std::ostringstream os;
      os << v;
      write(os.str());
    }
    return *this;
  }
  // Flushes, syncs, closes and renames into place. Throws InputError naming the file when any
  // of it fails; after that the temporary file is gone and the target is untouched.
  void commit();

  const std::string& path() const { return path_; }
  bool committed() const { return committed_; }

 private:
  void flush();
  [[noreturn]] void fail(const char* what, int err);
  std::string path_;    // the name asked for
  std::string target_;  // where the data ends: path_ with symbolic links resolved
  std::string temp_;    // the temporary name; empty when writing in place
  Sync sync_;
  int fd_ = -1;
  std::string buffer_;
  bool committed_ = false;
};

// Creates the folder `dir` (and its parents) for a command's outputs, or checks that an existing
// one can be written into. Throws InputError naming the folder and the system's reason.
void make_output_folder(const std::string& dir);

// Checks, before any work, that the file `path` can be written later: its folder is created,
// and a temporary file beside it is opened and removed again (the file itself is not touched);
// a device or a pipe is only checked for write permission. Throws InputError as OutputFile
// does.
void check_writable(const std::string& path);

// The whole file at once.
void write_file(const std::string& path, std::string_view data, Sync sync = Sync::kDurable);

// Encodes `image` in the format named by the path's extension and writes it with write_file.
// A PNG (8 or 16 bits, 1, 3 or 4 channels) is encoded at zlib level `png_level` (kPngFast or
// 0-9, tools/png_encoder.h) without OpenCV's codecs; any other format, or another image type,
// goes to OpenCV's encoders with their defaults, in the media module. An extension no encoder
// knows is an InputError naming the file and the formats that work.
void write_image(const std::string& path, const cv::Mat& image, int png_level = kPngFast,
                 Sync sync = Sync::kRename);

}  // namespace roverloop
