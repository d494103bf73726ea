#include "scene.hpp"
#include "myxo/units.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace myxo::render::detail {
namespace {
constexpr double kUm = units::um;  // the renderer draws in um
constexpr double kUmPerMin = units::um_per_min;

void fail(const std::string& m) { throw std::invalid_argument("render: " + m); }

void validate(const Frame& f, Colouring c) {
  if (f.dims != 2 && f.dims != 3) fail("only dims=2 or 3 frames are supported, got dims=" + std::to_string(f.dims));
  if (f.N < 2) fail("cells need N >= 2 particles, got N=" + std::to_string(f.N));
  const size_t per_cell = static_cast<size_t>(f.N) * f.dims;
  if (f.position.size() % per_cell) fail("position size is not a multiple of N*dims");
  const size_t cells = f.position.size() / per_cell;
  if (!f.direction.empty() && f.direction.size() != cells) fail("direction must have one entry per cell");
  if (!(f.width > 0)) fail("cell width must be positive");
  if (f.periodic && !(f.box[0] > 0 && f.box[1] > 0)) fail("periodic frame needs box[0], box[1] > 0");
  const Needs n = needs(c);
  const std::string name = to_string(c);
  if (n.velocity && f.velocity.size() != f.position.size())
    fail("colouring '" + name + "' needs Frame::velocity ((cells*N) x dims), got " + std::to_string(f.velocity.size()));
  if (n.cluster && f.cluster.size() != cells)
    fail("colouring '" + name + "' needs Frame::cluster (one per cell), got " + std::to_string(f.cluster.size()));
  if (n.segment_energy && f.segment_energy.size() != cells * static_cast<size_t>(f.N - 1))
    fail("colouring '" + name + "' needs Frame::segment_energy (cells*(N-1)), got " +
         std::to_string(f.segment_energy.size()));
}

void put(std::vector<uint8_t>& c, size_t seg, Rgb v) {
  c[4 * seg] = v.r;
  c[4 * seg + 1] = v.g;
  c[4 * seg + 2] = v.b;
  c[4 * seg + 3] = 255;
}

void colour(const Frame& f, const RenderOptions& opt, SceneData& s) {
  const int N = f.N, cells = f.cells();
  const size_t segs = static_cast<size_t>(cells) * static_cast<size_t>(N - 1);
  s.colours.assign(4 * segs, 255);
  s.scale = make_scale(0, opt.speed_max_um_min > 0 ? opt.speed_max_um_min : 1, false);
  switch (opt.colouring) {
    case Colouring::Plain:
      for (size_t k = 0; k < segs; ++k) put(s.colours, k, plain_colour());
      break;
    case Colouring::Speed: {
      auto speed = [&](size_t p) {
        const double vx = f.velocity[f.dims * p], vy = f.velocity[f.dims * p + 1];  // speed in x, y
        return std::sqrt(vx * vx + vy * vy) / kUmPerMin;
      };
      for (int c = 0; c < cells; ++c)
        for (int i = 0; i + 1 < N; ++i) {
          size_t p = static_cast<size_t>(c) * N + i;
          put(s.colours, static_cast<size_t>(c) * (N - 1) + i, viridis(s.scale.t(0.5 * (speed(p) + speed(p + 1)))));
        }
      break;
    }
    case Colouring::Strain: {
      double lo = opt.strain_min_J, hi = opt.strain_max_J;
      if (!(hi > lo)) {
        double mn = std::numeric_limits<double>::infinity(), mn_pos = mn, mx = 0;
        for (double e : f.segment_energy) {
          mn = std::min(mn, e);
          mx = std::max(mx, e);
          if (e > 0) mn_pos = std::min(mn_pos, e);
        }
        if (!(mx > 0)) { lo = 0; hi = 1e-21; }
        else if (mn_pos < mx && mx / mn_pos > 100) { lo = mn_pos; hi = mx; }
        else { lo = std::min(0.0, mn); hi = mx; }
      }
      s.scale = make_scale(lo, hi, true);
      for (size_t k = 0; k < segs; ++k) put(s.colours, k, magma(s.scale.t(f.segment_energy[k])));
      break;
    }
    case Colouring::Cluster:
      for (int c = 0; c < cells; ++c)
        for (int i = 0; i + 1 < N; ++i)
          put(s.colours, static_cast<size_t>(c) * (N - 1) + i, cluster_colour(f.cluster[static_cast<size_t>(c)]));
      break;
    case Colouring::Orientation:
      for (int c = 0; c < cells; ++c) {
        const int d = f.dims;
        const double* p = &f.position[static_cast<size_t>(c) * N * d];
        Rgb v = orientation_hue(std::atan2(p[d * (N - 1) + 1] - p[1], p[d * (N - 1)] - p[0]));
        for (int i = 0; i + 1 < N; ++i) put(s.colours, static_cast<size_t>(c) * (N - 1) + i, v);
      }
      break;
  }
}
}  // namespace

