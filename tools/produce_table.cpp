// `myxo produce`, part 3: the table of movies (OUT/produce.json, the gallery's input, and the
// same rows as OUT/produce.csv and OUT/produce.md). Columns: docs/GALLERY.md.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "myxo/output.hpp"
#include "myxo/produce.hpp"
#include "produce_internal.hpp"

namespace myxo {

namespace fs = std::filesystem;

namespace produce_detail {

AnalysisChoice analysis_choice(int chapter, int cells, double duration_min) {
  AnalysisChoice a;
  if (chapter == 4) {  // thesis 4.2: leading-segment orientation, clustering, metrics over 1-6 h
    a.orientation = "leading";
    a.skip_min = duration_min > 60 ? 60 : 0;
    a.plot = "max_cluster_fraction.png";
    a.measure = "clustering (largest cluster / cells) over time";
  } else if (chapter == 5 && cells > 1) {  // thesis 5.3: rotating aggregates (D71, D77)
    a.plot = "rotating_fraction.png";
    a.measure = "fraction of cells in rotating aggregates over time";
  } else if (cells == 1) {  // thesis 2.3: a single cell glides or flails: its speed
    a.plot = "mean_speed_over_vb.png";
    a.measure = "speed / v_b over time";
  }
  return a;
}

}  // namespace produce_detail

namespace {

nlohmann::json to_json(const ProduceRow& r) {
  return {{"name", r.name},
          {"chapter", r.chapter},
          {"status", r.status},
          {"duration_min", r.duration_min},
          {"simulated_min", r.simulated_min},
          {"wall_s", r.wall_s},
          {"sim_wall_s", r.sim_wall_s},
          {"estimate_s", r.estimate_s},
          {"estimate_from", r.estimate_from},
          {"steps", r.steps},
          {"rejected", r.rejected},
          {"cells", r.cells},
          {"particles", r.particles},
          {"integrator", r.integrator},
          {"atol_m", r.atol_m},
          {"trajectory_bytes", r.trajectory_bytes},
          {"movie_bytes", r.movie_bytes},
          {"poster_bytes", r.poster_bytes}};
}

ProduceRow from_json(const nlohmann::json& j) {
  ProduceRow r;
  r.name = j.value("name", "");
  r.chapter = j.value("chapter", 0);
  r.status = j.value("status", "pending");
  r.duration_min = j.value("duration_min", 0.0);
  r.simulated_min = j.value("simulated_min", 0.0);
  r.wall_s = j.value("wall_s", 0.0);
  r.sim_wall_s = j.value("sim_wall_s", 0.0);
  r.estimate_s = j.value("estimate_s", 0.0);
  r.estimate_from = j.value("estimate_from", "");
  r.steps = j.value("steps", 0L);
  r.rejected = j.value("rejected", 0L);
  r.cells = j.value("cells", 0);
  r.particles = j.value("particles", 0);
  r.integrator = j.value("integrator", "");
  r.atol_m = j.value("atol_m", 0.0);
  r.trajectory_bytes = j.value("trajectory_bytes", 0L);
  r.movie_bytes = j.value("movie_bytes", 0L);
  r.poster_bytes = j.value("poster_bytes", 0L);
  return r;
}

}  // namespace

std::vector<ProduceRow> read_produce_table(const std::string& out_dir) {
  std::ifstream in(fs::path(out_dir) / "produce.json");
  std::vector<ProduceRow> rows;
  if (!in) return rows;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw std::runtime_error((fs::path(out_dir) / "produce.json").string() + ": not JSON: " + e.what());
  }
  for (const auto& e : j.value("movies", nlohmann::json::array())) rows.push_back(from_json(e));
  return rows;
}

