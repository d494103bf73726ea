// Renderer behaviour on real pixels: where cells are drawn, periodic images,
// colourings, furniture-free geometry, video containers, error messages.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "myxo/render.hpp"
#include "myxo/render_testing.hpp"

using namespace myxo;
using namespace myxo::render;
namespace fs = std::filesystem;

namespace {
constexpr double um = 1e-6;

RenderOptions small(Colouring c = Colouring::Plain, View v = View::Top) {
  RenderOptions o;
  o.width = 320;
  o.height = 240;
  o.colouring = c;
  o.view = v;
  o.furniture = false;  // plot area = whole image: geometry is exact
  return o;
}

cv::Vec3b at(const Renderer& r, const cv::Mat& img, double x_um, double y_um) {
  cv::Point2d p = r.world_to_pixel(x_um * um, y_um * um);
  int col = static_cast<int>(std::floor(p.x)), row = static_cast<int>(std::floor(p.y));
  REQUIRE(col >= 0);
  REQUIRE(row >= 0);
  REQUIRE(col < img.cols);
  REQUIRE(row < img.rows);
  return img.at<cv::Vec3b>(row, col);
}

int sum(cv::Vec3b v) { return v[0] + v[1] + v[2]; }
bool is_white(cv::Vec3b v) { return v[0] == 255 && v[1] == 255 && v[2] == 255; }
bool near(cv::Vec3b v, int b, int g, int r, int tol) {
  return std::abs(v[0] - b) <= tol && std::abs(v[1] - g) <= tol && std::abs(v[2] - r) <= tol;
}
fs::path out_dir() {
  fs::path d = fs::path(MYXO_BINARY_DIR) / "render_test_out";
  fs::create_directories(d);
  return d;
}
}  // namespace

TEST_CASE("render: camera maps the periodic box onto the image (top view, no furniture)") {
  Renderer r(small());
  const cv::Mat& img = r.draw(testing::three_cells());
  REQUIRE(img.type() == CV_8UC3);
  REQUIRE(img.cols == 320);
  REQUIRE(img.rows == 240);
  // Box 30 x 20 um fitted to the width: 0.09375 um/px, y centred on 10 um, +y up.
  cv::Point2d o = r.world_to_pixel(0, 0), c = r.world_to_pixel(30 * um, 20 * um);
  CHECK(o.x == doctest::Approx(0).epsilon(1e-3));
  CHECK(c.x == doctest::Approx(320).epsilon(1e-3));
  CHECK(o.y == doctest::Approx(120 + 10 / 0.09375).epsilon(1e-3));
  CHECK(c.y == doctest::Approx(120 - 10 / 0.09375).epsilon(1e-3));
}

TEST_CASE("render: cell pixels where the cells are, background elsewhere, periodic image") {
  Renderer r(small());
  const cv::Mat img = r.draw(testing::three_cells()).clone();
  // Cell 0: axis y = 6 um, x = 6..10.5 um. Plain colour RGB(120,150,170) mid-cell.
  CHECK(near(at(r, img, 8.5, 6.0), 170, 150, 120, 12));
  CHECK(is_white(at(r, img, 8.5, 7.0)));   // 1 um off the axis (W/2 = 0.25 um)
  CHECK(is_white(at(r, img, 8.5, 5.0)));
  CHECK(is_white(at(r, img, 12.0, 6.0)));  // beyond the trailing pole
  CHECK(is_white(at(r, img, 20.0, 3.0)));  // empty box
  // Cell 2 runs x = 27.5..32 um at y = 10: drawn at the right edge ...
  CHECK(near(at(r, img, 29.0, 10.0), 170, 150, 120, 12));
  // ... and its periodic image at x = 0..2 um on the left edge.
  CHECK(near(at(r, img, 1.0, 10.0), 170, 150, 120, 12));
  CHECK(is_white(at(r, img, 3.5, 10.0)));
  CHECK(is_white(at(r, img, 1.0, 12.0)));
  // Outside the box (y > 20 um) is the paper colour, never cells.
  CHECK(near(at(r, img, 1.0, 20.8), 245, 246, 247, 2));
}

