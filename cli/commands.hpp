#pragma once
#include <stdexcept>
#include <string>
#include <vector>

#include "myxo/precision.hpp"

namespace myxo::cli {

// Thrown from a progress callback to stop a long command on SIGINT/SIGTERM.
struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

struct ScenarioArgs {
  std::string scenario = "demo";
  std::vector<std::string> sets;
  int threads = -1;  // -1: as the scenario says
};

struct RenderArgs {
  std::string colouring;  // "" : the scenario's
  std::string view;  // "": the scenario's output.view
  int samples = 1;
  bool no_furniture = false;
};

int cmd_run(const ScenarioArgs& a, const std::string& out_dir, bool resume, bool overwrite, bool no_velocity);
int cmd_movie(const ScenarioArgs& a, const RenderArgs& r, const std::string& out, const std::string& trajectory);
int cmd_render(const std::string& trajectory, const RenderArgs& r, const std::string& out, double fps,
               double still_time_min);
int cmd_calibrate(double k_a, int particles, double length_um, double width_um, double k_linear);
int cmd_analyze(const std::string& trajectory, const std::string& out_dir, double skip_min,
                const std::string& orientation, bool plots);
struct SweepArgs {
  std::string spec, out = "sweep";  // spec file or shipped sweep name (scenarios/sweeps/NAME.toml)
  bool slurm = false, submit = false, collect = false;
  std::string partition, time;      // --slurm
  int task = -1;                    // >= 0: run only this run (a Slurm array task)
};
int cmd_sweep(const SweepArgs& a);

struct PrecisionArgs : PrecisionOptions {  // the options as myxo_tools takes them (threads: ScenarioArgs')
  bool plot = true;
  std::string replot;  // a finished --out directory: plot it again, run nothing
};
int cmd_precision(const ScenarioArgs& a, const PrecisionArgs& p, const std::string& out_dir);
int cmd_list();

}  // namespace myxo::cli
