#include "tools/output_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "tools/input_error.h"
#include "tools/media.h"

namespace roverloop {
namespace fs = std::filesystem;

namespace {

constexpr size_t kBufferBytes = 1 << 20;  // written through to the file past this much
constexpr int kMaxLinks = 40;             // symbolic links followed at most (the kernel's ELOOP)

// distinct temporary names for several files in flight in one process
std::atomic<unsigned> temp_counter{0};

// `p` with its symbolic links followed (also a dangling one: its target is where we write)
fs::path resolve_links(fs::path p) {
  std::error_code ec;
  for (int i = 0; i < kMaxLinks && fs::is_symlink(p, ec); ++i) {
    const fs::path link = fs::read_symlink(p, ec);
    if (ec) break;
    p = link.is_absolute() ? link : p.parent_path() / link;
  }
  return p;
}

void sync_folder(const fs::path& dir) {
  const int fd = open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;  // the data is renamed already; a folder we cannot open cannot be synced
  fsync(fd);
  close(fd);
}

}  // namespace

OutputFile::OutputFile(std::string path, Sync sync) : path_(std::move(path)), sync_(sync) {
  const fs::path target = resolve_links(path_);
  target_ = target.string();
  std::error_code ec;
  const fs::file_status st = fs::status(target, ec);
  if (fs::is_directory(st))
    throw InputError(path_ + ": is a folder; give a file name, or remove the folder");
  if (fs::exists(st) && !fs::is_regular_file(st)) {
    // a device or a pipe: no rename is possible, the data goes in as it comes
    fd_ = open(target_.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd_ < 0) fail("cannot open", errno);
    return;
  }
  std::string name = ".";
  name.append(target.filename().string())
      .append(".tmp-")
      .append(std::to_string(getpid()))
      .append("-")
      .append(std::to_string(temp_counter.fetch_add(1)));
  temp_ = (target.parent_path() / name).string();
  fd_ = open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd_ < 0) {
    const int err = errno;
    temp_.clear();  // nothing was created
    fail("cannot create", err);
  }
}

OutputFile::~OutputFile() {
  if (fd_ >= 0) close(fd_);
  if (!committed_ && !temp_.empty()) unlink(temp_.c_str());
}

void OutputFile::write(std::string_view data) {
  if (fd_ < 0) throw std::logic_error(path_ + ": write after commit");
  buffer_.append(data);
  if (buffer_.size() >= kBufferBytes) flush();
}

void OutputFile::flush() {
  size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("cannot write", n < 0 ? errno : ENOSPC);
    done += static_cast<size_t>(n);
  }
  buffer_.clear();
}

void OutputFile::commit() {
  if (committed_) return;
  flush();
  // (a device has nothing to sync, and some refuse fsync: only files are synced)
  if (!temp_.empty() && sync_ == Sync::kDurable && fsync(fd_) != 0) fail("cannot sync", errno);
  const int fd = fd_;
  fd_ = -1;
  if (close(fd) != 0) fail("cannot close", errno);
  if (!temp_.empty()) {
    if (rename(temp_.c_str(), target_.c_str()) != 0) fail("cannot rename into place", errno);
    if (sync_ == Sync::kDurable) sync_folder(fs::path(target_).parent_path());
  }
  committed_ = true;
}

void OutputFile::fail(const char* what, int err) {
  if (fd_ >= 0) close(fd_);
  fd_ = -1;
  if (!temp_.empty()) unlink(temp_.c_str());
  temp_.clear();
  throw InputError(path_ + ": " + what + " (" + std::strerror(err) +
                   "); nothing was written there: free some space, fix the permissions, or choose "
                   "another output folder");
}

void make_output_folder(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw InputError(dir + ": cannot create the output folder (" + ec.message() +
                     "); choose another output folder");
  if (access(dir.c_str(), W_OK | X_OK) != 0) {
    const int err = errno;
    throw InputError(dir + ": cannot write into the output folder (" + std::strerror(err) +
                     "); fix its permissions or choose another output folder");
  }
}

void check_writable(const std::string& path) {
  if (fs::path(path).filename().empty()) throw InputError(path + ": is a folder; give a file name");
  const fs::path target = resolve_links(path);
  std::error_code ec;
  const fs::file_status st = fs::status(target, ec);
  if (fs::exists(st) && !fs::is_regular_file(st) && !fs::is_directory(st)) {
    // a device or a pipe is written in place: opening one now could block or end its reader
    if (access(target.c_str(), W_OK) != 0) {
      const int err = errno;
      throw InputError(path + ": cannot open (" + std::strerror(err) +
                       "); fix the permissions or choose another file");
    }
    return;
  }
  const fs::path parent = target.parent_path();
  if (!parent.empty()) make_output_folder(parent.string());
  OutputFile probe(path);  // a temporary file beside it, not committed: it goes again
}

void write_file(const std::string& path, std::string_view data, Sync sync) {
  OutputFile f(path, sync);
  f.write(data);
  f.commit();
}

void write_image(const std::string& path, const cv::Mat& image, int png_level, Sync sync) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  std::vector<uchar> bytes;
  bool ok = ext == ".png" && encode_png(image, png_level, bytes);
  if (!ok && !ext.empty()) {
    try {
      ok = media::api().encode(ext, image, bytes, {});
    } catch (const cv::Exception&) {
      ok = false;
    }
  }
  if (!ok)
    throw InputError(path + ": no image writer for '" + (ext.empty() ? "(no extension)" : ext) +
                     "' and this image; name it .png (or .jpg, .bmp, .tif, .pgm)");
  write_file(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
             sync);
}

}  // namespace roverloop
