#pragma once
// Input files (scenarios, CSV initial configurations) are regular files of bounded size: a
// directory, a FIFO (blocks forever), /dev/zero or /dev/urandom (endless) is refused before it
// is opened. Header-only: the scenario and io libraries both use it, each with its own error type.
#include <sys/stat.h>

#include <cstdint>
#include <stdexcept>
#include <string>

namespace myxo {
// An input file refused for its content ("<path>: <what>"): the CLI's exit status 2, like a bad
// scenario. Failures of the machine (a read error, a full disk) stay std::runtime_error (exit 1).
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
}  // namespace myxo

namespace myxo::input_file {

// What is wrong with `path` as an input file of at most `max_bytes` ("" when it is fine).
inline std::string problem(const std::string& path, std::uintmax_t max_bytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return "cannot open file";
  if (S_ISDIR(st.st_mode)) return "is a directory, not a regular file";
  if (!S_ISREG(st.st_mode)) return "is not a regular file (a device, FIFO or socket is not read)";
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes)
    return "is " + std::to_string(static_cast<std::uintmax_t>(st.st_size)) + " bytes; allowed: at most " +
           std::to_string(max_bytes) + " bytes";
  return "";
}

// Echoed input in an error message: at most `max` characters, "..." when cut.
inline std::string shown(const std::string& s, std::size_t max = 80) {
  return s.size() <= max ? s : s.substr(0, max) + "...";
}

}  // namespace myxo::input_file