TEST_CASE("render: perspective view draws a cell crossing the periodic edge on both sides") {
  Renderer r(small(Colouring::Plain, View::Perspective));
  const cv::Mat img = r.draw(testing::three_cells()).clone();
  // Pixel at a point of the axis (height W/2 = 0.25 um); the plain colour is bluish
  // (BGR 170, 150, 120) under any shading, the substrate is grey.
  auto pix = [&](double x_um, double y_um) {
    cv::Point2d p = r.world_to_pixel(x_um * um, y_um * um, 0.25 * um);
    return img.at<cv::Vec3b>(static_cast<int>(std::floor(p.y)), static_cast<int>(std::floor(p.x)));
  };
  auto bluish = [](cv::Vec3b v) { return v[0] > v[2] + 25; };
  CHECK(bluish(pix(8.5, 6.0)));   // cell 0
  CHECK(bluish(pix(29.0, 10.0)));  // cell 2 at the right edge ...
  CHECK(bluish(pix(1.0, 10.0)));   // ... and its periodic image on the left edge
  CHECK_FALSE(bluish(pix(3.5, 10.0)));
  CHECK_FALSE(bluish(pix(20.0, 3.0)));
  CHECK_FALSE(bluish(pix(30.5, 10.0)));  // the cell's part beyond the box is cut off ...
  CHECK_FALSE(bluish(pix(-0.5, 10.0)));  // ... and so is its image's
}

TEST_CASE("render: the camera can be placed by hand (centre, extent, perspective elevation)") {
  const Frame f = testing::three_cells();
  RenderOptions o = small(Colouring::Plain, View::Top);
  o.camera_x_m = 8.25 * um;  // cell 0's middle
  o.camera_y_m = 6.0 * um;
  o.camera_extent_m = 6.0 * um;
  Renderer r(o);
  const cv::Mat img = r.draw(f).clone();
  const cv::Point2d mid = r.world_to_pixel(8.25 * um, 6.0 * um);
  CHECK(mid.x == doctest::Approx(160).epsilon(1e-3));
  CHECK(mid.y == doctest::Approx(120).epsilon(1e-3));
  CHECK(r.world_to_pixel(11.25 * um, 6.0 * um).y == doctest::Approx(120).epsilon(1e-3));
  // 6 um fill the 240 px height (the narrower side): 40 px per um
  CHECK(r.world_to_pixel(8.25 * um, 9.0 * um).y == doctest::Approx(0).epsilon(1e-3));
  CHECK_FALSE(is_white(at(r, img, 8.25, 6.0)));  // the cell fills the centre
  CHECK(r.world_to_pixel(15 * um, 12 * um).x > 320);  // cell 1 is outside the image
  Renderer whole(small(Colouring::Plain, View::Top));
  CHECK(cv::norm(img, whole.draw(f), cv::NORM_L1) > 1e5);

  RenderOptions p = small(Colouring::Plain, View::Perspective);
  Renderer low(p);
  p.camera_elevation_rad = 80 * M_PI / 180;
  Renderer high(p);
  const cv::Mat a = low.draw(f).clone(), b = high.draw(f).clone();
  // Both look at the box's centre; from higher up the box's near and far edges come closer in size.
  CHECK(low.world_to_pixel(15 * um, 10 * um).x == doctest::Approx(160).epsilon(1e-2));
  CHECK(high.world_to_pixel(15 * um, 10 * um).x == doctest::Approx(160).epsilon(1e-2));
  auto width_at = [](const Renderer& r, double y) {
    return r.world_to_pixel(30 * um, y * um).x - r.world_to_pixel(0, y * um).x;
  };
  CHECK(width_at(high, 20) / width_at(high, 0) > width_at(low, 20) / width_at(low, 0));
  CHECK(cv::norm(a, b, cv::NORM_L1) > 1e5);
}

