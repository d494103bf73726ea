// libFuzzer target: bytes -> a file on tmpfs -> read_cells_csv (csv_cells.cpp). The reader takes
// a path (it checks the file is regular and not too large), so each input is written first.
// std::runtime_error "<path>:<line>: ..." is the expected answer to bad input.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "myxo/csv_cells.hpp"

namespace {
const std::string& scratch() {
  static const std::string p = "/dev/shm/myxo_fuzz_csv_" + std::to_string(::getpid()) + ".csv";
  return p;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::FILE* f = std::fopen(scratch().c_str(), "wb");
  if (!f) return 0;
  if (size) std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    const myxo::CsvCells c = myxo::read_cells_csv(scratch());
    if (c.xy_m.size() != static_cast<size_t>(c.cells) * static_cast<size_t>(c.N) * 2 ||
        c.direction.size() != static_cast<size_t>(c.cells))
      __builtin_trap();  // the result must be consistent
  } catch (const std::runtime_error&) {
  }
  return 0;
}
