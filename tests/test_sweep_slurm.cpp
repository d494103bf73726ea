// Sweeps on Slurm without Slurm: the resource rule, the job-array script, one array task per run
// giving the local runner's trajectories bit for bit, and collect's states (tests/slurm_test.sh
// runs the same through a real Slurm).
#include <doctest/doctest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "myxo/h5md.hpp"
#include "myxo/produce.hpp"
#include "myxo/scenario.hpp"
#include "myxo/sweep.hpp"
#include "myxo/sweep_slurm.hpp"

#include "support/test_support.hpp"

using namespace myxo;
namespace fs = std::filesystem;

namespace {

// test::Scratch named after this file and a tag.
struct Scratch : test::Scratch {
  explicit Scratch(const std::string& tag) : test::Scratch("myxo_test_slurm_" + tag + "_") {}
};

std::string text_of(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream b;
  b << in.rdbuf();
  return b.str();
}

// FNV-1a over every frame's time, positions, velocities and engine directions.
uint64_t trajectory_hash(const fs::path& file) {
  uint64_t h = 1469598103934665603ull;
  auto add = [&](const void* p, size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  const TrajectoryReader r(file.string());
  for (int i = 0; i < r.frames(); ++i) {
    const Frame f = r.read(i);
    add(&f.time, sizeof f.time);
    add(f.position.data(), f.position.size() * sizeof(double));
    add(f.velocity.data(), f.velocity.size() * sizeof(double));
    add(f.direction.data(), f.direction.size());
  }
  return h;
}

SweepSpec tiny() {  // 4 runs, 20 cells that collide within 0.5 min: the seeds and B matter
  SweepSpec s;
  s.scenario = "demo";
  s.sets = {"output.duration=0.5", "output.frame_interval=0.1", "init.cells=20"};
  s.axes = {{"cell.bending", {"1.2e-23", "6.1e-22"}}};
  s.seeds = {1, 2};
  s.parallel = 2;
  return s;
}

}  // namespace

TEST_CASE("resource rule: memory from particles and frames, time from particles and duration") {
  Scenario s = load_scenario("movie-2.6");  // 500 cells x 10 particles
  apply_overrides(s, {"output.duration=240", "output.frame_interval=0.5"});
  s.threads = 1;
  const SlurmResources r = slurm_resources(s);
  CHECK(r.cpus == 1);
  // 256 + ceil(5000 * (4096 + 64 * 481) / 2^20) = 256 + 167 = 423 -> 448 MiB
  CHECK(r.mem_mb == 448);
  CHECK(r.time_s == 18000);  // 3 * 5 ms * 5000 * 240 min
  CHECK(slurm_time_text(r.time_s) == "0-05:00:00");
  apply_overrides(s, {"init.cells=5", "output.duration=1"});
  s.threads = 4;
  const SlurmResources t = slurm_resources(s);
  CHECK(t.time_s == 600);  // the 10 min floor
  CHECK(t.mem_mb == 320);  // 256 + 1 -> a multiple of 64
  CHECK(t.cpus == 4);
  CHECK(slurm_time_text(90061) == "1-01:01:01");
}

TEST_CASE("--time accepts Slurm's forms only") {
  for (const char* ok : {"30", "30:00", "2:00:00", "1-0", "1-12:30", "2-00:00:00"}) CHECK_NOTHROW(check_slurm_time(ok));
  for (const char* bad : {"", "1h", "-1", "1:2:3:4", "a-1", "1-", "1.5"}) {
    CAPTURE(bad);
    CHECK_THROWS_AS(check_slurm_time(bad), std::invalid_argument);
  }
}

TEST_CASE("the job-array script: one task per run in table order, the task command, the requests") {
  Scratch d("script");
  const std::string out = (d.dir / "out").string();
  SlurmOptions o;
  o.myxo = "/opt/my xo/myxo";  // a space: quoted for the shell
  o.spec_path = (d.dir / "spec.toml").string();
  o.partition = "short";
  const SlurmScript sc = write_slurm_script(tiny(), out, o);
  CHECK(sc.tasks == 4);
  CHECK(sc.path == (fs::absolute(out) / "sweep.sbatch").lexically_normal().string());
  CHECK(fs::is_directory(fs::path(out) / "slurm"));
  const std::string t = text_of(sc.path);
  CHECK(t.rfind("#!/bin/bash\n", 0) == 0);
  CHECK(t.find("#SBATCH --array=0-3\n") != std::string::npos);
  CHECK(t.find("#SBATCH --cpus-per-task=1\n") != std::string::npos);
  CHECK(t.find("#SBATCH --mem=320M\n") != std::string::npos);
  CHECK(t.find("#SBATCH --time=0-00:10:00\n") != std::string::npos);
  CHECK(t.find("#SBATCH --partition=short\n") != std::string::npos);
  CHECK(t.find("#SBATCH --requeue\n") != std::string::npos);
  CHECK(t.find("#   0: cell.bending=1.2e-23_seed=1\n#   1: cell.bending=1.2e-23_seed=2\n#   2: cell.bending=6.1e-22_seed=1\n") !=
        std::string::npos);
  CHECK(t.find("exec '/opt/my xo/myxo' sweep '" + o.spec_path + "' --out '" + fs::absolute(out).string() +
               "' --task \"$SLURM_ARRAY_TASK_ID\"\n") != std::string::npos);
  CHECK(sc.command == "sbatch '" + sc.path + "'");

  o.time = "1-12:00";
  o.partition.clear();
  const std::string t2 = text_of(write_slurm_script(tiny(), out, o).path);
  CHECK(t2.find("#SBATCH --time=1-12:00\n") != std::string::npos);
  CHECK(t2.find("--partition") == std::string::npos);
  o.time = "12 h";
  CHECK_THROWS_AS(write_slurm_script(tiny(), out, o), std::invalid_argument);
  o.time.clear();
  o.partition = "a b";
  CHECK_THROWS_AS(write_slurm_script(tiny(), out, o), std::invalid_argument);
}

TEST_CASE("array tasks give the local runner's trajectories and table; collect names unfinished runs") {
  Scratch d("runners");
  const std::string local = (d.dir / "local").string(), array = (d.dir / "array").string();
  const SweepSpec spec = tiny();
  const std::vector<SweepRow> a = run_sweep(spec, local);

  std::vector<SweepRow> c = collect_sweep(spec, array);  // nothing ran yet
  REQUIRE(c.size() == 4);
  for (const SweepRow& r : c) {
    CHECK(r.status == "not started");
    CHECK(!sweep_row_finished(r));
    CHECK(std::isnan(r.final_alignment));
  }
  for (size_t i = 4; i-- > 0;) {  // the tasks in another order than the local runner's
    const SweepRow r = run_sweep_task(spec, array, i);
    CHECK(r.status == "complete");
  }
  CHECK_THROWS_AS(run_sweep_task(spec, array, 4), std::invalid_argument);
  c = collect_sweep(spec, array);
  REQUIRE(c.size() == a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    CAPTURE(a[i].dir);
    CHECK(c[i].status == "complete");
    CHECK(c[i].skipped);
    CHECK(sweep_row_finished(c[i]));
    const fs::path name = fs::path(a[i].dir).filename();
    CHECK(fs::path(c[i].dir).filename() == name);
    CHECK(trajectory_hash(fs::path(local) / name / "trajectory.h5") ==
          trajectory_hash(fs::path(array) / name / "trajectory.h5"));
    CHECK(c[i].final_alignment == a[i].final_alignment);  // bit for bit, not approximately
    CHECK(c[i].mean_alignment == a[i].mean_alignment);
    CHECK(c[i].mean_speed_over_vb == a[i].mean_speed_over_vb);
    CHECK(c[i].mean_max_cluster_size == a[i].mean_max_cluster_size);
  }
  // The hash sees the physics: the two seeds and the two stiffnesses give other trajectories.
  CHECK(trajectory_hash(fs::path(array) / fs::path(a[0].dir).filename() / "trajectory.h5") !=
        trajectory_hash(fs::path(array) / fs::path(a[1].dir).filename() / "trajectory.h5"));
  CHECK(trajectory_hash(fs::path(array) / fs::path(a[0].dir).filename() / "trajectory.h5") !=
        trajectory_hash(fs::path(array) / fs::path(a[2].dir).filename() / "trajectory.h5"));
  CHECK(fs::exists(fs::path(array) / "table.csv"));

  // A run without its analysis, and one never started, are listed as not finished.
  fs::remove_all(fs::path(c[1].dir) / "analysis");
  fs::remove_all(c[3].dir);
  c = collect_sweep(spec, array);
  CHECK(c[0].status == "complete");
  CHECK(c[1].status == "not analysed");
  CHECK(c[3].status == "not started");
  CHECK(!sweep_row_finished(c[1]));
  const std::string table = text_of(fs::path(array) / "table.csv");
  CHECK(table.find(",nan,nan,nan,nan,nan,false,not analysed\n") != std::string::npos);
  // The task of that run finishes it: the analysis again, the run from scratch.
  CHECK(run_sweep_task(spec, array, 1).status == "complete");
  CHECK(run_sweep_task(spec, array, 3).status == "complete");
  c = collect_sweep(spec, array);
  for (const SweepRow& r : c) CHECK(r.status == "complete");
  CHECK(trajectory_hash(fs::path(c[3].dir) / "trajectory.h5") ==
        trajectory_hash(fs::path(local) / fs::path(c[3].dir).filename() / "trajectory.h5"));
}

TEST_CASE("produce --slurm: one array task per movie, each a one-movie `myxo produce` with the same options") {
  Scratch d("produce");
  ProduceOptions p;
  p.patterns = {"movie-2.[12]"};
  p.out_dir = (d.dir / "movies").string();
  p.duration_min = 0.5;
  p.sets = {"cell.speed=3"};
  p.threads = 2;
  SlurmOptions o;
  o.myxo = "/usr/local/bin/myxo";
  const SlurmScript sc = write_produce_slurm_script(p, o);
  CHECK(sc.tasks == 2);
  CHECK(sc.resources.cpus == 2);
  CHECK(sc.resources.mem_mb == 320 + 256);  // one cell's run rule, plus the renderer
  CHECK(sc.resources.time_s == 600);
  const std::string t = text_of(sc.path);
  CHECK(t.find("#SBATCH --array=0-1\n") != std::string::npos);
  CHECK(t.find("#SBATCH --cpus-per-task=2\n") != std::string::npos);
  CHECK(t.find("#SBATCH --mem=576M\n") != std::string::npos);
  CHECK(t.find("names=('movie-2.1' 'movie-2.2')\n") != std::string::npos);
  CHECK(t.find("exec '/usr/local/bin/myxo' produce \"${names[$SLURM_ARRAY_TASK_ID]}\" --out '" +
               fs::absolute(p.out_dir).string() + "' --jobs 1 --calibrate 0 --threads 2 --set 'cell.speed=3' --duration 0.5\n") !=
        std::string::npos);
  p.sets = {"cell.sped=3"};  // a bad --set fails before anything is queued
  CHECK_THROWS_AS(write_produce_slurm_script(p, o), ScenarioError);
  p.sets.clear();
  p.patterns = {"no-such-movie"};
  CHECK_THROWS_AS(write_produce_slurm_script(p, o), std::invalid_argument);
}

TEST_CASE("--submit: the job id from sbatch --parsable's last line; sbatch's refusal is the error") {
  Scratch d("submit");
  const std::string out = (d.dir / "out").string();
  SlurmOptions o;
  o.myxo = "/usr/local/bin/myxo";
  o.spec_path = (d.dir / "spec.toml").string();
  const SlurmScript sc = write_slurm_script(tiny(), out, o);
  const fs::path bin = d.dir / "bin";
  fs::create_directories(bin);
  auto fake = [&](const std::string& body) {  // a stand-in sbatch first on PATH
    std::ofstream(bin / "sbatch") << "#!/bin/sh\n" << body << "\n";
    fs::permissions(bin / "sbatch", fs::perms::owner_all);
  };
  const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "/usr/bin:/bin";
  ::setenv("PATH", (bin.string() + ":" + path).c_str(), 1);
  fake("[ \"$1\" = --parsable ] && [ \"$2\" = '" + sc.path + "' ] || exit 3\necho 'sbatch: warning: no partition'\necho '4242;cluster'");
  CHECK(submit_slurm_script(sc, out) == "4242");
  fake("echo 17");
  CHECK(submit_slurm_script(sc, out) == "17");
  CHECK(text_of(fs::path(out) / "slurm" / "jobs.txt") == "4242\n17\n");
  fake("echo 'sbatch: error: Batch job submission failed: Invalid partition name specified' >&2; exit 1");
  CHECK_THROWS_WITH_AS(submit_slurm_script(sc, out),
                       "--submit: sbatch failed: sbatch: error: Batch job submission failed: Invalid partition name specified",
                       std::runtime_error);
  fs::remove(bin / "sbatch");
  ::setenv("PATH", bin.string().c_str(), 1);
  CHECK_THROWS_WITH_AS(submit_slurm_script(sc, out), doctest::Contains("sbatch not found on PATH"), std::runtime_error);
  ::setenv("PATH", path.c_str(), 1);
}