// The 3D views' cells are composited on the CPU, rows shared between threads: each pixel is
// written by one thread, in the chunks' order, so the thread count cannot change the image.
TEST_CASE("render: perspective and front images do not depend on the compositing thread count") {
  const Frame f = testing::random_scene(1500, 10, 7);
  for (View v : {View::Perspective, View::Front}) {
    CAPTURE(to_string(v));
    cv::Mat first;
    for (int threads : {1, 2, 5}) {
      RenderOptions o = small(Colouring::Speed, v);
      o.width = 640;
      o.height = 360;
      o.threads = threads;
      Renderer r(o);
      const cv::Mat img = r.draw(f).clone();
      if (first.empty()) {
        first = img;
        RenderOptions none = o;
        Frame empty = f;
        empty.position.clear();
        empty.velocity.clear();
        empty.direction.clear();
        Renderer re(none);
        CHECK(cv::norm(img, re.draw(empty), cv::NORM_L1) > 1e5);  // the cells are drawn
      } else {
        CAPTURE(threads);
        CHECK(cv::norm(first, img, cv::NORM_INF) == 0);
      }
    }
  }
}

TEST_CASE("render: a title too long for the frame is shrunk and cut, never drawn past the edge") {
  RenderOptions o = small();
  o.furniture = true;
  o.title = std::string("Movie 9.9  a very long title that cannot fit in a 320 px wide frame at any size, ") +
            "so it must end in an ellipsis";
  Renderer r(o);
  const cv::Mat img = r.draw(testing::three_cells()).clone();
  const int band = static_cast<int>(std::lround(1.9 * std::max(10.0, std::round(0.028 * o.height))));
  auto ink = [&](int c0, int c1) {  // dark pixels in the title band, columns [c0, c1)
    int n = 0;
    for (int y = 0; y < band; ++y)
      for (int x = c0; x < c1; ++x) n += sum(img.at<cv::Vec3b>(y, x)) < 300;
    return n;
  };
  CHECK(ink(80, 280) > 50);          // the title is there
  CHECK(ink(img.cols - 4, img.cols) == 0);  // and stops before the right edge
}

TEST_CASE("render: cells a few pixels long (drawn as one quad, coarse polyline) are where they are") {
  RenderOptions o = small();
  o.width = 96;  // 3.2 px/um: a cell is 14 px long and 1.6 px wide, segments 1.6 px
  o.height = 64;
  Renderer r(o);
  const cv::Mat img = r.draw(testing::three_cells()).clone();
  auto dark = [](cv::Vec3b v) { return sum(v) < 3 * 200; };
  CHECK(dark(at(r, img, 8.5, 6.0)));     // straight cell 0: one coarse segment
  CHECK(dark(at(r, img, 6.5, 6.0)));
  CHECK(dark(at(r, img, 10.0, 6.0)));
  CHECK(is_white(at(r, img, 8.5, 7.5)));
  CHECK(is_white(at(r, img, 12.5, 6.0)));
  for (double a : {-0.5, 0.0, 0.5}) {      // the arc of cell 1 is followed, not its chord
    CHECK(dark(at(r, img, 15 + 3.5 * std::sin(a), 12 + 3.5 * std::cos(a))));
  }
  CHECK(is_white(at(r, img, 15.0, 12.0 + 3.5 * std::cos(0.6) - 0.9)));  // inside the bow: empty
  CHECK(dark(at(r, img, 29.0, 10.0)));
  CHECK(dark(at(r, img, 1.0, 10.0)));    // periodic image
}

