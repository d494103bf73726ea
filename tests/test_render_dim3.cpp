// The renderer reads 3D frames (thesis 6.2): x, y as in 2D and the axis height z for the
// perspective and front views. A 3D frame resting on the substrate (z = W/2) draws exactly the
// 2D frame's image.
#include <doctest/doctest.h>

#include <opencv2/core.hpp>
#include <string>

#include "myxo/render.hpp"
#include "myxo/render_testing.hpp"

using namespace myxo;
using namespace myxo::render;

namespace {
// f with a z column: z for every particle, 0 velocity along z.
Frame lift(const Frame& f, double z) {
  Frame g = f;
  g.dims = 3;
  g.position.clear();
  g.velocity.clear();
  for (int p = 0; p < f.particles(); ++p) {
    g.position.insert(g.position.end(), {f.position[2 * p], f.position[2 * p + 1], z});
    if (!f.velocity.empty()) g.velocity.insert(g.velocity.end(), {f.velocity[2 * p], f.velocity[2 * p + 1], 0.0});
  }
  if (g.periodic) g.box[2] = g.box[0];
  return g;
}
}  // namespace

TEST_CASE("render: a 3D frame at z = W/2 draws the 2D frame's image; raised cells draw elsewhere") {
  const Frame f2 = testing::three_cells();
  for (View v : {View::Top, View::Perspective, View::Front}) {
    CAPTURE(to_string(v));
    RenderOptions o;
    o.width = 320;
    o.height = 240;
    o.colouring = Colouring::Speed;
    o.view = v;
    Renderer r(o);
    const cv::Mat a = r.draw(f2).clone();
    const cv::Mat b = r.draw(lift(f2, 0.5 * f2.width)).clone();
    CHECK(cv::norm(a, b, cv::NORM_INF) == 0);
    if (v == View::Top) continue;  // seen from above, height changes nothing but the shading
    const cv::Mat c = r.draw(lift(f2, 0.5 * f2.width + 3e-6)).clone();
    CHECK(cv::norm(a, c, cv::NORM_INF) > 50);
  }
}
