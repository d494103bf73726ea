#pragma once
// A Frame is what flows from the simulation to analysis, the trajectory file
// and the renderer. It carries no forces and no model: only geometry, time and
// the optional per-particle / per-cell / per-segment fields an output asked for.
// Units: SI (m, s, m/s, J). Header-only, depends on nothing but std.
#include <cstdint>
#include <vector>

namespace myxo {

struct Frame {
  double time = 0.0;            // s
  int N = 0;                    // particles per cell
  int dims = 2;                 // 2 (x,y); 3 reserved for Chapter 6
  bool periodic = false;
  double box[3] = {0, 0, 0};    // box edge lengths, m (periodic only)
  double width = 0.5e-6;        // cell width W, m (capsule diameter)
  std::vector<double> position;    // (cells*N) x dims, row-major, m
  std::vector<int8_t> direction;   // k^e per cell (+1: particle 0 leads)
  // Optional fields: empty when not computed.
  std::vector<double> velocity;        // (cells*N) x dims, m/s
  std::vector<int32_t> cluster;        // tracked cluster id per cell, -1 single
  std::vector<double> segment_energy;  // cells*(N-1), J

  int cells() const { return N > 0 ? static_cast<int>(position.size() / (static_cast<size_t>(N) * dims)) : 0; }
  int particles() const { return static_cast<int>(position.size() / dims); }
};

}  // namespace myxo
