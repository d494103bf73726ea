#include <fcntl.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <mutex>
#include <thread>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "codec.hpp"
#include "myxo/render.hpp"

namespace myxo::render {
namespace {
bool ends_with(const std::string& s, const std::string& e) {
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}
void make_parent(const std::filesystem::path& p) {
  std::error_code ec;
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path(), ec);
}
std::string reason(int err) { return std::error_code(err, std::generic_category()).message(); }

// Bytes the file system of `path` (or of its folder) can still take from this process; -1 if unknown.
long long free_bytes(const std::string& path) {
  struct statvfs fs {};
  std::filesystem::path p(path);
  if (::statvfs(path.c_str(), &fs) != 0) {
    const std::string dir = p.has_parent_path() ? p.parent_path().string() : std::string(".");
    if (::statvfs(dir.c_str(), &fs) != 0) return -1;
  }
  return static_cast<long long>(::geteuid() == 0 ? fs.f_bfree : fs.f_bavail) * static_cast<long long>(fs.f_frsize);
}

// Sends this process's stderr to /dev/null while in scope (FFmpeg logs there by itself).
class QuietStderr {
 public:
  QuietStderr() : saved_(::dup(STDERR_FILENO)) {
    const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved_ >= 0 && null >= 0) ::dup2(null, STDERR_FILENO);
    if (null >= 0) ::close(null);
  }
  ~QuietStderr() {
    if (saved_ < 0) return;
    ::dup2(saved_, STDERR_FILENO);
    ::close(saved_);
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  int saved_;
};

// The whole buffer into a new file at `path`, every write and the close checked.
void write_all(const std::string& path, const std::vector<uchar>& bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) throw std::runtime_error(path + ": cannot write (" + reason(errno) + ")");
  for (size_t done = 0; done < bytes.size();) {
    const ssize_t w = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      const int err = w < 0 ? errno : EIO;
      ::close(fd);
      ::unlink(path.c_str());
      throw std::runtime_error(path + ": cannot write (" + reason(err) + "); the partial file was removed");
    }
    done += static_cast<size_t>(w);
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(path.c_str());
    throw std::runtime_error(path + ": cannot write (" + reason(err) + "); the partial file was removed");
  }
}
}  // namespace

// Frames are encoded on a worker thread so that drawing the next frame overlaps
// with encoding this one. The queue is short (a few frames), so memory stays bounded
// and a slow encoder makes write() wait rather than pile up frames.
struct VideoWriter::Impl {
  const codec::Api* codec = nullptr;  // the encoder module (codec.hpp), for a movie
  void* video = nullptr;              // its movie writer, or none (a PNG sequence: write_png)
  std::string pattern;  // PNG sequence when non-empty
  std::string path;
  cv::Size size;
  bool open = false;

  static constexpr size_t kQueue = 3;
  std::thread worker;
  std::mutex mutex;
  std::condition_variable changed;
  std::deque<cv::Mat> queue;
  bool stopping = false;
  std::string error;  // first failure on the worker, rethrown by write()/close()
  int encoded = 0;

  void encode(const cv::Mat& bgr) {
    if (!pattern.empty()) {
      std::vector<char> buf(pattern.size() + 32);
      std::snprintf(buf.data(), buf.size(), pattern.c_str(), encoded);
      write_png(buf.data(), bgr);
    } else {
      codec->video_write(video, bgr);
    }
    ++encoded;
  }

  void run() {
    for (;;) {
      cv::Mat next;
      {
        std::unique_lock<std::mutex> lock(mutex);
        changed.wait(lock, [&] { return stopping || !queue.empty(); });
        if (queue.empty()) return;  // stopping and drained
        next = std::move(queue.front());
        queue.pop_front();
      }
      changed.notify_all();
      try {
        if (error.empty()) encode(next);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex);
        error = e.what();
      }
    }
  }

  void rethrow() {
    if (!error.empty()) throw std::runtime_error(error);
  }

  // Ends the worker (after the queued frames) and closes the encoder.
  void finish() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      stopping = true;
    }
    changed.notify_all();
    if (worker.joinable()) worker.join();
    if (video) codec->video_close(video);
    video = nullptr;
    open = false;
  }

  // Ends the movie after a failure: the encoder closed, a partial regular file removed.
  [[noreturn]] void discard(const std::string& why) {
    finish();
    std::error_code ec;
    const bool removed = std::filesystem::is_regular_file(path, ec) && std::filesystem::remove(path, ec);
    throw std::runtime_error(path + ": " + why + (removed ? "; the partial movie was removed" : ""));
  }

  std::string disk_note() const {
    const long long free = free_bytes(path);
    if (free < 0) return "";
    return free < 64 * 1024 ? "; its file system is full" : "; its file system has " + std::to_string(free >> 10) + " KiB free";
  }

  // OpenCV's encoder reports no write errors: after release(), read the movie back (its frame
  // count, as a player sees it). A device is probed with one byte (/dev/full fails); a pipe is
  // taken on trust.
  void verify() {
    if (!pattern.empty() || encoded == 0) return;
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) discard("the movie file is missing after encoding (" + reason(errno) + ")");
    if (S_ISCHR(st.st_mode)) {
      const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
      const bool ok = fd >= 0 && ::write(fd, "", 1) == 1;
      const int err = errno;
      if (fd >= 0) ::close(fd);
      if (!ok) throw std::runtime_error(path + ": cannot write (" + reason(err) + ")");
      return;
    }
    if (!S_ISREG(st.st_mode)) return;
    double n = -1;
    bool last = false;  // the last frame decodes (a truncated AVI still has a rewritten header)
    {
      QuietStderr quiet;  // FFmpeg's own complaint ("moov atom not found"): ours is the one line
      codec->video_probe(path, size.width, size.height, n, last);
    }
    if (n == encoded && last) return;
    if (n == encoded) discard("the movie's last frame does not decode (" + std::to_string(encoded) + " frames encoded" + disk_note() + ")");
    discard(n < 0 ? "the movie written is unreadable (" + std::to_string(encoded) + " frames encoded" + disk_note() + ")"
                  : "the movie reads back " + std::to_string(static_cast<long>(n)) + " of " + std::to_string(encoded) +
                        " frames encoded" + disk_note());
  }
};

