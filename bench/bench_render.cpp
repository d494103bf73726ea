// Renderer throughput: ms/frame (median) for 500, 1000, 10000 random cells
// (N=10) at 1280x720, top and perspective, MSAA 1 vs 4; plus H.264 encode.
// Build: cmake --build <build> --target bench_render; run: ./bench/bench_render [reps [cells [view [draw]]]]
// (`draw`: no movie/encode part, e.g. valgrind --tool=callgrind ./bench/bench_render 3 10000 top draw)
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "myxo/render.hpp"
#include "myxo/render_testing.hpp"

#include "bench_support.hpp"

using myxo::bench::median;

using namespace myxo::render;
using Clock = std::chrono::steady_clock;

// Process CPU time (all llvmpipe threads), ms: less sensitive to other load than wall time.
static double cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(3, std::atoi(argv[1])) : 15;
  const int only_cells = argc > 2 ? std::atoi(argv[2]) : -1;  // for perf/callgrind: one scene size
  const std::string only_view = argc > 3 ? argv[3] : "";
  const bool draw_only = argc > 4 && std::string(argv[4]) == "draw";  // e.g. under callgrind
  std::printf("wall = median wall ms/frame; cpu = median process CPU ms/frame (2 llvmpipe threads)\n");
  std::printf("%-12s %6s %7s %9s %9s %8s\n", "view", "cells", "samples", "wall", "fps", "cpu");
  for (View view : {View::Top, View::Perspective})
    for (int cells : {500, 1000, 10000})
      for (int samples : {1, 4}) {
        if ((only_cells >= 0 && cells != only_cells) || (!only_view.empty() && only_view != to_string(view))) continue;
        RenderOptions o;
        o.view = view;
        o.samples = samples;
        o.colouring = Colouring::Speed;
        Renderer r(o);
        myxo::Frame f = testing::random_scene(cells, 10, 42);
        r.draw(f);  // warm-up (shader compile, buffer allocation)
        std::vector<double> ms, cpu;
        for (int i = 0; i < reps; ++i) {
          auto t0 = Clock::now();
          double c0 = cpu_ms();
          r.draw(f);
          cpu.push_back(cpu_ms() - c0);
          ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        }
        double m = median(ms);
        std::printf("%-12s %6d %7d %9.1f %9.1f %8.1f\n", to_string(view).c_str(), cells, samples, m, 1000 / m,
                    median(cpu));
        std::fflush(stdout);
      }
  // A movie as `myxo movie` / `myxo render` make it: draw, then hand the frame to the
  // VideoWriter, whose worker thread encodes while the next frame is drawn. Frames/s over
  // the whole run including close(), 10000 cells, top view, 1 sample.
  if (draw_only) return 0;
  if (only_cells < 0 || only_cells == 10000) {
    RenderOptions o;
    o.colouring = Colouring::Speed;
    Renderer r(o);
    myxo::Frame f = testing::random_scene(10000, 10, 42);
    r.draw(f);
    const auto path = (std::filesystem::temp_directory_path() / "bench_render_movie.mp4").string();
    const int frames = std::max(25, 4 * reps);
    auto t0 = Clock::now();
    {
      VideoWriter w(path, 25, cv::Size(o.width, o.height));
      for (int i = 0; i < frames; ++i) {
        f.time += 30;
        w.write(r.draw(f));
      }
      w.close();
    }
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    std::printf("movie .mp4 10000 cells top 1280x720, draw + encode overlapped: %.1f frames/s (%d frames in %.2f s)\n",
                frames / s, frames, s);
    std::filesystem::remove(path);
  }
  // Encoding only (frame already rendered).
  RenderOptions o;
  Renderer r(o);
  const cv::Mat img = r.draw(testing::random_scene(1000, 10, 42)).clone();
  const auto path = std::filesystem::temp_directory_path() / "bench_render.mp4";
  for (const char* ext : {".mp4", ".avi"}) {
    auto p = path;
    p.replace_extension(ext);
    VideoWriter w(p.string(), 25, img.size());
    std::vector<double> ms;
    for (int i = 0; i < reps * 2; ++i) {
      auto t0 = Clock::now();
      w.write(img);
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
    auto t0 = Clock::now();
    w.close();
    double close_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    double m = median(ms);
    std::printf("encode %-5s 1280x720: %.1f ms/frame median (%.1f fps), close %.0f ms\n", ext, m, 1000 / m, close_ms);
    std::filesystem::remove(p);
  }
  return 0;
}