void build_scene(const Frame& f, const RenderOptions& opt, SceneData& s) {
  validate(f, opt.colouring);
  const int N = f.N, cells = f.cells();
  const double R = 0.5 * f.width / kUm;
  s.radius_um = R;
  if (f.dims == 2) {
    s.positions.resize(f.position.size());
    for (size_t i = 0; i < f.position.size(); ++i) s.positions[i] = static_cast<float>(f.position[i] / kUm);
    s.heights.clear();
  } else {  // 3D: x, y as in 2D, the axis height z apart
    const size_t n = static_cast<size_t>(f.particles());
    s.positions.resize(2 * n);
    s.heights.resize(n);
    for (size_t i = 0; i < n; ++i) {
      s.positions[2 * i] = static_cast<float>(f.position[3 * i] / kUm);
      s.positions[2 * i + 1] = static_cast<float>(f.position[3 * i + 1] / kUm);
      s.heights[i] = static_cast<float>(f.position[3 * i + 2] / kUm);
    }
  }
  colour(f, opt, s);

  std::vector<std::array<float, 4>> bb(static_cast<size_t>(cells));
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (int c = 0; c < cells; ++c) {
    auto& b = bb[static_cast<size_t>(c)];
    b = {1e30f, 1e30f, -1e30f, -1e30f};
    for (int i = 0; i < N; ++i) {
      const float* p = &s.positions[(static_cast<size_t>(c) * N + i) * 2];
      b = {std::min(b[0], p[0]), std::min(b[1], p[1]), std::max(b[2], p[0]), std::max(b[3], p[1])};
    }
    x0 = std::min(x0, double(b[0]));
    y0 = std::min(y0, double(b[1]));
    x1 = std::max(x1, double(b[2]));
    y1 = std::max(y1, double(b[3]));
  }
  if (f.periodic) {
    s.bounds = {0, f.box[0] / kUm, 0, f.box[1] / kUm};
  } else if (cells == 0) {
    double e = opt.extent_m > 0 ? opt.extent_m / kUm : 10.0;
    s.bounds = {-e / 2, e / 2, -e / 2, e / 2};
  } else if (opt.extent_m > 0) {
    double e = opt.extent_m / kUm, cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
    s.bounds = {cx - e / 2, cx + e / 2, cy - e / 2, cy + e / 2};
  } else {
    double m = 0.05 * std::max(x1 - x0, y1 - y0) + 2 * R;
    s.bounds = {x0 - m, x1 + m, y0 - m, y1 + m};
  }
  // The camera square of side camera_extent_m around the camera centre, either part defaulting
  // to the domain's.
  const double vx = std::isfinite(opt.camera_x_m) ? opt.camera_x_m / kUm : s.bounds.cx();
  const double vy = std::isfinite(opt.camera_y_m) ? opt.camera_y_m / kUm : s.bounds.cy();
  const double hw = 0.5 * (opt.camera_extent_m > 0 ? opt.camera_extent_m / kUm : s.bounds.w());
  const double hh = 0.5 * (opt.camera_extent_m > 0 ? opt.camera_extent_m / kUm : s.bounds.h());
  s.view = {vx - hw, vx + hw, vy - hh, vy + hh};

  s.instances.clear();
  const float Lx = static_cast<float>(s.bounds.w()), Ly = static_cast<float>(s.bounds.h()), r = static_cast<float>(R);
  for (int c = 0; c < cells; ++c) {
    const auto& b = bb[static_cast<size_t>(c)];
    const int32_t lead = f.direction.empty() || f.direction[static_cast<size_t>(c)] >= 0 ? 1 : 0;
    if (!f.periodic) {
      s.instances.push_back({{b[0], b[1], b[2], b[3]}, {0, 0}, c, lead});
      continue;
    }
    for (int sy = -1; sy <= 1; ++sy)
      for (int sx = -1; sx <= 1; ++sx) {
        const float dx = sx * Lx, dy = sy * Ly;
        if (b[2] + dx + r < 0 || b[0] + dx - r > Lx || b[3] + dy + r < 0 || b[1] + dy - r > Ly) continue;
        s.instances.push_back({{b[0], b[1], b[2], b[3]}, {dx, dy}, c, lead});
      }
  }
}

void sort_back_to_front(SceneData& s, const Camera& cam, bool by_y) {
  std::vector<float> key(s.instances.size());
  for (size_t i = 0; i < key.size(); ++i) {
    const Instance& in = s.instances[i];
    float cx = 0.5f * (in.bbox[0] + in.bbox[2]) + in.shift[0], cy = 0.5f * (in.bbox[1] + in.bbox[3]) + in.shift[1];
    key[i] = by_y ? cy : (Eigen::Vector3f(cx, cy, 0) - cam.eye).squaredNorm();
  }
  std::vector<size_t> order(key.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return key[a] > key[b]; });
  std::vector<Instance> sorted(order.size());
  for (size_t i = 0; i < order.size(); ++i) sorted[i] = s.instances[order[i]];
  s.instances.swap(sorted);
}

}  // namespace myxo::render::detail
