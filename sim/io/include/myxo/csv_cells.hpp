#pragma once
// Initial configuration from CSV (for exact, hand-made collisions). Format (docs/FORMAT.md):
//   cell,particle,x_um,y_um,direction
//   0,0,1.0,2.0,+1
// One row per particle; rows grouped by cell (0,1,2,...) and, within a cell, by particle
// (0..N-1); every cell has the same N; direction (+1: particle 0 leads, -1) on every row and
// equal within a cell. x_um, y_um in micrometres; converted to metres here, nowhere else.
// Blank lines and lines starting with '#' are ignored; a UTF-8 byte order mark is skipped.
// Only a regular file of at most kMaxCsvBytes is read (not a directory, FIFO or device).
// Errors: std::runtime_error("<path>:<line>: <problem>"), echoed values cut to 80 characters.
#include <cstdint>
#include <string>
#include <vector>

namespace myxo {

constexpr double kMaxCsvCoordinateUm = 1e9;  // |x_um|, |y_um| (1 km: far beyond any domain)
constexpr std::uintmax_t kMaxCsvBytes = std::uintmax_t{1} << 30;  // 1 GiB: ~25 million particle rows

struct CsvCells {
  int cells = 0, N = 0;
  std::vector<double> xy_m;      // (cells*N) x 2, row-major, m; row c*N + i
  std::vector<int> direction;    // per cell, +1 or -1
  std::vector<int> line;         // per particle row: its line in the file (for later checks' messages)
};

CsvCells read_cells_csv(const std::string& path);

}  // namespace myxo
