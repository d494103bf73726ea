#pragma once
// UTF-8 text (for "µm") via cv::freetype with DejaVu Sans.
#include <opencv2/core.hpp>
#include <opencv2/freetype.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

namespace myxo::render::detail {

class Text {
 public:
  Text();  // throws std::runtime_error if the font cannot be loaded
  // Draw with the baseline-left corner at `org`.
  void put(cv::Mat& img, const std::string& s, cv::Point org, int height, cv::Scalar bgr) const;
  cv::Size size(const std::string& s, int height) const;  // width, ascent

 private:
  cv::Ptr<cv::freetype::FreeType2> ft_;
};

}  // namespace myxo::render::detail
