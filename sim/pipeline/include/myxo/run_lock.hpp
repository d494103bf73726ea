#pragma once
// One run per output folder: an exclusive flock(2) on <folder>/.myxo.lock, taken before anything
// is written in the folder and held while the RunLock lives. The kernel releases it when the
// process ends however it ends (a killed run's folder can be resumed at once); the file itself
// stays and means nothing. `myxo run`, `myxo movie --trajectory` and the sweep (its folder and
// each run's) take it.
#include <stdexcept>
#include <string>

namespace myxo {

// Another process (or another RunLock in this one) holds the folder. Bad usage: exit code 2.
class RunLocked : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

class RunLock {
 public:
  // Creates the folder if needed and locks it without waiting. Throws RunLocked
  // "<folder>: another myxo run holds this folder (<folder>/.myxo.lock); ..." when it is held,
  // std::runtime_error when the lock file cannot be made.
  explicit RunLock(const std::string& folder);
  ~RunLock();
  RunLock(RunLock&& o) noexcept;
  RunLock& operator=(RunLock&&) = delete;
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

 private:
  int fd_ = -1;
};

// summary.json's "status" in `folder` ("" when there is none or it does not parse).
std::string run_status(const std::string& folder);

}  // namespace myxo
