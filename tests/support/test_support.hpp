#pragma once
// Helpers shared by several test files: hand-built frames and scratch directories.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "myxo/frame.hpp"
#include "myxo/h5md.hpp"
#include "myxo/params.hpp"
#include "myxo/population.hpp"
#include "myxo/segment.hpp"

namespace myxo::test {

// Appends a straight cell of f.N particles: particle 0 at (x0, y0), the rest along -angle, so
// that with k^e = +1 the cell points (trailing -> leading) along `angle`.
inline void add_cell(Frame& f, double x0, double y0, double angle, int8_t k = +1, double l0 = 0.5e-6) {
  for (int i = 0; i < f.N; ++i) {
    f.position.push_back(x0 - i * l0 * std::cos(angle));
    f.position.push_back(y0 - i * l0 * std::sin(angle));
  }
  f.direction.push_back(k);
}

// `cells` straight cells of f.N particles tangent to a circle of radius R about (cx, cy), heading
// anticlockwise, then `loose` cells 30 um to the right; every particle's velocity is a rigid
// rotation at omega (1/s) about the centre plus the translation (vx, vy) (m/s). Rotation tests.
inline void add_turning_ring(Frame& f, int cells, double R, double cx, double cy, int loose, double omega, double vx = 0,
                             double vy = 0) {
  const double pi = 3.14159265358979323846;
  const size_t first = f.position.size();
  for (int c = 0; c < cells; ++c) {
    const double phi = 2 * pi * c / cells;
    add_cell(f, cx + R * std::cos(phi), cy + R * std::sin(phi), phi + pi / 2);
  }
  for (int c = 0; c < loose; ++c) add_cell(f, cx + 30e-6 + c * 1e-6, cy, 0.0);
  for (size_t p = first; p < f.position.size(); p += 2) {
    const double x = f.position[p] - cx, y = f.position[p + 1] - cy;
    f.velocity.push_back(-omega * y + vx);
    f.velocity.push_back(omega * x + vy);
  }
}

// The largest distance between the same particle in two 2D states, minimum image in a periodic
// box of side `box` (0: open plane).
inline double max_distance(const Positions& a, const Positions& b, double box) {
  double err = 0;
  for (Eigen::Index p = 0; p < a.rows(); ++p) {
    const Eigen::Vector2d x = a.row(p), y = b.row(p);
    err = std::max(err, (x - y - periodic_shift(x, y, box)).norm());
  }
  return err;
}

// Table 2.1 cells on the open plane, no reversals: nothing but the model's forces.
inline ModelParams open_plane(const char* integrator) {
  ModelParams m;
  m.domain.periodic = false;
  m.reversal.enabled = false;
  m.solver.integrator = integrator;
  return m;
}

// Chapter 2 parameters for one cell on the open plane without reversals.
inline ModelParams single_cell(double k_a, EngineKind engine) {
  ModelParams m;
  m.cell.k_a = k_a;
  m.cell.engine = engine;
  m.domain.periodic = false;
  m.reversal.enabled = false;
  return m;
}

// The message of what fn() throws, or "<no exception>".
template <class F>
std::string error_of(F&& fn) {
  try {
    fn();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "<no exception>";
}

inline bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A fresh per-process scratch directory named after `prefix`, removed when it goes out of scope.
struct Scratch {
  std::filesystem::path dir;
  explicit Scratch(const std::string& prefix) {
    dir = std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  ~Scratch() {
    if (std::getenv("MYXO_TEST_KEEP")) return;  // for debugging: keep the outputs
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  std::string operator()(const std::string& name) const { return (dir / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream((dir / name).string()) << text;
    return (dir / name).string();
  }
};

// Writes one frame of a periodic square box of this side as an H5MD trajectory (frame step 1).
inline void write_trajectory(const std::string& path, const Frame& f, double side) {
  TrajectoryMeta meta;
  meta.cells = f.cells();
  meta.N = f.N;
  meta.dims = f.dims;
  meta.periodic = true;
  meta.box[0] = meta.box[1] = meta.box[2] = side;
  meta.width = f.width;
  TrajectoryWriter w(path, meta);
  w.write(f, 1);
}

// Two straight cells on the x axis heading +x (k^e = +1: particle 0 leads): the leader's tail
// (its particle N-1) lies `gap` beyond W ahead of the follower's head (particle 0). Guiding tests.
inline Population follower_and_leader(const CellParams& c, double gap) {
  Population p;
  p.resize(2, c.N);
  const double l0 = c.l0();
  for (int i = 0; i < c.N; ++i) {
    p.r.row(i) = Eigen::RowVector2d(-i * l0, 0);                              // follower
    p.r.row(c.N + i) = Eigen::RowVector2d(c.W + gap + (c.N - 1 - i) * l0, 0);  // leader
  }
  return p;
}

}  // namespace myxo::test