void write_png(const std::string& path, const cv::Mat& bgr) {
  if (bgr.empty()) throw std::runtime_error("write_png: empty image for " + path);
  make_parent(path);
  std::vector<uchar> png;  // encoded in memory, then written with every write checked
  std::string err;
  if (!codec::api().encode_png(bgr, 6, png, err))
    throw std::runtime_error("write_png: cannot encode " + path + (err.empty() ? "" : ": " + err));
  write_all(path, png);
}

VideoWriter::VideoWriter(const std::string& path, double fps, cv::Size size) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->size = size;
  if (size.width <= 0 || size.height <= 0) throw std::runtime_error("VideoWriter: frame size must be positive");
  if (!(fps > 0)) throw std::runtime_error("VideoWriter: fps must be positive");
  if (path.find('%') != std::string::npos || ends_with(path, "/")) {
    impl_->pattern = ends_with(path, "/") ? path + "frame_%05d.png" : path;
    make_parent(impl_->pattern);
    impl_->open = true;
    impl_->worker = std::thread([this] { impl_->run(); });
    return;
  }
  const char* fourcc = nullptr;
  if (ends_with(path, ".mp4")) {
    if (size.width % 2 || size.height % 2)
      throw std::runtime_error("VideoWriter: H.264 (.mp4) needs even width and height, got " +
                               std::to_string(size.width) + "x" + std::to_string(size.height));
    fourcc = "avc1";
  } else if (ends_with(path, ".avi")) {
    fourcc = "MJPG";
  } else {
    throw std::runtime_error("VideoWriter: unknown container for '" + path +
                             "' (use .mp4, .avi, a %-pattern or a directory ending in '/')");
  }
  make_parent(path);
  impl_->codec = &codec::api();
  impl_->video = impl_->codec->video_open(path, fourcc, fps, size.width, size.height);
  if (!impl_->video)
    throw std::runtime_error("VideoWriter: encoder cannot open '" + path + "'" + impl_->disk_note());
  impl_->open = true;
  impl_->worker = std::thread([this] { impl_->run(); });
}

void VideoWriter::write(const cv::Mat& bgr) {
  if (!impl_->open) throw std::runtime_error("VideoWriter: write after close on '" + impl_->path + "'");
  if (bgr.type() != CV_8UC3 || bgr.size() != impl_->size)
    throw std::runtime_error("VideoWriter: frame must be 8-bit BGR " + std::to_string(impl_->size.width) + "x" +
                             std::to_string(impl_->size.height));
  // The encoder does not report a full disk: look before each frame (a PNG sequence's own writes are checked).
  if (impl_->pattern.empty() && free_bytes(impl_->path) == 0)
    impl_->discard("its file system is full after " + std::to_string(frames_) + " frames");
  {
    std::unique_lock<std::mutex> lock(impl_->mutex);
    impl_->rethrow();
    impl_->changed.wait(lock, [&] { return impl_->queue.size() < Impl::kQueue; });
    impl_->queue.push_back(bgr.clone());  // the renderer reuses its buffer for the next frame
  }
  impl_->changed.notify_all();
  ++frames_;
}

void VideoWriter::close() {
  if (!impl_ || !impl_->open) return;
  impl_->finish();  // drains the queue first
  impl_->rethrow();
  impl_->verify();
}

VideoWriter::~VideoWriter() {
  try {
    close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "myxo: %s\n", e.what());
  }
}

}  // namespace myxo::render
