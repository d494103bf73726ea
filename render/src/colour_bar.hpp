#pragma once
// Legends drawn on the CPU image: a vertical colour bar with ticks and a label,
// the orientation half-wheel and the scale bar.
#include <functional>
#include <string>

#include <opencv2/core.hpp>

#include "colour_maps.hpp"
#include "text_overlay.hpp"

namespace myxo::render::detail {

struct BarStyle {
  int font = 14;  // px
  cv::Scalar ink{40, 40, 40};
};

// Width in pixels the colour bar needs (label above, tick labels to the right).
int colour_bar_width(const Scale& s, const std::string& label, const Text& text, const BarStyle& st);
// Draw inside `area` (label on top, the bar below it down to area.bottom).
void draw_colour_bar(cv::Mat& img, cv::Rect area, const std::function<Rgb(double)>& map, const Scale& s,
                     const std::string& label, const Text& text, const BarStyle& st);
// Half-wheel: hue by axis angle 0..180 degrees, with a label.
int orientation_legend_width(const Text& text, const BarStyle& st);
void draw_orientation_legend(cv::Mat& img, cv::Rect area, const Text& text, const BarStyle& st);
// Horizontal scale bar of a "nice" length with "<n> µm" below it.
void draw_scale_bar(cv::Mat& img, cv::Point left_baseline, double um_per_px, int max_px, const Text& text,
                    const BarStyle& st);

}  // namespace myxo::render::detail
