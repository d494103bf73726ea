// Shipped sweeps by name (scenarios/sweeps/NAME.toml), as `myxo run` takes a shipped scenario name.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "myxo/produce.hpp"
#include "myxo/scenario.hpp"
#include "myxo/sweep.hpp"

namespace myxo {

namespace fs = std::filesystem;

std::vector<std::pair<std::string, std::string>> shipped_sweeps() {
  std::vector<std::pair<std::string, std::string>> out;
  std::error_code ec;
  const fs::path dir = fs::path(scenarios_dir()) / "sweeps";
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() != ".toml") continue;
    std::ifstream in(e.path());
    std::string line, desc;
    while (std::getline(in, line))  // the first comment line says what the sweep is
      if (line.rfind("# ", 0) == 0) {
        desc = line.substr(2);
        break;
      }
    out.emplace_back(e.path().stem().string(), desc);
  }
  std::sort(out.begin(), out.end(), [](const auto& x, const auto& y) { return natural_key(x.first) < natural_key(y.first); });
  return out;
}

std::string sweep_spec_path(const std::string& spec) {
  std::error_code ec;
  if (fs::is_regular_file(spec, ec)) return spec;
  const fs::path dir = fs::path(scenarios_dir()) / "sweeps";
  for (const fs::path& p : {dir / spec, dir / (spec + ".toml")})
    if (fs::is_regular_file(p, ec)) return p.string();
  std::string names;
  for (const auto& [n, d] : shipped_sweeps()) names += (names.empty() ? "" : ", ") + n;
  throw std::invalid_argument("sweep: " + spec + ": no such spec file or shipped sweep; allowed: a spec file or " +
                              (names.empty() ? std::string("(no shipped sweeps in ") + dir.string() + ")" : names));
}

}  // namespace myxo
