// Slurm job arrays for sweeps: the resource rule, the sbatch script and its submission
// (myxo/sweep_slurm.hpp; decisions in docs/MODEL.md D60-D62).
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "myxo/output.hpp"
#include "myxo/sweep_slurm.hpp"
#include "myxo/units.hpp"
#include "sweep_internal.hpp"

namespace myxo {

namespace fs = std::filesystem;
using namespace sweep_detail;

namespace {

std::string sh(const std::string& s) { return shell_word(s); }

std::string absolute(const std::string& p) { return fs::absolute(fs::path(p)).lexically_normal().string(); }

}  // namespace

std::string shell_word(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

SlurmResources slurm_resources(const Scenario& s) {
  const double particles = static_cast<double>(s.init.cells) * s.model.cell.N;
  const double frames = std::floor(s.output.duration / s.output.frame_interval + 1e-9) + 1;
  const double minutes = units::to_min(s.output.duration);
  SlurmResources r;
  r.cpus = std::max(1, s.threads);
  const double mem = 256 + std::ceil(particles * (4096 + 64 * frames) / (1024.0 * 1024.0));
  r.mem_mb = static_cast<long>(std::ceil(mem / 64) * 64);
  const double t = std::max(600.0, 3 * 5e-3 * particles * minutes / r.cpus);
  r.time_s = static_cast<long>(std::ceil(t / 60) * 60);
  return r;
}

std::string slurm_time_text(long seconds) {
  char b[64];
  std::snprintf(b, sizeof b, "%ld-%02ld:%02ld:%02ld", seconds / 86400, seconds / 3600 % 24, seconds / 60 % 60,
                seconds % 60);
  return b;
}

void check_slurm_time(const std::string& t) {
  static const std::regex forms(R"(\d+|\d+:\d+|\d+:\d+:\d+|\d+-\d+|\d+-\d+:\d+|\d+-\d+:\d+:\d+)");
  if (!std::regex_match(t, forms) || t.size() > 20)
    throw std::invalid_argument("--time: '" + t +
                                "' is not a Slurm time limit; allowed: M, M:S, H:M:S, D-H, D-H:M or D-H:M:S");
}

void write_sbatch(const std::string& path, const std::string& job_name, const std::string& comment, size_t tasks,
                  const SlurmResources& r, const std::string& log_dir, const std::string& body, const SlurmOptions& o) {
  if ((log_dir + job_name).find('"') != std::string::npos)
    throw std::invalid_argument("--slurm: '" + log_dir + "' or the job name '" + job_name +
                                "' holds a double quote, which #SBATCH lines cannot carry");
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << comment << "#SBATCH --job-name=\"" << job_name << "\"\n"
    << "#SBATCH --array=0-" << (tasks - 1) << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=" << r.cpus << "\n"
    << "#SBATCH --mem=" << r.mem_mb << "M\n"
    << "#SBATCH --time=" << (o.time.empty() ? slurm_time_text(r.time_s) : o.time) << "\n";
  if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
  s << "#SBATCH --requeue\n"
    << "#SBATCH --open-mode=append\n"
    << "#SBATCH --output=\"" << log_dir << "/task-%a.log\"\n"  // quoted: sbatch reads a path with spaces
    << "set -eu\n"
    << "export OMP_NUM_THREADS=" << r.cpus << "\n";
  if (!o.scenarios.empty()) s << "export MYXO_SCENARIOS=" << sh(absolute(o.scenarios)) << "\n";
  s << body;
  output::write_file_atomic(path, s.str());
  fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
}

void check_slurm_options(const SlurmOptions& o) {
  if (!o.time.empty()) check_slurm_time(o.time);
  static const std::regex name(R"([A-Za-z0-9_.,-]{1,64})");
  if (!o.partition.empty() && !std::regex_match(o.partition, name))
    throw std::invalid_argument("--partition: '" + o.partition +
                                "' is not a partition name; allowed: 1-64 of A-Z a-z 0-9 _ . , -");
  if (o.myxo.empty()) throw std::invalid_argument("--slurm: no myxo executable");
}

SlurmScript write_slurm_script(const SweepSpec& spec, const std::string& out_dir, const SlurmOptions& o) {
  check_slurm_options(o);
  if (o.spec_path.empty()) throw std::invalid_argument("sweep: --slurm: no spec path");
  const std::vector<Job> jobs = checked_jobs(spec, out_dir);
  SlurmScript sc;
  sc.tasks = jobs.size();
  for (const Job& j : jobs) {  // one request for the array: the largest run's
    const SlurmResources r = slurm_resources(run_scenario_of(spec, j.values, j.row.seed));
    sc.resources.cpus = std::max(sc.resources.cpus, r.cpus);
    sc.resources.mem_mb = std::max(sc.resources.mem_mb, r.mem_mb);
    sc.resources.time_s = std::max(sc.resources.time_s, r.time_s);
  }
  const std::string out = absolute(out_dir), logs = (fs::path(out) / "slurm").string();
  fs::create_directories(logs);  // Slurm does not create the folder of --output
  sc.path = (fs::path(out) / "sweep.sbatch").string();
  std::string comment =
      "# Written by `myxo sweep --slurm` for " + absolute(o.spec_path) + ": one array task per run,\n"
      "# in table order. Task i runs run i with the local runner's own code (`myxo sweep SPEC --task i`):\n"
      "# the same scenario, seed and threads, so the same trajectory bit for bit; a requeued task\n"
      "# resumes from the run's last checkpoint. Collect with `myxo sweep SPEC --out OUT --collect`.\n"
      "# Resources (docs/MODEL.md D61): the largest run's; P = cells x particles, F = frames, D = min:\n"
      "#   mem = 256 MiB + P * (4 KiB + 64 B * F); time = max(10 min, 3 * 5 ms * P * D / cpus)\n"
      "# Tasks:\n";
  for (size_t i = 0; i < jobs.size(); ++i)
    comment += "#   " + std::to_string(i) + ": " + fs::path(jobs[i].row.dir).filename().string() + "\n";
  const std::string body = "exec " + sh(o.myxo) + " sweep " + sh(absolute(o.spec_path)) + " --out " + sh(out) +
                           " --task \"$SLURM_ARRAY_TASK_ID\"\n";
  write_sbatch(sc.path, "myxo-sweep-" + fs::path(o.spec_path).stem().string(), comment, jobs.size(), sc.resources,
               logs, body, o);
  sc.command = "sbatch " + sh(sc.path);
  return sc;
}

std::string submit_slurm_script(const SlurmScript& script, const std::string& out_dir) {
  const std::string cmd = "sbatch --parsable " + sh(script.path) + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) throw std::runtime_error("--submit: cannot start sbatch");
  std::string text;
  char b[512];
  while (std::fgets(b, sizeof b, p)) text += b;
  const int st = ::pclose(p);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  const std::string last = text.substr(text.find_last_of('\n') == std::string::npos ? 0 : text.find_last_of('\n') + 1);
  std::replace(text.begin(), text.end(), '\n', ' ');  // for the message; warnings may come before the id
  const bool ok = st != -1 && WIFEXITED(st) && WEXITSTATUS(st) == 0;
  if (!ok && WIFEXITED(st) && WEXITSTATUS(st) == 127)
    throw std::runtime_error("--submit: sbatch not found on PATH (Debian: slurm-client); submit " + script.path +
                             " on the cluster's login node");
  static const std::regex id(R"((\d+)(;.*)?)");
  std::smatch m;
  if (!ok || !std::regex_match(last, m, id))
    throw std::runtime_error("--submit: sbatch failed: " + (text.empty() ? std::string("no output") : text));
  std::ofstream(fs::path(out_dir) / "slurm" / "jobs.txt", std::ios::app) << m[1].str() << "\n";
  return m[1].str();
}

}  // namespace myxo
