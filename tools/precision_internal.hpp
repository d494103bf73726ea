#pragma once
// What the work-precision files (precision.cpp, precision_io.cpp, precision_plot.cpp) share;
// not installed (myxo/precision.hpp is the interface).
#include <limits>
#include <string>

#include "myxo/output.hpp"

namespace myxo::precision_detail {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Numbers in the precision files: 6 significant digits unless asked, "nan" for non-finite.
inline std::string num(double v, int significant = 6) { return output::number(v, significant); }

}  // namespace myxo::precision_detail
