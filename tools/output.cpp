// Shared output helpers of the tools (myxo/output.hpp).
#include "myxo/output.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace myxo::output {

namespace fs = std::filesystem;

namespace {

std::string reason(int err) { return std::error_code(err, std::generic_category()).message(); }

[[noreturn]] void cannot_write(const std::string& path, int err) {
  throw std::runtime_error(path + ": cannot write (" + reason(err) + ")");
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// A PNG signature at the start and the IEND chunk (with its CRC) at the end.
bool complete_png(const std::string& path) {
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  static const unsigned char iend[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82};
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  unsigned char head[8] = {}, tail[12] = {};
  const bool ok = std::fread(head, 1, 8, f) == 8 && std::fseek(f, -12, SEEK_END) == 0 && std::fread(tail, 1, 12, f) == 12;
  std::fclose(f);
  return ok && std::memcmp(head, sig, 8) == 0 && std::memcmp(tail, iend, 12) == 0;
}

}  // namespace

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c == '\n' || c == '\r' ? ' ' : c;
  }
  return out + "\"";
}

std::string number(double v, int significant) {
  if (!std::isfinite(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  return buf;
}

void write_file_atomic(const std::string& path, const std::string& text) {
  // A name no other writer uses (other processes: the pid; other threads and calls: the counter),
  // in the folder of `path` so that the rename stays on one file system.
  static std::atomic<unsigned long> counter{0};
  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) cannot_write(path, errno);
  const char* p = text.data();
  size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : EIO;
      ::close(fd);
      ::unlink(tmp.c_str());
      cannot_write(path, err);
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    cannot_write(path, err);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    cannot_write(path, err);
  }
}

std::string find_gnuplot() {
  const char* path = std::getenv("PATH");
  if (!path) return {};
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) continue;
    const fs::path p = fs::path(dir) / "gnuplot";
    std::error_code ec;
    if (fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0) return p.string();
  }
  return {};
}

bool gnuplot_available() { return !find_gnuplot().empty(); }

std::string gnuplot_quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

void run_gnuplot(const std::string& script_text, const std::string& png_path) {
  const std::string gnuplot = find_gnuplot();
  if (gnuplot.empty())
    throw std::runtime_error("gnuplot not found on PATH: install gnuplot (Debian: gnuplot-nox) or disable plots");
  const std::string script = png_path + ".gp";
  write_file_atomic(script, script_text);
  const std::string log = png_path + ".log";  // gnuplot's messages (e.g. "empty y range")
  const std::string cmd = shell_quote(gnuplot) + " " + shell_quote(script) + " > " + shell_quote(log) + " 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) throw std::runtime_error("gnuplot failed (status " + std::to_string(rc) + ") on " + script + ", see " + log);
  // gnuplot's PNG terminal does not check its writes (a full disk leaves a short file and exit
  // status 0): the file must be a whole PNG, its signature first and the IEND chunk last.
  std::error_code ec;
  const auto size = fs::file_size(png_path, ec);
  if (ec || !complete_png(png_path)) {
    fs::remove(png_path, ec);
    throw std::runtime_error(png_path + ": gnuplot exited 0 but wrote " +
                             (size == static_cast<std::uintmax_t>(-1) ? std::string("no file")
                                                                      : "no complete PNG (" + std::to_string(size) + " bytes)") +
                             "; the file system may be full; see " + log + " (the partial file was removed)");
  }
}

}  // namespace myxo::output
