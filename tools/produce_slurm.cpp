// `myxo produce --slurm`: a Slurm job array of one `myxo produce NAME` per movie
// (myxo/sweep_slurm.hpp; docs/MODEL.md D63).
#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "myxo/output.hpp"
#include "myxo/produce.hpp"
#include "myxo/sweep_slurm.hpp"
#include "produce_internal.hpp"

namespace myxo {

namespace fs = std::filesystem;

SlurmScript write_produce_slurm_script(const ProduceOptions& p, const SlurmOptions& o) {
  check_slurm_options(o);
  const std::vector<std::string> names = select_scenarios(p.patterns);
  const int threads = p.threads > 0 ? p.threads : 1;
  SlurmScript sc;
  sc.tasks = names.size();
  sc.resources.cpus = threads;
  std::string comment =
      "# Written by `myxo produce --slurm`: one array task per movie. Task i runs `myxo produce NAME_i`\n"
      "# (one movie: run, render, poster, analysis, as a local produce does; a requeued task resumes\n"
      "# the run with `myxo run --resume` and skips the finished steps). Every task adds its row to\n"
      "# OUT/produce.{csv,md,json}; `myxo gallery OUT` once all are done.\n"
      "# Resources (docs/MODEL.md D61, D63): the largest movie's run rule with cpus = --threads\n"
      "# (default 1), plus 256 MiB for the renderer.\n"
      "# Tasks:\n";
  std::string list;
  for (size_t i = 0; i < names.size(); ++i) {
    Scenario s = produce_detail::scenario_for(names[i], p);  // a bad --set fails here, not in the queue
    s.threads = threads;
    const SlurmResources r = slurm_resources(s);
    sc.resources.mem_mb = std::max(sc.resources.mem_mb, r.mem_mb + 256);
    sc.resources.time_s = std::max(sc.resources.time_s, r.time_s);
    comment += "#   " + std::to_string(i) + ": " + names[i] + "\n";
    list += (i ? " " : "") + shell_word(names[i]);
  }
  const std::string out = fs::absolute(p.out_dir).lexically_normal().string(), logs = out + "/slurm";
  fs::create_directories(logs);
  sc.path = out + "/produce.sbatch";
  std::string body = "names=(" + list + ")\nexec " + shell_word(o.myxo) + " produce \"${names[$SLURM_ARRAY_TASK_ID]}\" --out " +
                     shell_word(out) + " --jobs 1 --calibrate 0 --threads " + std::to_string(threads);
  for (const std::string& s : p.sets) body += " --set " + shell_word(s);
  if (p.duration_min > 0) body += " --duration " + output::number(p.duration_min, 17);
  write_sbatch(sc.path, "myxo-produce", comment, names.size(), sc.resources, logs, body + "\n", o);
  sc.command = "sbatch " + shell_word(sc.path);
  return sc;
}

}  // namespace myxo
