#pragma once
// The pipeline from a scenario to outputs: scenario -> model parameters and an
// initial population -> simulation -> frames at fixed simulated times, handed
// to sinks (trajectory file, movie, analysis). Nothing here draws or encodes.
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include "myxo/frame.hpp"
#include "myxo/scenario.hpp"
#include "myxo/simulation.hpp"

namespace myxo {

// The scenario's initial configuration. Throws std::runtime_error naming the file for file inits.
Population initial_population(const Scenario& s, const ModelParams& m);

// Which optional fields the sinks need in every frame.
struct FrameNeeds {
  bool velocity = false;
  bool segment_energy = false;
  bool cluster = false;  // tracked cluster ids (analysis), filled in before on_frame
};

struct RunOptions {
  std::string trajectory;  // H5MD path to write ("" for none)
  std::string summary;     // summary.json path ("" for none)
  std::string scenario_copy;  // scenario.toml path ("" for none): resolved_toml, written once a resume is accepted
  bool resume = false;     // continue the trajectory from its last checkpoint
  FrameNeeds needs;
  // Called after each frame with (frame, progress in [0,1]); may throw to abort.
  std::function<void(const Frame&, const Simulation&)> on_frame;
  // Asked before every integrator step and after each frame (after on_frame): true stops the run
  // cleanly at once, the summary says "interrupted" and RunResult::interrupted is set. The
  // partial interval since the last frame is dropped: the trajectory ends with that frame and its
  // checkpoint, and a resume continues bit for bit. Without it, stop_requested() is asked the
  // same way, and a stop throws RunInterrupted (a caller that does not expect a partial run
  // cannot mistake it for a finished one).
  std::function<bool()> stop;
};

// A process-wide request to stop every run at its next step: what a SIGINT/SIGTERM handler sets
// (async-signal-safe: a lock-free atomic). The first signal number is kept.
void request_stop(int signal);
int stop_requested();  // the signal number, 0 when none

// run_scenario stopped by stop_requested() without RunOptions::stop.
class RunInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RunResult {
  RunStats stats;
  int frames = 0;
  double simulated = 0;  // s, simulated time reached (of the whole run, also after a resume)
  double started = 0;    // s, simulated time this invocation started from (the checkpoint's on resume, else 0)
  bool resumed = false;
  bool interrupted = false;  // RunOptions::stop said stop before the last frame
  std::string advice;  // the integrator's note on its choice (e.g. stiffness detected)
};

// Runs the scenario to output.duration, emitting a frame at t = 0 and every
// output.frame_interval. Writes the trajectory (flushed after every frame, with
// a checkpoint so an interrupted run can resume) and the summary ("running" after
// every frame, "complete" at the end, "interrupted" when RunOptions::stop stopped it). A resume
// of a trajectory without a checkpoint or of another scenario throws ScenarioError before
// anything is written. A run that becomes unstable closes the
// trajectory (every finished frame readable), writes the summary with status
// "failed" and the message under "error", and rethrows the IntegrationError. A write that fails
// (trajectory or summary, e.g. a full disk) closes the trajectory (every flushed frame readable,
// resumable), writes the summary with status "error" if the disk allows, and throws
// std::runtime_error: one line naming the file, and saying whether summary.json was written.
RunResult run_scenario(const Scenario& s, const RunOptions& opt);

// JSON text of the run summary: scenario, SI parameters, counts, timings; "error" when not empty.
// timing.wall_s and wall_s_per_simulated_min are this invocation's (wall_s over simulated_s - started_at_s).
std::string summary_json(const Scenario& s, const ModelParams& m, const RunResult& r,
                         const std::vector<std::string>& force_terms, const std::string& status,
                         const std::string& error = "");

}  // namespace myxo