TEST_CASE("render: a coarse polyline keeps per-segment colours (strain along a straight cell)") {
  // At 96 x 64 px the straight cell 0 is one coarse segment over 9 fine ones; three_cells gives
  // its segments energies rising by 10^(3/26) each (magma, log scale). The colour must follow the
  // fine segment under the pixel: it used to be the middle segment's along the whole cell.
  RenderOptions o = small(Colouring::Strain);
  o.width = 96;
  o.height = 64;
  Renderer r(o);
  const cv::Mat img = r.draw(testing::three_cells()).clone();
  // Cell 0 runs from x = 6 um (particle 0, segment 0) to 10.5 um (segment 8); its leading pole
  // (x = 6) is darkened, so compare points inside segments 2 and 7 away from both poles.
  const cv::Vec3b seg2 = at(r, img, 7.25, 6.0), seg7 = at(r, img, 9.75, 6.0);
  INFO("segment 2 BGR ", int(seg2[0]), ",", int(seg2[1]), ",", int(seg2[2]), "; segment 7 ", int(seg7[0]), ",",
       int(seg7[1]), ",", int(seg7[2]));
  CHECK(sum(seg7) > sum(seg2) + 40);  // magma brightens with energy
}

TEST_CASE("render: the leading pole is darker than the cell body") {
  Renderer r(small());
  const cv::Mat img = r.draw(testing::three_cells()).clone();
  // Cell 0 leads with particle 0 (x = 6 um); cell 1 leads with particle N-1.
  CHECK(sum(at(r, img, 6.0, 6.0)) + 60 < sum(at(r, img, 8.5, 6.0)));
  CHECK(sum(at(r, img, 10.5, 6.0)) > sum(at(r, img, 6.0, 6.0)) + 60);  // trailing pole not darkened
  double a = 0.6, R = 3.5;
  cv::Vec3b lead1 = at(r, img, 15 + R * std::sin(a), 12 + R * std::cos(a));
  cv::Vec3b trail1 = at(r, img, 15 - R * std::sin(a), 12 + R * std::cos(a));
  CHECK(sum(lead1) + 60 < sum(trail1));
}

TEST_CASE("render: speed colouring separates a slow and a fast cell (viridis)") {
  Renderer r(small(Colouring::Speed));
  const cv::Mat img = r.draw(testing::three_cells()).clone();
  cv::Vec3b slow = at(r, img, 8.5, 6.0);   // 1 um/min of 8: dark purple
  cv::Vec3b fast = at(r, img, 15.0, 15.5);  // 7 um/min of 8: yellow-green
  INFO("slow BGR ", int(slow[0]), ",", int(slow[1]), ",", int(slow[2]), " fast ", int(fast[0]), ",",
       int(fast[1]), ",", int(fast[2]));
  CHECK(slow[1] < 80);    // little green
  CHECK(slow[0] > slow[1]);  // more blue than green
  CHECK(fast[1] > 180);   // bright green
  CHECK(fast[0] < 90);    // little blue
  CHECK(std::abs(fast[1] - slow[1]) > 100);
}

TEST_CASE("render: cluster colouring: single cells white, same id same colour") {
  Renderer r(small(Colouring::Cluster));
  const cv::Mat img = r.draw(testing::three_cells()).clone();
  CHECK(near(at(r, img, 8.5, 6.0), 255, 255, 255, 3));  // cell 0 is single (-1)
  cv::Vec3b c1 = at(r, img, 15.0, 15.5), c2 = at(r, img, 29.0, 10.0);  // both cluster 3
  CHECK(near(c1, c2[0], c2[1], c2[2], 3));
  CHECK_FALSE(near(c1, 255, 255, 255, 30));
  CHECK_FALSE(is_white(at(r, img, 20.0, 3.0)));  // domain tinted so white cells show
}

TEST_CASE("render: open domain fits all cells, no periodic images") {
  Renderer r(small());
  const cv::Mat img = r.draw(testing::three_cells(false)).clone();
  for (double x : {6.5, 10.0, 28.0, 31.5}) {
    cv::Point2d p = r.world_to_pixel(x * um, 10 * um);
    CHECK(p.x > 0);
    CHECK(p.x < 320);
  }
  CHECK(near(at(r, img, 8.5, 6.0), 170, 150, 120, 12));
  CHECK(near(at(r, img, 31.5, 10.0), 170, 150, 120, 12));  // cell 2 not cut at 30 um
  CHECK(is_white(at(r, img, 20.0, 8.0)));
}

