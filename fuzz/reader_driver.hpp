#pragma once
// What the trajectory targets do with a file: everything a caller of TrajectoryReader does
// (meta, frames, times, steps, first and last frame, checkpoint), with the results checked for
// the promises of myxo/h5md.hpp. std::runtime_error is the expected answer to a bad file.
#include <cmath>
#include <stdexcept>
#include <string>

#include "myxo/h5md.hpp"

namespace myxo::fuzz {

inline void require(bool ok) {
  if (!ok) __builtin_trap();
}

inline void read_all(const std::string& path) {
  try {
    const TrajectoryReader r(path);
    const TrajectoryMeta& m = r.meta();
    require(m.cells >= 1 && m.N >= 1 && (m.dims == 2 || m.dims == 3));
    require(std::isfinite(m.width) && m.width > 0);
    const int n = r.frames();
    require(n >= 0 && r.times().size() == static_cast<size_t>(n) && r.steps().size() == static_cast<size_t>(n));
    for (int i : {0, n - 1}) {
      if (n == 0) break;  // read(0) of an empty file is out_of_range by contract
      const Frame f = r.read(i);
      require(f.position.size() == static_cast<size_t>(m.cells) * static_cast<size_t>(m.N) * static_cast<size_t>(m.dims));
      for (double x : f.position) require(std::isfinite(x));
      for (int d : f.direction) require(d == 1 || d == -1);
      require(std::isfinite(f.time));
    }
    if (r.has_checkpoint()) require(r.checkpoint_frame() >= 0 && r.checkpoint_frame() < n);
  } catch (const std::runtime_error&) {
  }
}

}  // namespace myxo::fuzz
