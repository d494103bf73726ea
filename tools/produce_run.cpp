// `myxo produce`, part 2: the steps of one movie as child processes of the myxo executable
// (run, render, render --frame, analyze; output in OUT/<name>/produce.log), `jobs` movies at
// once on worker threads, and progress lines with an overall ETA from the main thread.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "myxo/output.hpp"
#include "myxo/produce.hpp"
#include "myxo/run_lock.hpp"
#include "myxo/scenario.hpp"
#include "myxo/units.hpp"
#include "produce_internal.hpp"

extern char** environ;

namespace myxo {
namespace {

namespace fs = std::filesystem;
using namespace produce_detail;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Runs argv with stdout and stderr appended to `log` (the command line first). Returns the exit
// code, 128 + signal when killed, 127 when it could not start.
int spawn_wait(const std::vector<std::string>& args, const fs::path& log) {
  {
    std::ofstream l(log, std::ios::app);
    l << "$";
    for (const auto& a : args) l << " " << a;
    l << "\n";
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_APPEND | O_CREAT, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return 127;
  int st = 0;
  while (waitpid(pid, &st, 0) < 0)
    if (errno != EINTR) return 127;
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
  return 127;
}

// The last non-empty line of the log: the child's one-line error.
std::string last_line(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '$') last = line;
  return last;
}

long size_of(const fs::path& p) {
  std::error_code ec;
  const auto n = fs::file_size(p, ec);
  return ec ? 0 : static_cast<long>(n);
}

struct Shared {
  std::mutex m;
  std::condition_variable cv;
  std::vector<ProduceRow>* rows = nullptr;
  std::vector<std::string> stage;  // per row: "" pending, "simulate", "render", ..., "done"
  std::vector<Clock::time_point> started;
  std::function<void(const std::string&)> line;
  int finished = 0;
  int alive = 0;  // worker threads still running
  bool stop = false;
};

// One movie, every step; fills `r`. Returns false when a step was interrupted by a signal.
bool produce_one(const ProduceOptions& o, ProduceRow& r, Shared& sh, size_t index) {
  const fs::path dir = fs::path(o.out_dir) / r.name;
  fs::create_directories(dir);
  const fs::path log = dir / "produce.log", traj = dir / "trajectory.h5";
  const auto set_stage = [&](const std::string& st) {
    std::lock_guard<std::mutex> g(sh.m);
    sh.stage[index] = st;
  };
  const auto fail = [&](const std::string& why) { r.status = "failed: " + why; };
  const std::string status = run_status(dir.string());
  const nlohmann::json before = read_summary(dir);
  const double before_min = units::to_min(before.value("timing", nlohmann::json::object()).value("simulated_s", 0.0));
  const fs::path movie = dir / "movie.mp4", poster = dir / "poster.png", analysis = dir / "analysis";
  const AnalysisChoice ac = analysis_choice(r.chapter, r.cells, r.duration_min);
  const bool simulate = status != "complete";
  if (status == "failed") {
    fail("unstable run in " + dir.string() + " (" + before.value("error", std::string("see summary.json")) +
         "); delete the folder to run it again");
    return true;
  }
  if (status == "complete" && std::abs(before_min - r.duration_min) > 1e-6 * std::max(1.0, r.duration_min)) {
    fail(dir.string() + " holds a complete run of " + output::number(before_min, 6) + " min, not " +
         output::number(r.duration_min, 6) + " min; delete it or give that --duration");
    return true;
  }
  const std::string exe = o.myxo_exe;
  const std::string scen = (fs::path(scenarios_dir()) / (r.name + ".toml")).string();
  if (simulate) {
    set_stage("simulate");
    std::vector<std::string> a = {exe, "run", scen, "--out", dir.string(), "--threads",
                                  std::to_string(threads_per_job(o))};
    for (const auto& s : o.sets) a.insert(a.end(), {"--set", s});
    if (o.duration_min > 0) a.insert(a.end(), {"--set", "output.duration=" + output::number(o.duration_min, 17)});
    if ((status == "running" || status == "interrupted") && fs::exists(traj)) a.push_back("--resume");
    const int rc = spawn_wait(a, log);
    if (rc == 130 || rc == 143) {
      r.status = "interrupted";
      return false;
    }
    if (rc != 0) {
      fail("run exit " + std::to_string(rc) + ": " + last_line(log));
      return true;
    }
  }
  const double last_min = r.duration_min;
  struct Step {
    std::string stage;
    fs::path target;
    std::vector<std::string> args;
  };
  const std::string part = (dir / "movie.part.mp4").string();
  const std::vector<Step> steps = {
      {"render", movie, {exe, "render", traj.string(), "--out", part}},
      {"poster", poster, {exe, "render", traj.string(), "--frame", output::number(last_min, 17), "--out", poster.string()}},
      {"analyze", analysis / ac.plot,  // the chapter's plot: an analysis from before that plot existed is redone
       {exe, "analyze", traj.string(), "--out", analysis.string(), "--skip", output::number(ac.skip_min, 17),
        "--orientation", ac.orientation}}};
  bool redone = simulate;
  for (const Step& s : steps) {
    if (!redone && fs::exists(s.target)) continue;
    set_stage(s.stage);
    const int rc = spawn_wait(s.args, log);
    if (rc == 130 || rc == 143) {
      r.status = "interrupted";
      return false;
    }
    if (rc != 0) {
      fail(s.stage + " exit " + std::to_string(rc) + ": " + last_line(log));
      return true;
    }
    if (s.stage == "render") fs::rename(part, movie);
    redone = redone || s.stage == "render";
  }
  r.status = redone ? "complete" : "skipped";
  return true;
}

void fill_from_disk(const ProduceOptions& o, ProduceRow& r) {
  const fs::path dir = fs::path(o.out_dir) / r.name;
  const nlohmann::json s = read_summary(dir);
  if (s.contains("timing")) {
    r.simulated_min = units::to_min(s["timing"].value("simulated_s", 0.0));
    r.sim_wall_s = s["timing"].value("wall_s", 0.0);
  }
  if (s.contains("counts")) {
    r.steps = s["counts"].value("accepted_steps", 0L);
    r.rejected = s["counts"].value("rejected_steps", 0L);
  }
  if (s.contains("parameters") && s["parameters"].contains("solver")) {
    r.integrator = s["parameters"]["solver"].value("integrator", r.integrator);
    r.atol_m = s["parameters"]["solver"].value("atol", r.atol_m);
  }
  r.trajectory_bytes = size_of(dir / "trajectory.h5");
  r.movie_bytes = size_of(dir / "movie.mp4");
  r.poster_bytes = size_of(dir / "poster.png");
}

}  // namespace

std::vector<ProduceRow> run_produce(const ProduceOptions& o, std::vector<ProduceRow> rows,
                                    std::function<void(const std::string&)> line) {
  Shared sh;
  sh.rows = &rows;
  sh.stage.assign(rows.size(), "");
  sh.started.assign(rows.size(), Clock::now());
  sh.line = line;
  const auto t0 = Clock::now();
  std::atomic<size_t> next{0};
  const size_t n = rows.size();
  auto worker = [&] {
    struct Leave {  // the main loop ends when the last worker has left
      Shared& sh;
      ~Leave() {
        std::lock_guard<std::mutex> g(sh.m);
        --sh.alive;
        sh.cv.notify_all();
      }
    } leave{sh};
    for (size_t i; (i = next++) < n;) {
      {
        std::lock_guard<std::mutex> g(sh.m);
        if (sh.stop) return;
        sh.started[i] = Clock::now();
        line("[" + std::to_string(i + 1) + "/" + std::to_string(n) + "] " + rows[i].name + ": start (estimate " +
             human_duration(rows[i].estimate_s) + ")");
      }
      ProduceRow r = rows[i];
      bool go_on = true;
      try {
        if (r.status == "pending") go_on = produce_one(o, r, sh, i);  // else failed in the plan
      } catch (const std::exception& e) {
        r.status = std::string("failed: ") + e.what();
      }
      r.wall_s = since(sh.started[i]);
      fill_from_disk(o, r);
      std::lock_guard<std::mutex> g(sh.m);
      rows[i] = r;
      sh.stage[i] = "done";
      ++sh.finished;
      if (!go_on) sh.stop = true;
      try {
        merge_produce_table(o.out_dir, {r});
      } catch (const std::exception& e) {
        line(std::string("produce: table not written: ") + e.what());
      }
      line("[" + std::to_string(sh.finished) + "/" + std::to_string(n) + " done] " + r.name + ": " + r.status + " (" +
           human_duration(r.wall_s) + " wall, " + output::number(r.simulated_min, 4) + " simulated min)");
      sh.cv.notify_all();
    }
  };
  const int jobs = std::max(1, std::min<int>(o.jobs, static_cast<int>(n)));
  std::vector<std::thread> pool;
  sh.alive = jobs;
  for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
  std::unique_lock<std::mutex> lk(sh.m);
  while (sh.alive > 0) {
    if (o.stop && o.stop()) sh.stop = true;
    sh.cv.wait_for(lk, std::chrono::duration<double>(sh.stop ? 0.2 : o.report_every_s));
    if (o.stop && o.stop()) sh.stop = true;
    double left = 0;
    std::string running;
    for (size_t i = 0; i < n; ++i) {
      if (sh.stage[i] == "done") continue;
      if (sh.stage[i].empty()) {
        left += rows[i].estimate_s;
        continue;
      }
      const nlohmann::json s = read_summary(fs::path(o.out_dir) / rows[i].name);
      const double sim = units::to_min(s.value("timing", nlohmann::json::object()).value("simulated_s", 0.0));
      const double frac = sh.stage[i] == "simulate" ? std::clamp(sim / std::max(1e-12, rows[i].duration_min), 0.0, 1.0) : 0.95;
      left += std::max(0.0, rows[i].estimate_s * (1 - frac));
      running += "\n  " + rows[i].name + ": " + sh.stage[i] + " " + output::number(sim, 4) + "/" +
                 output::number(rows[i].duration_min, 4) + " simulated min, " + human_duration(since(sh.started[i])) +
                 " wall";
    }
    if (!running.empty() && sh.alive > 0)
      line("progress after " + human_duration(since(t0)) + ", overall ETA " + human_duration(left / jobs) + ":" + running);
  }
  lk.unlock();
  for (auto& t : pool) t.join();
  return rows;
}

}  // namespace myxo
