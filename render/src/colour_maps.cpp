#include "colour_maps.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

namespace myxo::render::detail {
namespace {
std::array<Rgb, 256> make_lut(int map) {
  cv::Mat ramp(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) ramp.at<uint8_t>(0, i) = static_cast<uint8_t>(i);
  cv::Mat bgr;
  cv::applyColorMap(ramp, bgr, map);
  std::array<Rgb, 256> lut;
  for (int i = 0; i < 256; ++i) {
    auto v = bgr.at<cv::Vec3b>(0, i);
    lut[static_cast<size_t>(i)] = {v[2], v[1], v[0]};
  }
  return lut;
}
Rgb lookup(const std::array<Rgb, 256>& lut, double t) {
  if (!(t >= 0)) t = 0;  // also NaN
  t = std::min(t, 1.0);
  return lut[static_cast<size_t>(std::lround(t * 255))];
}
// 20 well separated colours (Tableau 20 order, dark/light pairs interleaved).
constexpr Rgb kPalette[] = {
    {31, 119, 180}, {255, 127, 14}, {44, 160, 44},   {214, 39, 40},   {148, 103, 189},
    {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34},  {23, 190, 207},
    {174, 199, 232}, {255, 187, 120}, {152, 223, 138}, {255, 152, 150}, {197, 176, 213},
    {196, 156, 148}, {247, 182, 210}, {199, 199, 199}, {219, 219, 141}, {158, 218, 229}};
std::string sup(int e) {  // 10^e with Unicode superscripts
  static const char* digits[] = {"⁰", "¹", "²", "³", "⁴", "⁵", "⁶", "⁷", "⁸", "⁹"};
  std::string s = "10";
  if (e < 0) s += "⁻";
  std::string d = std::to_string(std::abs(e));
  for (char ch : d) s += digits[ch - '0'];
  return s;
}
}  // namespace

Rgb viridis(double t) {
  static const auto lut = make_lut(cv::COLORMAP_VIRIDIS);
  return lookup(lut, t);
}
Rgb magma(double t) {
  static const auto lut = make_lut(cv::COLORMAP_MAGMA);
  return lookup(lut, 0.08 + 0.84 * std::clamp(std::isnan(t) ? 0.0 : t, 0.0, 1.0));
}
Rgb orientation_hue(double a) {
  double f = std::fmod(a, M_PI);
  if (f < 0) f += M_PI;
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(std::fmod(f / M_PI * 180.0, 180.0), 190, 235)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  auto v = bgr.at<cv::Vec3b>(0, 0);
  return {v[2], v[1], v[0]};
}
Rgb cluster_colour(int32_t id) {
  if (id < 0) return {255, 255, 255};
  uint32_t h = static_cast<uint32_t>(id);
  h ^= h >> 16; h *= 0x7feb352dU; h ^= h >> 15; h *= 0x846ca68bU; h ^= h >> 16;
  return kPalette[h % (sizeof(kPalette) / sizeof(kPalette[0]))];
}
Rgb plain_colour() { return {120, 150, 170}; }

double Scale::t(double v) const {
  if (log) {
    if (!(v > 0)) return 0;
    return (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo));
  }
  return hi > lo ? (v - lo) / (hi - lo) : 0;
}

std::vector<std::pair<double, std::string>> Scale::ticks(int target) const {
  std::vector<std::pair<double, std::string>> out;
  char buf[64];
  if (log) {
    int e0 = static_cast<int>(std::ceil(std::log10(lo) - 1e-9)), e1 = static_cast<int>(std::floor(std::log10(hi) + 1e-9));
    int step = std::max(1, (e1 - e0 + target - 1) / std::max(1, target));
    for (int e = e0; e <= e1; e += step) out.push_back({std::pow(10.0, e), sup(e)});
    return out;
  }
  double span = hi - lo;
  if (!(span > 0)) return {{lo, "0"}};
  double raw = span / std::max(1, target - 1), mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) { step = m * mag; break; }
  bool sci = std::abs(hi) >= 1e4 || std::abs(hi) < 1e-2;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * span; v += step) {
    if (sci) std::snprintf(buf, sizeof buf, "%.1e", v);
    else std::snprintf(buf, sizeof buf, "%g", std::abs(v) < 1e-12 * span ? 0.0 : v);
    out.push_back({v, buf});
  }
  return out;
}

Scale make_scale(double lo, double hi, bool allow_log) {
  Scale s;
  s.lo = lo;
  s.hi = hi > lo ? hi : lo + 1;
  if (allow_log && lo > 0 && hi / lo > 100) s.log = true;
  return s;
}

}  // namespace myxo::render::detail
