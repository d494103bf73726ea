#pragma once
// The running executable's absolute path (Linux: /proc/self/exe), or "" if it cannot be read:
// what a myxo process runs its own steps as (produce, sweep --slurm) and where the renderer
// looks for its encoder module.
#include <filesystem>
#include <string>
#include <system_error>

namespace myxo {

inline std::string executable_path() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.string();
}

}  // namespace myxo
