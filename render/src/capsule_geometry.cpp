#include "capsule_geometry.hpp"

#include <algorithm>
#include <cmath>

namespace myxo::render::detail {

Eigen::Vector3f light_direction() { return Eigen::Vector3f(-0.40f, -0.35f, 0.85f).normalized(); }

namespace {
// Adds the oriented quads of one projected instance: chunks of `per_chunk`
// segments, each quad aligned with its chunk's end-to-end direction and padded
// by `pad` px around the chunk's body (and shadow) points.
void add_chunks(const float* pts, int N, bool shadows, int per_chunk, float pad, const Chunk& proto,
                std::vector<Chunk>& out) {
  for (int s0 = 0; s0 < N - 1; s0 += per_chunk) {
    const int s1 = std::min(s0 + per_chunk, N - 1) - 1;
    float ux = pts[4 * (s1 + 1)] - pts[4 * s0], uy = pts[4 * (s1 + 1) + 1] - pts[4 * s0 + 1];
    const float len = std::sqrt(ux * ux + uy * uy);
    if (len > 1e-3f) { ux /= len; uy /= len; } else { ux = 1; uy = 0; }
    float a0 = 1e30f, a1 = -1e30f, b0 = 1e30f, b1 = -1e30f;
    for (int pass = 0; pass < (shadows ? 2 : 1); ++pass)
      for (int k = s0; k <= s1 + 1; ++k) {
        const float* q = pts + 4 * (pass * N + k);
        const float a = q[0] * ux + q[1] * uy, b = -q[0] * uy + q[1] * ux;
        a0 = std::min(a0, a); a1 = std::max(a1, a);
        b0 = std::min(b0, b); b1 = std::max(b1, b);
      }
    a0 -= pad; a1 += pad; b0 -= pad; b1 += pad;
    Chunk g = proto;
    g.corner_px[0] = a0 * ux - b0 * uy;
    g.corner_px[1] = a0 * uy + b0 * ux;
    g.edges_px[0] = (a1 - a0) * ux;
    g.edges_px[1] = (a1 - a0) * uy;
    g.edges_px[2] = -(b1 - b0) * uy;
    g.edges_px[3] = (b1 - b0) * ux;
    g.segments = s0 | (s1 << 8);
    out.push_back(g);
  }
}
// The largest divisor s of N - 1 such that the polyline through particles 0, s, 2s, ...
// passes within `tol` px of every skipped particle (body and shadow); 1 if none.
int coarsest_stride(const float* pts, int N, bool shadows, float tol) {
  for (int s = N - 1; s > 1; --s) {
    if ((N - 1) % s != 0) continue;
    bool ok = true;
    for (int pass = 0; pass < (shadows ? 2 : 1) && ok; ++pass)
      for (int k = 0; k + s < N && ok; k += s) {
        const float* a = pts + 4 * (pass * N + k);
        const float* b = a + 4 * s;
        const float ux = b[0] - a[0], uy = b[1] - a[1], l2 = std::max(ux * ux + uy * uy, 1e-12f);
        for (int j = 1; j < s && ok; ++j) {
          const float* q = a + 4 * j;
          const float t = std::clamp(((q[0] - a[0]) * ux + (q[1] - a[1]) * uy) / l2, 0.0f, 1.0f);
          const float ex = q[0] - a[0] - t * ux, ey = q[1] - a[1] - t * uy;
          ok = ex * ex + ey * ey < tol * tol;
        }
      }
    if (ok) return s;
  }
  return 1;
}
}  // namespace

void project_cells(const std::vector<float>& pos, const std::vector<Instance>& instances, const CapsuleParams& p,
                   std::vector<float>& points, std::vector<Chunk>& out) {
  const Camera& cam = *p.camera;
  const int N = p.N;
  const float R = p.radius, scale = cam.proj_y * p.viewport[3] * 0.5f;
  const Eigen::Vector3f L = light_direction();
  const float ox = -L.x() / L.z() * R, oy = -L.y() / L.z() * R;  // shadow of the axis (height R; 3D: its z)
  points.resize(instances.size() * 2 * static_cast<size_t>(N) * 4);
  out.clear();
  out.reserve(instances.size());
  const Eigen::Matrix4f& VP = cam.view_proj;
  const float vx0 = p.viewport[0], vy0 = p.viewport[1], vx1 = vx0 + p.viewport[2], vy1 = vy0 + p.viewport[3];
  size_t slots = 0;
  for (const Instance& in : instances) {
    float* dst = &points[slots * 2 * static_cast<size_t>(N) * 4];
    float x0 = 1e30f, y0 = 1e30f, x1 = -1e30f, y1 = -1e30f, rmax = 0, seg_px = 0;
    bool behind = false;
    for (int k = 0; k < (p.shadows ? 2 * N : N); ++k) {
      const int i = k % N;
      const size_t row = static_cast<size_t>(in.cell) * N + i;
      const float* w = &pos[row * 2];
      const float h = p.heights ? (*p.heights)[row] : R;  // the axis height: W/2 in 2D, z in 3D
      Eigen::Vector4f q(w[0] + in.shift[0], w[1] + in.shift[1], h, 1.0f);
      if (k >= N) {
        const float sx = p.heights ? -L.x() / L.z() * h : ox, sy = p.heights ? -L.y() / L.z() * h : oy;
        q = Eigen::Vector4f(q.x() + sx, q.y() + sy, 0.0f, 1.0f);
      }
      Eigen::Vector4f c = VP * q;
      if (c.w() <= 1e-6f) { behind = true; break; }
      const float sx = p.viewport[0] + (c.x() / c.w() + 1) * 0.5f * p.viewport[2];
      const float sy = p.viewport[1] + (c.y() / c.w() + 1) * 0.5f * p.viewport[3];
      const float r = R * scale / c.w();
      dst[4 * k] = sx;
      dst[4 * k + 1] = sy;
      dst[4 * k + 2] = r;
      dst[4 * k + 3] = 0;
      if (k > 0 && k < N) {
        const float dx = sx - dst[4 * k - 4], dy = sy - dst[4 * k - 3];
        seg_px += std::sqrt(dx * dx + dy * dy);  // not hypot: its overflow care costs 4% of a 10k-cell frame
      }
      x0 = std::min(x0, sx); x1 = std::max(x1, sx);
      y0 = std::min(y0, sy); y1 = std::max(y1, sy);
      rmax = std::max(rmax, r);
    }
    if (behind) continue;
    // Coverage reaches 0.5 px beyond the radius (at least 0.5 px); shadows are softer.
    const float pad = std::max(rmax, 0.5f) * (p.shadows ? 2.0f : 1.0f) + 0.75f;
    if (x1 + pad < vx0 || x0 - pad > vx1 || y1 + pad < vy0 || y0 - pad > vy1) continue;  // off screen
    // Chunks of 3 segments when segments are long against the pad (less area, a shorter
    // loop per pixel); one quad per cell when the cell is only a few pixels long, and then
    // the polyline through every `stride`-th particle if that moves no point by 0.2 px.
    seg_px /= static_cast<float>(std::max(N - 1, 1));
    const int per_chunk = seg_px > 1.5f * pad ? 3 : N - 1;
    const int stride = per_chunk == N - 1 ? coarsest_stride(dst, N, p.shadows, 0.2f) : 1;
    for (int pass = 0; pass < (p.shadows ? 2 : 1); ++pass)  // w: 1 / |segment|^2 (px), for the distance loops
      for (int i = 0; i + stride < N; i += stride) {
        float* q = dst + 4 * (pass * N + i);
        const float dx = q[4 * stride] - q[0], dy = q[4 * stride + 1] - q[1];
        q[3] = 1.0f / std::max(dx * dx + dy * dy, 1e-6f);
      }
    Chunk g{};
    g.index = static_cast<int32_t>(slots);
    g.cell = in.cell;
    g.lead = in.lead;
    add_chunks(dst, N, p.shadows, per_chunk, pad, g, out);
    if (stride > 1) out.back().segments |= stride << 16;
    ++slots;
  }
  points.resize(slots * 2 * static_cast<size_t>(N) * 4);
}

}  // namespace myxo::render::detail
