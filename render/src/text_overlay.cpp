#include "text_overlay.hpp"

#include <fstream>
#include <stdexcept>

namespace myxo::render::detail {

Text::Text() {
  const char* path = MYXO_FONT_PATH;
  if (!std::ifstream(path).good())
    throw std::runtime_error(std::string("render: font not found: ") + path + " (install fonts-dejavu-core)");
  ft_ = cv::freetype::createFreeType2();
  ft_->loadFontData(path, 0);
}

void Text::put(cv::Mat& img, const std::string& s, cv::Point org, int height, cv::Scalar bgr) const {
  if (!s.empty()) ft_->putText(img, s, org, height, bgr, -1, cv::LINE_AA, true);
}

cv::Size Text::size(const std::string& s, int height) const {
  int baseline = 0;
  return ft_->getTextSize(s, height, -1, &baseline);
}

}  // namespace myxo::render::detail
