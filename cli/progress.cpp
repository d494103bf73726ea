#include "progress.hpp"

#include <unistd.h>

#include <csignal>
#include <cstdio>

#include "myxo/pipeline.hpp"
#include "myxo/units.hpp"

namespace myxo::cli {

namespace {
// The first SIGINT/SIGTERM asks every run to stop at its next step (myxo::request_stop, a
// lock-free atomic); the handler then resets itself, so that a second one ends the process at once.
void on_signal(int sig) { request_stop(sig); }
}  // namespace

bool interrupted() { return stop_requested() != 0; }

int interrupt_exit_code() {
  const int sig = stop_requested();
  return 128 + (sig > 0 ? sig : SIGINT);
}

void install_interrupt_handler() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART | SA_RESETHAND;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

Progress::Progress(double t_end_s, std::string label)
    : t_end_(t_end_s), label_(std::move(label)), tty_(isatty(STDERR_FILENO) == 1) {
  start_ = last_ = std::chrono::steady_clock::now();
}

void Progress::update(double t) {
  if (!tty_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(200)) return;
  last_ = now;
  const double wall = std::chrono::duration<double>(now - start_).count();
  const double frac = t_end_ > 0 ? t / t_end_ : 1.0;
  const double rate = wall > 0 ? units::to_min(t) / wall : 0.0;  // simulated min per wall s
  const double eta = rate > 0 ? units::to_min(t_end_ - t) / rate : 0.0;
  constexpr int width = 30;
  const int filled = static_cast<int>(frac * width + 0.5);
  std::string bar(filled, '#');
  bar.resize(width, ' ');
  std::fprintf(stderr, "\r%s [%s] %6.1f/%.1f min  %.2f sim-min/s  ETA %d:%02d ", label_.c_str(), bar.c_str(),
               units::to_min(t), units::to_min(t_end_), rate, static_cast<int>(eta) / 60, static_cast<int>(eta) % 60);
  std::fflush(stderr);
}

void Progress::finish() {
  if (tty_) std::fprintf(stderr, "\n");
}

}  // namespace myxo::cli
