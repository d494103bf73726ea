// Golden images: the fixed three-cell scene in every colouring and view,
// compared with golden/<name>.png. Metric (see docs/RENDER.md):
//   pass  <=>  RMS over all 8-bit channels <= 2.0
//         AND  at most 0.1% of pixels differ by more than 64 in any channel.
// MYXO_UPDATE_GOLDEN=1 rewrites the goldens instead of comparing.
// On failure actual/expected/diff PNGs go to <build>/golden_out/.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "myxo/render.hpp"
#include "myxo/render_testing.hpp"

using namespace myxo;
using namespace myxo::render;
namespace fs = std::filesystem;

namespace {
constexpr double kMaxRms = 2.0;
constexpr double kMaxBadFraction = 0.001;
constexpr int kBadLevel = 64;

struct Diff {
  double rms = 1e9, bad_fraction = 1;
  bool same_size = false;
  bool pass() const { return same_size && rms <= kMaxRms && bad_fraction <= kMaxBadFraction; }
};

Diff compare(const cv::Mat& a, const cv::Mat& b, cv::Mat* diff_img = nullptr) {
  Diff d;
  if (a.size() != b.size() || a.type() != b.type()) return d;
  d.same_size = true;
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  d.rms = cv::norm(a, b, cv::NORM_L2) / std::sqrt(static_cast<double>(a.total() * a.channels()));
  std::vector<cv::Mat> ch;
  cv::split(diff, ch);
  cv::Mat mx = cv::max(cv::max(ch[0], ch[1]), ch[2]);
  d.bad_fraction = static_cast<double>(cv::countNonZero(mx > kBadLevel)) / static_cast<double>(a.total());
  if (diff_img) *diff_img = diff * 4;  // amplified for viewing
  return d;
}

struct Case {
  std::string name;
  Colouring colouring;
  View view;
  bool periodic;
};

const std::vector<Case>& cases() {
  static const std::vector<Case> c = {
      {"top_plain", Colouring::Plain, View::Top, true},
      {"top_plain_open", Colouring::Plain, View::Top, false},
      {"top_speed", Colouring::Speed, View::Top, true},
      {"top_strain", Colouring::Strain, View::Top, true},
      {"top_cluster", Colouring::Cluster, View::Top, true},
      {"top_orientation", Colouring::Orientation, View::Top, true},
      {"perspective_plain", Colouring::Plain, View::Perspective, true},
      {"perspective_speed", Colouring::Speed, View::Perspective, true},
      {"perspective_cluster", Colouring::Cluster, View::Perspective, false},
      {"front_plain", Colouring::Plain, View::Front, true},
      {"front_strain", Colouring::Strain, View::Front, false},
  };
  return c;
}

RenderOptions options_for(const Case& c) {
  RenderOptions o;
  o.width = 320;
  o.height = 240;
  o.samples = 4;
  o.colouring = c.colouring;
  o.view = c.view;
  o.title = "golden";
  return o;
}

cv::Mat render_case(const Case& c, const Frame& f) {
  Renderer r(options_for(c));
  return r.draw(f).clone();
}

fs::path golden_path(const std::string& name) { return fs::path(MYXO_SOURCE_DIR) / "golden" / (name + ".png"); }

bool updating() {
  const char* e = std::getenv("MYXO_UPDATE_GOLDEN");
  return e && std::string(e) == "1";
}

// Returns the comparison; writes artefacts and reports on failure.
Diff check_against_golden(const std::string& name, const cv::Mat& actual) {
  const fs::path g = golden_path(name);
  if (updating()) {
    write_png(g.string(), actual);
    MESSAGE("updated ", g.string());
    Diff ok;
    ok.rms = 0;
    ok.bad_fraction = 0;
    ok.same_size = true;
    return ok;
  }
  if (!fs::exists(g)) {
    FAIL_CHECK("golden ", g.string(), " is missing; regenerate with: MYXO_UPDATE_GOLDEN=1 ",
               "./tests/test_render_golden (in the build dir), then look at and commit the PNGs");
    return Diff{};
  }
  const cv::Mat expected = cv::imread(g.string(), cv::IMREAD_COLOR);
  cv::Mat diff;
  const Diff d = compare(actual, expected, &diff);
  if (!d.pass()) {
    const fs::path out = fs::path(MYXO_BINARY_DIR) / "golden_out";
    fs::create_directories(out);
    write_png((out / (name + "_actual.png")).string(), actual);
    if (!expected.empty()) write_png((out / (name + "_expected.png")).string(), expected);
    if (!diff.empty()) write_png((out / (name + "_diff.png")).string(), diff);
    MESSAGE(name, ": RMS ", d.rms, " (max ", kMaxRms, "), pixels off by >", kBadLevel, ": ", 100 * d.bad_fraction,
            "% (max ", 100 * kMaxBadFraction, "%); images in ", out.string());
  }
  return d;
}
}  // namespace

TEST_CASE("golden: every colouring and view matches its golden image") {
  for (const Case& c : cases()) {
    CAPTURE(c.name);
    const cv::Mat img = render_case(c, testing::three_cells(c.periodic));
    CHECK(check_against_golden(c.name, img).pass());
  }
}

TEST_CASE("golden: the metric catches a missing cell, a wrong colour and a shifted camera") {
  const Case plain = cases()[0], speed = cases()[2];
  REQUIRE(plain.name == "top_plain");
  REQUIRE(speed.name == "top_speed");
  const Frame base = testing::three_cells();
  const cv::Mat ref_plain = render_case(plain, base), ref_speed = render_case(speed, base);
  CHECK(compare(ref_plain, render_case(plain, base)).pass());  // unmutated passes

  SUBCASE("missing cell") {
    Frame f = base;
    const size_t per = static_cast<size_t>(f.N) * 2;
    f.position.erase(f.position.begin(), f.position.begin() + static_cast<long>(per));
    f.velocity.erase(f.velocity.begin(), f.velocity.begin() + static_cast<long>(per));
    f.direction.erase(f.direction.begin());
    f.cluster.erase(f.cluster.begin());
    f.segment_energy.erase(f.segment_energy.begin(), f.segment_energy.begin() + (f.N - 1));
    const Diff d = compare(ref_plain, render_case(plain, f));
    CAPTURE(d.rms);
    CAPTURE(d.bad_fraction);
    CHECK_FALSE(d.pass());
  }
  SUBCASE("wrong colour") {
    Frame f = base;
    for (int i = 0; i < 2 * f.N; ++i) f.velocity[static_cast<size_t>(2 * f.N + i)] *= 3.0 / 7.0;  // cell 1: 7 -> 3 um/min
    const Diff d = compare(ref_speed, render_case(speed, f));
    CAPTURE(d.rms);
    CAPTURE(d.bad_fraction);
    CHECK_FALSE(d.pass());
  }
  SUBCASE("shifted camera (scene moved 0.3 um = 3 px diagonally)") {
    Frame f = base;
    for (double& p : f.position) p += 0.3e-6;
    const Diff d = compare(ref_plain, render_case(plain, f));
    CAPTURE(d.rms);
    CAPTURE(d.bad_fraction);
    CHECK_FALSE(d.pass());
  }
}
