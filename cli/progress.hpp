#pragma once
// A one-line progress bar on a terminal (stderr); silent when stderr is not a terminal.
#include <chrono>
#include <string>

namespace myxo::cli {

class Progress {
 public:
  Progress(double t_end_s, std::string label);
  void update(double t_s);  // throttled to a few redraws per second
  void finish();

 private:
  double t_end_;
  std::string label_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_;
};

// Set by SIGINT/SIGTERM (myxo::stop_requested); runs stop at their next step, long loops check it.
// A second signal ends the process at once (the handler resets itself).
bool interrupted();
void install_interrupt_handler();
// The exit code after the signal: 128 + its number (130 for SIGINT, 143 for SIGTERM).
int interrupt_exit_code();

}  // namespace myxo::cli
