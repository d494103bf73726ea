#include <condition_variable>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <mutex>
#include <thread>
#include <stdexcept>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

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
}  // namespace

// Frames are encoded on a worker thread so that drawing the next frame overlaps
// with encoding this one. The queue is short (a few frames), so memory stays bounded
// and a slow encoder makes write() wait rather than pile up frames.
struct VideoWriter::Impl {
  cv::VideoWriter video;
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
      video.write(bgr);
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
};

void write_png(const std::string& path, const cv::Mat& bgr) {
  if (bgr.empty()) throw std::runtime_error("write_png: empty image for " + path);
  make_parent(path);
  bool ok = false;
  try {
    ok = cv::imwrite(path, bgr, {cv::IMWRITE_PNG_COMPRESSION, 6});
  } catch (const cv::Exception& e) {
    throw std::runtime_error("write_png: cannot write " + path + ": " + e.what());
  }
  if (!ok) throw std::runtime_error("write_png: cannot write " + path);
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
  int fourcc = 0;
  if (ends_with(path, ".mp4")) {
    if (size.width % 2 || size.height % 2)
      throw std::runtime_error("VideoWriter: H.264 (.mp4) needs even width and height, got " +
                               std::to_string(size.width) + "x" + std::to_string(size.height));
    fourcc = cv::VideoWriter::fourcc('a', 'v', 'c', '1');
  } else if (ends_with(path, ".avi")) {
    fourcc = cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
  } else {
    throw std::runtime_error("VideoWriter: unknown container for '" + path +
                             "' (use .mp4, .avi, a %-pattern or a directory ending in '/')");
  }
  make_parent(path);
  impl_->video.open(path, cv::CAP_FFMPEG, fourcc, fps, size, true);
  if (!impl_->video.isOpened()) throw std::runtime_error("VideoWriter: encoder cannot open '" + path + "'");
  impl_->open = true;
  impl_->worker = std::thread([this] { impl_->run(); });
}

void VideoWriter::write(const cv::Mat& bgr) {
  if (!impl_->open) throw std::runtime_error("VideoWriter: write after close on '" + impl_->path + "'");
  if (bgr.type() != CV_8UC3 || bgr.size() != impl_->size)
    throw std::runtime_error("VideoWriter: frame must be 8-bit BGR " + std::to_string(impl_->size.width) + "x" +
                             std::to_string(impl_->size.height));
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
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->stopping = true;
  }
  impl_->changed.notify_all();
  if (impl_->worker.joinable()) impl_->worker.join();  // drains the queue first
  if (impl_->video.isOpened()) impl_->video.release();
  impl_->open = false;
  impl_->rethrow();
}

VideoWriter::~VideoWriter() {
  try {
    close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "myxo: %s\n", e.what());
  }
}

}  // namespace myxo::render