namespace {

// Held while the table is read, merged and written: the movies of `myxo produce --slurm` are
// separate processes (array tasks) adding their rows to one table. Waits for the other writer.
struct TableLock {
  int fd = -1;
  explicit TableLock(const std::string& out_dir) {
    fs::create_directories(out_dir);
    fd = ::open((fs::path(out_dir) / ".produce-table.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw std::runtime_error((fs::path(out_dir) / ".produce-table.lock").string() + ": cannot open the table lock: " + std::strerror(errno));
    while (::flock(fd, LOCK_EX) != 0)
      if (errno != EINTR) throw std::runtime_error(out_dir + "/.produce-table.lock: cannot lock: " + std::strerror(errno));
  }
  ~TableLock() {
    if (fd >= 0) ::close(fd);  // releases the lock
  }
  TableLock(const TableLock&) = delete;
  TableLock& operator=(const TableLock&) = delete;
};

}  // namespace

std::vector<ProduceRow> merge_produce_table(const std::string& out_dir, const std::vector<ProduceRow>& rows) {
  const TableLock lock(out_dir);
  std::vector<ProduceRow> all = read_produce_table(out_dir);
  for (const ProduceRow& r : rows) {
    auto it = std::find_if(all.begin(), all.end(), [&](const ProduceRow& x) { return x.name == r.name; });
    if (it != all.end()) {
      const double old_wall = it->wall_s;
      *it = r;
      if (r.status == "skipped") it->wall_s = old_wall;  // the wall time of the call that made it
    } else
      all.push_back(r);
  }
  std::sort(all.begin(), all.end(),
            [](const ProduceRow& a, const ProduceRow& b) { return natural_key(a.name) < natural_key(b.name); });
  nlohmann::json j = {{"movies", nlohmann::json::array()}};
  for (const auto& r : all) j["movies"].push_back(to_json(r));
  fs::create_directories(out_dir);
  output::write_file_atomic((fs::path(out_dir) / "produce.json").string(), j.dump(2) + "\n");
  output::write_file_atomic((fs::path(out_dir) / "produce.csv").string(), produce_csv(all));
  output::write_file_atomic((fs::path(out_dir) / "produce.md").string(), produce_markdown(all));
  return all;
}

std::string produce_csv(const std::vector<ProduceRow>& rows) {
  std::ostringstream o;
  o << "movie,chapter,status,duration [min],simulated [min],wall [s],simulation wall [s],estimate [s],estimate from,"
       "accepted steps,rejected steps,cells,particles per cell,integrator,atol [m],trajectory [bytes],movie "
       "[bytes],poster [bytes]\n";
  using output::csv_field;
  using output::number;
  for (const auto& r : rows)
    o << csv_field(r.name) << ',' << r.chapter << ',' << csv_field(r.status) << ',' << number(r.duration_min) << ','
      << number(r.simulated_min) << ',' << number(r.wall_s, 6) << ',' << number(r.sim_wall_s, 6) << ','
      << number(r.estimate_s, 4) << ',' << csv_field(r.estimate_from) << ',' << r.steps << ',' << r.rejected << ','
      << r.cells << ',' << r.particles << ',' << csv_field(r.integrator) << ',' << number(r.atol_m, 4) << ','
      << r.trajectory_bytes << ',' << r.movie_bytes << ',' << r.poster_bytes << '\n';
  return o.str();
}

std::string produce_markdown(const std::vector<ProduceRow>& rows) {
  auto mb = [](long b) { return b > 0 ? output::number(b / 1e6, 3) : std::string("-"); };
  auto cell = [](std::string s) {  // a Markdown table cell: no '|' or line breaks
    std::replace(s.begin(), s.end(), '|', '/');
    std::replace(s.begin(), s.end(), '\n', ' ');
    return s;
  };
  std::ostringstream o;
  o << "| movie | status | simulated / asked (min) | wall | estimate | steps (rejected) | integrator, atol (m) | "
       "trajectory / movie / poster (MB) |\n|---|---|---|---|---|---|---|---|\n";
  double total = 0;
  std::vector<std::pair<int, double>> chapters;  // chapter -> summed wall time
  for (const auto& r : rows) {
    total += r.wall_s;
    auto c = std::find_if(chapters.begin(), chapters.end(), [&](const auto& x) { return x.first == r.chapter; });
    if (c == chapters.end()) c = chapters.insert(chapters.end(), {r.chapter, 0.0});
    c->second += r.wall_s;
    o << "| " << cell(r.name) << " | " << cell(r.status) << " | " << output::number(r.simulated_min, 4) << " / "
      << output::number(r.duration_min, 4) << " | " << human_duration(r.wall_s) << " | "
      << human_duration(r.estimate_s) << " (" << cell(r.estimate_from) << ") | " << r.steps << " (" << r.rejected
      << ") | " << cell(r.integrator) << ", " << output::number(r.atol_m, 3) << " | " << mb(r.trajectory_bytes)
      << " / " << mb(r.movie_bytes) << " / " << mb(r.poster_bytes) << " |\n";
  }
  o << "\nWall time summed over the movies (each movie's producing call): " << human_duration(total) << " ("
    << output::number(total, 6) << " s)";
  for (const auto& [c, w] : chapters)
    o << "; " << (c > 0 ? "Chapter " + std::to_string(c) : std::string("other")) << ": " << human_duration(w);
  o << "\n";
  return o.str();
}

}  // namespace myxo
