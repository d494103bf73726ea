#include "capsule_raster.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <thread>

#include "cell_shading.hpp"

namespace myxo::render::detail {
namespace {

constexpr int kTile = 4;   // culling granularity (px)
constexpr int kBand = 16;  // rows per band; bands go to the threads in turn
constexpr float kTileReach = 2.1214f;  // a tile's centre to its farthest pixel centre: 1.5 sqrt(2)

// Squared distance from (px, py) to the polyline through points lo, lo + st, ..., hi + 1
// (texels of x, y, radius, 1/|segment|^2).
float distance2(const float* pts, int lo, int hi, int st, float px, float py) {
  float best = 1e30f;
  const float* a = pts + 4 * lo;
  for (int i = lo + st; i <= hi + 1; i += st) {
    const float* b = pts + 4 * i;
    const float pax = px - a[0], pay = py - a[1], bax = b[0] - a[0], bay = b[1] - a[1];
    const float t = clamp01((pax * bax + pay * bay) * a[3]);
    const float qx = pax - bax * t, qy = pay - bay * t;
    best = std::min(best, qx * qx + qy * qy);
    a = b;
  }
  return best;
}

// Nearest segment for the four pixels (px[0..3], py) of a tile row at once: squared distance,
// first particle of the segment, its parameter and the offset from the nearest point (the loop
// of tile_pass's shader). GCC vector types (also Clang's): Eigen 3.4's select is not
// vectorised, and this loop is the largest cost of a 10000-cell frame.
typedef float F4 __attribute__((vector_size(16)));
typedef int I4 __attribute__((vector_size(16)));
struct Nearest4 {
  F4 d2, seg, t, qx, qy;
};
bool any_lane(I4 m) { return (m[0] | m[1] | m[2] | m[3]) != 0; }
// Full: also t, qx, qy (the body's shading needs them; the shadow only d2 and seg).
template <bool Full>
Nearest4 nearest4(const float* pts, int lo, int hi, int st, F4 px, float py) {
  const F4 zero = {0, 0, 0, 0}, one = {1, 1, 1, 1};
  Nearest4 n{zero + 1e30f, zero + static_cast<float>(lo), zero, zero, zero};
  const float* a = pts + 4 * lo;
  for (int i = lo + st; i <= hi + 1; i += st) {
    const float* b = pts + 4 * i;
    const float pay = py - a[1], bax = b[0] - a[0], bay = b[1] - a[1];
    const F4 pax = px - a[0];
    F4 t = (pax * bax + pay * bay) * a[3];
    t = t > zero ? t : zero;  // clamp(t, 0, 1) as max then min
    t = t < one ? t : one;
    const F4 qx = pax - bax * t, qy = pay - bay * t, d2 = qx * qx + qy * qy;
    const I4 closer = d2 < n.d2;
    n.d2 = closer ? d2 : n.d2;
    n.seg = closer ? zero + static_cast<float>(i - st) : n.seg;
    if constexpr (Full) {
      n.t = closer ? t : n.t;
      n.qx = closer ? qx : n.qx;
      n.qy = closer ? qy : n.qy;
    }
    a = b;
  }
  return n;
}

// The periodic box as seen on the screen: a convex quadrilateral per plane (the axis plane
// z = R and the substrate z = 0) in perspective, a vertical strip in the front view. A pixel
// is inside iff it is on the inner side of all four edges: a*x + b*y + c >= 0.
struct ScreenBox {
  std::array<std::array<float, 3>, 4> edge{};
  bool inside(float x, float y) const {
    for (const auto& e : edge)
      if (e[0] * x + e[1] * y + e[2] < 0.0f) return false;
    return true;
  }
};
ScreenBox screen_box(const CapsuleParams& p, float z) {
  const Eigen::Matrix4f& VP = p.camera->view_proj;
  const float* vp = p.viewport;
  auto to_px = [&](float x, float y, float zz) {
    const Eigen::Vector4f c = VP * Eigen::Vector4f(x, y, zz, 1.0f);
    return Eigen::Vector2f(vp[0] + (c.x() / c.w() + 1) * 0.5f * vp[2], vp[1] + (c.y() / c.w() + 1) * 0.5f * vp[3]);
  };
  const float x0 = p.clip[0], y0 = p.clip[1], x1 = p.clip[2], y1 = p.clip[3];
  std::array<Eigen::Vector2f, 4> q;
  if (p.clip_mode == 2) {  // front: x only; a tall strip between the screen columns of x0 and x1
    const float cy = 0.5f * (y0 + y1);
    const float a = to_px(x0, cy, 0).x(), b = to_px(x1, cy, 0).x();
    q = {Eigen::Vector2f(a, -1e9f), Eigen::Vector2f(b, -1e9f), Eigen::Vector2f(b, 1e9f), Eigen::Vector2f(a, 1e9f)};
  } else {
    q = {to_px(x0, y0, z), to_px(x1, y0, z), to_px(x1, y1, z), to_px(x0, y1, z)};
  }
  float area = 0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2f& a = q[i];
    const Eigen::Vector2f& b = q[(i + 1) % 4];
    area += a.x() * b.y() - b.x() * a.y();
  }
  ScreenBox box;
  for (int i = 0; i < 4; ++i) {
    Eigen::Vector2f a = q[i], b = q[(i + 1) % 4];
    if (area < 0) std::swap(a, b);  // counter-clockwise: the inside is on the left of every edge
    const float ea = -(b.y() - a.y()), eb = b.x() - a.x();
    box.edge[i] = {ea, eb, -(ea * a.x() + eb * a.y())};
  }
  return box;
}

struct Shared {
  const std::vector<float>& points;
  const std::vector<uint8_t>& colours;
  const CapsuleParams& p;
  Eigen::Vector3f light;  // eye space
  bool clip;
  ScreenBox axis_box, floor_box;
  uint8_t* rgba;
  int width, height;
};

// What one chunk's pixels need, read once per chunk.
struct ChunkView {
  const float* body;    // the instance's N axis points (x, y, radius px, 1/|segment|^2)
  const float* shadow;  // and its N shadow points
  const float* lead;    // the leading particle's point
  const uint8_t* colours;  // the cell's N-1 segment colours
  int s0, s1, st, lo, hi;  // own segments [s0, s1], particle stride, searched range [lo, hi]
  float br, sr, soft;      // body and shadow radius, shadow softness (px)
  bool clip;               // the chunk's box crosses the periodic box's edge
};

// The body's share of a pixel: coverage by the chunk (cov: it owns the nearest segment) and by
// the cell (cov_here), and the colour (coverage, darker leading pole, tube shading, outline).
struct BodyPixel {
  float cov = 0, cov_here = 0, c[3] = {0, 0, 0};
};
BodyPixel shade_body(const Shared& s, const ChunkView& v, const Nearest4& nb, int l, float px, float py) {
  BodyPixel out;
  const float d = std::sqrt(nb.d2[l]), br = v.br;
  if (!(d - br < 0.5f)) return out;
  out.cov_here = cell_coverage(d, br);
  const int nseg = static_cast<int>(nb.seg[l]);
  if (nseg < v.s0 || nseg > v.s1) {
    if (v.clip && !s.axis_box.inside(px, py)) out.cov_here = 0;
    return out;
  }
  out.cov = out.cov_here;
  // A coarse segment spans st fine ones: the colour of the one at t.
  const int seg = nseg + std::min(static_cast<int>(nb.t[l] * static_cast<float>(v.st)), v.st - 1);
  const uint8_t* col = v.colours + 4 * seg;
  const float* lead = v.lead;
  const float f = lead_factor(std::sqrt((px - lead[0]) * (px - lead[0]) + (py - lead[1]) * (py - lead[1])), lead[2]);
  float spec = 0, lit = 1;
  if (s.p.shaded) {  // impostor tube normal
    const Eigen::Vector3f& L = s.light;
    const float rho = std::min(d / std::max(br, 1e-3f), 1.0f);
    const float nx = d > 0 ? nb.qx[l] / d * rho : 0, ny = d > 0 ? nb.qy[l] / d * rho : 0;
    const float nz = std::sqrt(std::max(1.0f - rho * rho, 0.0f));
    const float ndl = nx * L.x() + ny * L.y() + nz * L.z();
    lit = 0.42f + 0.62f * std::max(ndl, 0.0f);
    const float rz = std::max(2.0f * ndl * nz - L.z(), 0.0f);  // reflect(-L, n).z
    const float r2 = rz * rz, r4 = r2 * r2, r5 = r4 * rz, r10 = r5 * r5, r20 = r10 * r10;
    spec = 0.25f * (r20 * r20);  // ^40
  }
  const float outline = outline_factor(d, br);  // a one pixel outline on cells wider than 3 px
  for (int i = 0; i < 3; ++i) {
    float c = col[i] * (1.0f / 255.0f) * f;
    if (s.p.shaded) c = std::min(c * lit + spec, 1.0f);
    out.c[i] = c * outline;
  }
  if (v.clip && !s.axis_box.inside(px, py)) out.cov = out.cov_here = 0;
  return out;
}

// The drop shadow's opacity at a pixel the chunk owns the nearest shadow segment of.
float shade_shadow(const Shared& s, const ChunkView& v, const Nearest4& ns, int l, float px, float py) {
  const int nseg = static_cast<int>(ns.seg[l]);
  if (nseg < v.s0 || nseg > v.s1) return 0;
  const float sh = s.p.shadow_alpha * (1.0f - smoothstep(-0.5f * v.soft, v.soft, std::sqrt(ns.d2[l]) - v.sr));
  return sh > 0 && v.clip && !s.floor_box.inside(px, py) ? 0.0f : sh;
}

// One chunk over the pixels of the bands of thread `k` of `threads`.
void composite_chunk(const Shared& s, const Chunk& g, int k, int threads) {
  const CapsuleParams& p = s.p;
  const int N = p.N;
  ChunkView v;
  v.body = &s.points[static_cast<size_t>(g.index) * 2 * N * 4];
  v.shadow = v.body + 4 * N;
  v.lead = v.body + 4 * (g.lead != 0 ? 0 : N - 1);
  v.colours = &s.colours[static_cast<size_t>(g.cell) * (N - 1) * 4];
  v.s0 = g.segments & 255;
  v.s1 = (g.segments >> 8) & 255;
  v.st = std::max(g.segments >> 16, 1);
  v.lo = std::max(v.s0 - 1, 0);
  v.hi = std::min(v.s1 + 1, N - 2);
  v.br = v.body[2];
  v.sr = v.shadow[2];
  v.soft = std::max(0.8f * v.sr, 1.0f);
  const float body_reach = std::max(v.br, 0.5f) + 0.5f;  // coverage reaches 0.5 px beyond the radius
  const float shadow_reach = v.sr + v.soft;
  // The quad's bounding box, within the plot.
  const float cx[4] = {g.corner_px[0], g.corner_px[0] + g.edges_px[0], g.corner_px[0] + g.edges_px[2],
                       g.corner_px[0] + g.edges_px[0] + g.edges_px[2]};
  const float cy[4] = {g.corner_px[1], g.corner_px[1] + g.edges_px[1], g.corner_px[1] + g.edges_px[3],
                       g.corner_px[1] + g.edges_px[1] + g.edges_px[3]};
  const int vx0 = static_cast<int>(p.viewport[0]), vy0 = static_cast<int>(p.viewport[1]);
  const int vx1 = vx0 + static_cast<int>(p.viewport[2]), vy1 = vy0 + static_cast<int>(p.viewport[3]);
  const int x0 = std::max(vx0, static_cast<int>(std::floor(*std::min_element(cx, cx + 4))));
  const int x1 = std::min(vx1, static_cast<int>(std::ceil(*std::max_element(cx, cx + 4))));
  const int y0 = std::max(vy0, static_cast<int>(std::floor(*std::min_element(cy, cy + 4))));
  const int y1 = std::min(vy1, static_cast<int>(std::ceil(*std::max_element(cy, cy + 4))));
  if (x0 >= x1 || y0 >= y1) return;
  // Clip tests only for a chunk whose box is not wholly inside the periodic box (convex).
  v.clip = false;
  if (s.clip) {
    const float bx[4] = {float(x0), float(x1), float(x1), float(x0)}, by[4] = {float(y0), float(y0), float(y1), float(y1)};
    for (int i = 0; i < 4 && !v.clip; ++i)
      v.clip = !s.axis_box.inside(bx[i], by[i]) || (p.shadows && !s.floor_box.inside(bx[i], by[i]));
  }
  for (int ty = y0 - (y0 % kTile + kTile) % kTile; ty < y1; ty += kTile) {
    if ((ty / kBand) % threads != k) continue;
    for (int tx = x0 - (x0 % kTile + kTile) % kTile; tx < x1; tx += kTile) {
      const float tcx = tx + 0.5f * kTile, tcy = ty + 0.5f * kTile;
      const bool near_body = std::sqrt(distance2(v.body, v.lo, v.hi, v.st, tcx, tcy)) < body_reach + kTileReach;
      const bool near_shadow =
          p.shadows && std::sqrt(distance2(v.shadow, v.lo, v.hi, v.st, tcx, tcy)) < shadow_reach + kTileReach;
      if (!near_body && !near_shadow) continue;
      const F4 px4 = F4{0.5f, 1.5f, 2.5f, 3.5f} + static_cast<float>(tx);
      for (int y = std::max(ty, y0); y < std::min(ty + kTile, y1); ++y) {
        uint8_t* row = s.rgba + static_cast<size_t>(s.height - 1 - y) * s.width * 4;
        const float py = y + 0.5f;
        Nearest4 nb{}, ns{};
        // Lanes within reach of the body (d - br < 0.5) or of the shadow (sb < soft).
        I4 in_body = {0, 0, 0, 0}, in_shadow = {0, 0, 0, 0};
        if (near_body) {
          nb = nearest4<true>(v.body, v.lo, v.hi, v.st, px4, py);
          in_body = nb.d2 < (v.br + 0.5f) * (v.br + 0.5f);
        }
        if (near_shadow) {
          ns = nearest4<false>(v.shadow, v.lo, v.hi, v.st, px4, py);
          in_shadow = ns.d2 < shadow_reach * shadow_reach;
        }
        if (!any_lane(in_body | in_shadow)) continue;
        for (int x = std::max(tx, x0); x < std::min(tx + kTile, x1); ++x) {
          const int l = x - tx;
          if (!(in_body[l] | in_shadow[l])) continue;
          const float px = px4[l];
          const BodyPixel b = in_body[l] ? shade_body(s, v, nb, l, px, py) : BodyPixel{};
          const float sh = in_shadow[l] && b.cov_here < 1.0f ? shade_shadow(s, v, ns, l, px, py) : 0.0f;
          const float alpha = b.cov + sh * (1.0f - b.cov_here);
          if (alpha <= 0) continue;
          uint8_t* o = row + 4 * x;  // premultiplied over: c cov + dst (1 - alpha); the shadow is black
          for (int i = 0; i < 3; ++i) {
            const float c = b.c[i] * b.cov + o[i] * (1.0f / 255.0f) * (1.0f - alpha);
            o[i] = static_cast<uint8_t>(std::min(c, 1.0f) * 255.0f + 0.5f);
          }
        }
      }
    }
  }
}

}  // namespace

void composite_capsules(const std::vector<float>& points, const std::vector<Chunk>& chunks,
                        const std::vector<uint8_t>& colours, const CapsuleParams& p, uint8_t* rgba, int width,
                        int height, int threads) {
  if (chunks.empty()) return;
  const Camera& cam = *p.camera;
  const bool clip = p.clip_mode != 0 && p.clip[2] > p.clip[0];
  Shared s{points, colours, p, (cam.view.block<3, 3>(0, 0) * light_direction()).normalized(), clip,
           {}, {}, rgba, width, height};
  if (clip) {
    s.axis_box = screen_box(p, p.radius);
    s.floor_box = screen_box(p, 0.0f);
  }
  threads = std::max(1, threads);
  auto work = [&](int k) {
    for (const Chunk& g : chunks) composite_chunk(s, g, k, threads);
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < threads; ++k) pool.emplace_back(work, k);
  work(0);
  for (std::thread& t : pool) t.join();
}

}  // namespace myxo::render::detail
