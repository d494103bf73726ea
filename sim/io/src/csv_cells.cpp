// CSV initial configurations: cell,particle,x_um,y_um,direction (see docs/FORMAT.md).
#include "myxo/csv_cells.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "myxo/input_file.hpp"
#include "myxo/units.hpp"

namespace myxo {
namespace {

// The only micrometre -> metre conversion of this reader.
double um_to_m(double um) { return um * units::um; }

std::string trim(const std::string& s) {
  const char* ws = " \t\r\n";
  size_t b = s.find_first_not_of(ws);
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(ws) - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  size_t start = 0;
  for (;;) {
    size_t comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

const char* const kColumns[] = {"cell", "particle", "x_um", "y_um", "direction"};
constexpr size_t kNumColumns = 5;
const char* const kHeader = "cell,particle,x_um,y_um,direction";

}  // namespace

CsvCells read_cells_csv(const std::string& path) {
  const std::string problem = input_file::problem(path, kMaxCsvBytes);
  if (!problem.empty()) throw std::runtime_error(path + ": " + problem);
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open file");
  using input_file::shown;
  int line_no = 0;
  auto fail = [&](int line, const std::string& what) {
    throw std::runtime_error(path + ":" + std::to_string(line) + ": " + what);
  };
  auto parse_int = [&](const std::string& s, const char* column) {
    errno = 0;
    char* end = nullptr;
    long v = std::strtol(s.c_str(), &end, 10);
    if (s.empty() || *end != '\0' || errno == ERANGE || v < 0 || v > 1000000000)
      fail(line_no, std::string(column) + " must be a non-negative integer, got '" + shown(s) + "'");
    return static_cast<int>(v);
  };
  auto parse_double = [&](const std::string& s, const char* column) {
    errno = 0;
    char* end = nullptr;
    double v = std::strtod(s.c_str(), &end);
    if (s.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
      fail(line_no, std::string(column) + " must be a finite number, got '" + shown(s) + "'");
    if (std::abs(v) > kMaxCsvCoordinateUm)
      fail(line_no, std::string(column) + " " + shown(s) + " is out of range; allowed: |" + column + "| <= 1e9 (1 km)");
    return v;
  };

  CsvCells out;
  bool header_seen = false;
  int cell = -1;          // current cell
  int count = 0;          // particles read for the current cell
  int cell_dir = 0;       // its direction
  int cell_dir_line = 0;  // where that direction was first given
  int last_row_line = 0;
  auto finish_cell = [&]() {  // the current cell is complete: check its particle count
    if (cell < 0) return;
    if (out.N == 0) {
      out.N = count;
    } else if (count != out.N) {
      fail(last_row_line, "cell " + std::to_string(cell) + " has " + std::to_string(count) +
                              " particles but cell 0 has " + std::to_string(out.N) +
                              " (inconsistent N; missing particle " + std::to_string(count) + "?)");
    }
    out.direction.push_back(cell_dir);
  };

  for (std::string raw; std::getline(in, raw);) {
    ++line_no;
    if (line_no == 1 && raw.compare(0, 3, "\xEF\xBB\xBF") == 0) raw.erase(0, 3);  // UTF-8 byte order mark
    const std::string line = trim(raw);
    if (line.empty() || line[0] == '#') continue;
    auto f = split(line);
    if (!header_seen) {
      bool ok = f.size() == kNumColumns;
      for (size_t i = 0; ok && i < kNumColumns; ++i) ok = f[i] == kColumns[i];
      if (!ok) fail(line_no, std::string("expected header '") + kHeader + "', got '" + shown(line) + "'");
      header_seen = true;
      continue;
    }
    if (f.size() != kNumColumns)
      fail(line_no, "expected " + std::to_string(kNumColumns) + " columns (" + kHeader + "), got " +
                        std::to_string(f.size()));
    const int c = parse_int(f[0], "cell");
    const int p = parse_int(f[1], "particle");
    const double x = parse_double(f[2], "x_um");
    const double y = parse_double(f[3], "y_um");
    int dir = 0;
    if (f[4] == "1" || f[4] == "+1") dir = 1;
    else if (f[4] == "-1") dir = -1;
    else fail(line_no, "direction must be +1 or -1, got '" + shown(f[4]) + "'");

    if (c != cell) {
      if (c != cell + 1)
        fail(line_no, "expected cell " + std::to_string(cell + 1) + " (cells are numbered 0,1,2,... in order), got cell " +
                          std::to_string(c));
      finish_cell();
      cell = c;
      count = 0;
      cell_dir = dir;
      cell_dir_line = line_no;
    }
    if (p != count) {
      if (p < count)
        fail(line_no, "cell " + std::to_string(c) + ": particle " + std::to_string(p) + " repeated or out of order");
      fail(line_no, "cell " + std::to_string(c) + ": missing particle " + std::to_string(count) + " (got particle " +
                        std::to_string(p) + "; particles are numbered 0..N-1 in order)");
    }
    if (out.N > 0 && count >= out.N)
      fail(line_no, "cell " + std::to_string(c) + " has more particles than cell 0 (N=" + std::to_string(out.N) +
                        ", inconsistent N)");
    if (dir != cell_dir)
      fail(line_no, "cell " + std::to_string(c) + ": direction " + shown(f[4]) + " differs from " +
                        (cell_dir > 0 ? "+1" : "-1") + " given on line " + std::to_string(cell_dir_line) +
                        " (direction must agree within a cell)");
    out.xy_m.push_back(um_to_m(x));
    out.xy_m.push_back(um_to_m(y));
    out.line.push_back(line_no);
    ++count;
    last_row_line = line_no;
  }
  if (in.bad()) throw std::runtime_error(path + ": read error");
  if (!header_seen) fail(std::max(line_no, 1), std::string("empty file: expected header '") + kHeader + "'");
  if (cell < 0) fail(line_no, "no particle rows after the header");
  finish_cell();
  out.cells = cell + 1;
  return out;
}

}  // namespace myxo
