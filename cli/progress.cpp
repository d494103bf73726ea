#include "progress.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>

#include "myxo/units.hpp"

namespace myxo::cli {

namespace {
std::atomic<int> g_signal{0};  // the first signal received, 0 for none
void on_signal(int sig) {
  int none = 0;
  g_signal.compare_exchange_strong(none, sig);
}
}  // namespace

bool interrupted() { return g_signal != 0; }

int interrupt_exit_code() { return 128 + (g_signal != 0 ? g_signal.load() : SIGINT); }

void install_interrupt_handler() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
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