TEST_CASE("render: reruns are bit-identical, and all views draw something") {
  for (View v : {View::Top, View::Perspective, View::Front}) {
    RenderOptions o = small(Colouring::Speed, v);
    o.furniture = true;
    Renderer r(o);
    const cv::Mat a = r.draw(testing::three_cells()).clone();
    const cv::Mat b = r.draw(testing::three_cells()).clone();
    CAPTURE(to_string(v));
    CHECK(cv::norm(a, b, cv::NORM_INF) == 0);
    RenderOptions e = o;
    Frame empty = testing::three_cells();
    empty.position.clear();
    empty.velocity.clear();
    empty.direction.clear();
    empty.cluster.clear();
    empty.segment_energy.clear();
    Renderer re(e);
    const cv::Mat c = re.draw(empty).clone();
    CHECK(cv::norm(a, c, cv::NORM_INF) > 100);  // the cells made a difference
  }
}

TEST_CASE("render: options parse and errors are clear") {
  CHECK(parse_colouring("strain") == Colouring::Strain);
  CHECK(parse_view("front") == View::Front);
  try {
    parse_colouring("rainbow");
    FAIL("no throw");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).find("plain, speed, strain, cluster, orientation") != std::string::npos);
  }
  CHECK_THROWS_AS(parse_view("side"), std::invalid_argument);
  CHECK(needs(Colouring::Speed).velocity);
  CHECK_FALSE(needs(Colouring::Plain).velocity);
  CHECK(needs(Colouring::Cluster).cluster);
  CHECK(needs(Colouring::Strain).segment_energy);

  Frame f = testing::three_cells();
  f.velocity.clear();
  Renderer r(small(Colouring::Speed));
  try {
    r.draw(f);
    FAIL("no throw");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).find("velocity") != std::string::npos);
  }
  Renderer plain(small());
  CHECK_NOTHROW(plain.draw(f));  // plain does not need velocity
}

TEST_CASE("render: mp4, avi and PNG sequence have the frames written") {
  Renderer r(small(Colouring::Speed));
  Frame f = testing::three_cells();
  const fs::path dir = out_dir();
  const int n = 12;
  for (const char* name : {"movie.mp4", "movie.avi"}) {
    const std::string path = (dir / name).string();
    fs::remove(path);
    {
      VideoWriter w(path, 10, {320, 240});
      for (int i = 0; i < n; ++i) {
        f.time = 60.0 * i;
        w.write(r.draw(f));
      }
      w.close();
      CHECK(w.frames() == n);
    }
    cv::VideoCapture cap(path, cv::CAP_FFMPEG);
    REQUIRE(cap.isOpened());
    int read = 0;
    cv::Mat m;
    while (cap.read(m)) {
      CHECK(m.cols == 320);
      CHECK(m.rows == 240);
      ++read;
    }
    CAPTURE(name);
    CHECK(read == n);
  }
  const fs::path seq = dir / "seq";
  fs::remove_all(seq);
  {
    VideoWriter w(seq.string() + "/", 10, {320, 240});
    for (int i = 0; i < 3; ++i) w.write(r.draw(f));
  }
  CHECK(fs::exists(seq / "frame_00000.png"));
  CHECK(fs::exists(seq / "frame_00002.png"));
  CHECK_FALSE(fs::exists(seq / "frame_00003.png"));
  CHECK(cv::imread((seq / "frame_00001.png").string()).cols == 320);
}

TEST_CASE("render: video writer refuses bad input with a clear message") {
  CHECK_THROWS_AS(VideoWriter("/proc/no_such_dir/x.mp4", 10, {320, 240}), std::runtime_error);
  CHECK_THROWS_AS(VideoWriter((out_dir() / "odd.mp4").string(), 10, {321, 240}), std::runtime_error);
  CHECK_THROWS_AS(VideoWriter((out_dir() / "x.mkv").string(), 10, {320, 240}), std::runtime_error);
  VideoWriter w((out_dir() / "size.avi").string(), 10, {320, 240});
  CHECK_THROWS_AS(w.write(cv::Mat(100, 100, CV_8UC3)), std::runtime_error);
}
