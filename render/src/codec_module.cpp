// libmyxo_codec.so: the OpenCV encoders behind codec::Api (codec.hpp), loaded on first use.
#include <memory>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "codec.hpp"

namespace {
using myxo::render::codec::Api;

bool encode_png(const cv::Mat& bgr, int level, std::vector<unsigned char>& out, std::string& err) {
  try {
    if (cv::imencode(".png", bgr, out, {cv::IMWRITE_PNG_COMPRESSION, level})) return true;
  } catch (const cv::Exception& e) {
    err = e.what();
  }
  return false;
}

void* video_open(const std::string& path, const char* fourcc, double fps, int width, int height) {
  auto video = std::make_unique<cv::VideoWriter>();
  video->open(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]), fps,
              cv::Size(width, height), true);
  return video->isOpened() ? video.release() : nullptr;
}

void video_write(void* video, const cv::Mat& bgr) { static_cast<cv::VideoWriter*>(video)->write(bgr); }

void video_close(void* video) {
  auto* v = static_cast<cv::VideoWriter*>(video);
  v->release();
  delete v;
}

void video_probe(const std::string& path, int width, int height, double& frames, bool& last_decodes) {
  frames = -1;
  last_decodes = false;
  try {
    cv::VideoCapture cap(path, cv::CAP_FFMPEG);
    if (cap.isOpened()) frames = cap.get(cv::CAP_PROP_FRAME_COUNT);
    cv::Mat m;
    last_decodes = frames >= 1 && cap.set(cv::CAP_PROP_POS_FRAMES, frames - 1) && cap.read(m) &&
                   m.size() == cv::Size(width, height);
  } catch (const cv::Exception&) {
  }
}

const Api kApi{myxo::render::codec::kAbi, encode_png, video_open, video_write, video_close, video_probe};
}  // namespace

extern "C" __attribute__((visibility("default"))) const Api* myxo_codec_api() { return &kApi; }
