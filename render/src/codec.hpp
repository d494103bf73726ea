#pragma once
// The encoders (PNG, H.264 and MJPEG movies), behind a module loaded on first use,
// libmyxo_codec.so (codec_module.cpp). OpenCV's imgcodecs and videoio bring about 180 shared
// libraries (FFmpeg, GStreamer, GDAL, GDCM, ...) whose loading cost every myxo process 0.25 s
// of its start, also the many that never write an image (`run`, `list`, a sweep's tasks).
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace myxo::render::codec {

constexpr int kAbi = 1;  // raised with any change of Api: a module of another build is refused

struct Api {
  int abi;
  // The PNG file's bytes for an 8-bit image at zlib level `level`; false and `err` on failure.
  bool (*encode_png)(const cv::Mat& bgr, int level, std::vector<unsigned char>& out, std::string& err);
  // An FFmpeg movie writer for `fourcc` (4 characters), or nullptr if it cannot be opened.
  void* (*video_open)(const std::string& path, const char* fourcc, double fps, int width, int height);
  void (*video_write)(void* video, const cv::Mat& bgr);  // may throw cv::Exception
  void (*video_close)(void* video);                      // releases and frees it
  // The movie read back as a player sees it: its frame count (-1: unreadable) and whether its
  // last frame decodes to width x height.
  void (*video_probe)(const std::string& path, int width, int height, double& frames, bool& last_decodes);
};

// The module's functions, loaded on the first call (thread-safe): next to the executable, else
// where this build put it. Throws std::runtime_error naming the paths tried and dlerror().
const Api& api();

}  // namespace myxo::render::codec
