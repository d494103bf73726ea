// libFuzzer target: raw bytes (seeded with real trajectories) -> a file on tmpfs ->
// TrajectoryReader. This mostly fuzzes libhdf5 itself, which is not instrumented and known to
// crash on corrupted files (docs/MODEL.md D50): run it to learn what HDF5 does, report its
// crashes as findings about libhdf5, and fix only what is in myxo's code.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "reader_driver.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/dev/shm/myxo_fuzz_raw_" + std::to_string(::getpid()) + ".h5";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  if (size) std::fwrite(data, 1, size, f);
  std::fclose(f);
  myxo::fuzz::read_all(path);
  return 0;
}
