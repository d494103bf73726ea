#pragma once
// Colour maps (RGB 8-bit): viridis (speed), magma (strain), a cyclic hue
// (orientation, period pi) and a fixed categorical palette (clusters).
#include <cstdint>
#include <string>
#include <vector>

namespace myxo::render::detail {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};

Rgb viridis(double t);          // t in [0,1], clamped
Rgb magma(double t);            // t in [0,1], clamped (top end kept off white)
Rgb orientation_hue(double a);  // a: axis angle, rad; period pi
Rgb cluster_colour(int32_t id); // -1 (single cell): white; others hashed into the palette
Rgb plain_colour();

// Value -> [0,1] for a colour bar: linear on [lo,hi] or log10 when the range
// spans more than two decades (lo > 0).
struct Scale {
  double lo = 0, hi = 1;
  bool log = false;
  double t(double v) const;
  // Tick values and labels, about `target` of them.
  std::vector<std::pair<double, std::string>> ticks(int target = 5) const;
};
Scale make_scale(double lo, double hi, bool allow_log);

}  // namespace myxo::render::detail
