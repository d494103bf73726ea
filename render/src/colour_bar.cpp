#include "colour_bar.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

namespace myxo::render::detail {
namespace {
int bar_thickness(const BarStyle& st) { return std::max(6, st.font); }
int tick_len(const BarStyle& st) { return std::max(3, st.font / 3); }
}  // namespace

int colour_bar_width(const Scale& s, const std::string& label, const Text& text, const BarStyle& st) {
  int wt = 0;
  for (auto& [v, l] : s.ticks()) wt = std::max(wt, text.size(l, st.font).width);
  int tick_side = bar_thickness(st) + tick_len(st) + 3 + wt;
  return std::max(text.size(label, st.font).width, tick_side) + st.font;
}

void draw_colour_bar(cv::Mat& img, cv::Rect area, const std::function<Rgb(double)>& map, const Scale& s,
                     const std::string& label, const Text& text, const BarStyle& st) {
  const int x0 = area.x + st.font / 2;
  text.put(img, label, {x0, area.y + st.font}, st.font, st.ink);
  const int top = area.y + 2 * st.font, bottom = area.y + area.height - st.font / 2;
  const int w = bar_thickness(st);
  if (bottom - top < 8) return;
  for (int y = top; y <= bottom; ++y) {
    double t = static_cast<double>(bottom - y) / (bottom - top);
    Rgb c = map(t);
    cv::line(img, {x0, y}, {x0 + w - 1, y}, cv::Scalar(c.b, c.g, c.r), 1, cv::LINE_8);
  }
  cv::rectangle(img, cv::Point(x0 - 1, top - 1), cv::Point(x0 + w, bottom + 1), st.ink, 1, cv::LINE_8);
  for (auto& [v, l] : s.ticks()) {
    double t = s.t(v);
    if (t < -1e-9 || t > 1 + 1e-9) continue;
    int y = bottom - static_cast<int>(std::lround(t * (bottom - top)));
    cv::line(img, {x0 + w, y}, {x0 + w + tick_len(st), y}, st.ink, 1, cv::LINE_8);
    text.put(img, l, {x0 + w + tick_len(st) + 3, y + st.font * 2 / 5}, st.font, st.ink);
  }
}

int orientation_legend_width(const Text& text, const BarStyle& st) {
  return std::max({text.size("orientation", st.font).width,
                   text.size("180°", st.font).width + text.size("0°", st.font).width + st.font, 5 * st.font}) +
         st.font;
}

void draw_orientation_legend(cv::Mat& img, cv::Rect area, const Text& text, const BarStyle& st) {
  const int x0 = area.x + st.font / 2;
  text.put(img, "orientation", {x0, area.y + st.font}, st.font, st.ink);
  const int r = std::min((area.width - st.font) / 2, 3 * st.font);
  if (r < 4) return;
  // "90°" above the arc, the wheel, then "180°" (left) and "0°" (right) below it.
  const cv::Point c(x0 + r, area.y + 3 * st.font + r);
  for (int y = -r; y <= 0; ++y)
    for (int x = -r; x <= r; ++x) {
      double d = std::hypot(x, y);
      if (d > r || d < 0.45 * r) continue;
      Rgb col = orientation_hue(std::atan2(-y, x));
      img.at<cv::Vec3b>(c.y + y, c.x + x) = cv::Vec3b(col.b, col.g, col.r);
    }
  text.put(img, "90°", {c.x - text.size("90°", st.font).width / 2, c.y - r - 3}, st.font, st.ink);
  text.put(img, "180°", {c.x - r, c.y + st.font + 2}, st.font, st.ink);
  text.put(img, "0°", {c.x + r - text.size("0°", st.font).width, c.y + st.font + 2}, st.font, st.ink);
}

void draw_scale_bar(cv::Mat& img, cv::Point left_baseline, double um_per_px, int max_px, const Text& text,
                    const BarStyle& st) {
  if (!(um_per_px > 0) || max_px < 10) return;
  double target = um_per_px * max_px, mag = std::pow(10.0, std::floor(std::log10(target))), len = mag;
  for (double m : {5.0, 2.0, 1.0})
    if (m * mag <= target) { len = m * mag; break; }
  int px = static_cast<int>(std::lround(len / um_per_px));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g µm", len);
  const int h = std::max(2, st.font / 4);
  cv::Point a = left_baseline;
  cv::rectangle(img, cv::Point(a.x, a.y - h), cv::Point(a.x + px - 1, a.y - 1), st.ink, cv::FILLED, cv::LINE_8);
  text.put(img, buf, {a.x + px + st.font / 2, a.y}, st.font, st.ink);
}

}  // namespace myxo::render::detail
