#include "myxo/run_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace myxo {

RunLock::RunLock(const std::string& folder) {
  namespace fs = std::filesystem;
  fs::create_directories(folder);
  const std::string path = (fs::path(folder) / ".myxo.lock").string();
  // O_CLOEXEC: a child (gnuplot, an encoder) must not inherit the lock and outlive us with it.
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(path + ": cannot create the lock file: " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK)
      throw RunLocked(folder + ": another myxo run holds this folder (" + path +
                      "); wait for it, stop it, or use another --out");
    throw std::runtime_error(path + ": cannot lock: " + std::strerror(err));
  }
}

RunLock::RunLock(RunLock&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }

RunLock::~RunLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the only descriptor releases the flock
}

std::string run_status(const std::string& folder) {
  std::ifstream in(std::filesystem::path(folder) / "summary.json", std::ios::binary);
  if (!in) return "";
  std::ostringstream b;
  b << in.rdbuf();
  try {
    const nlohmann::json j = nlohmann::json::parse(b.str());
    return j.is_object() ? j.value("status", "") : "";
  } catch (const std::exception&) {
    return "";
  }
}

}  // namespace myxo
