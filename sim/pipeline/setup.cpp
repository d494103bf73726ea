#include <cstdint>
#include <filesystem>
#include <stdexcept>

#include "myxo/csv_cells.hpp"
#include "myxo/h5md.hpp"
#include "myxo/init.hpp"
#include "myxo/input_file.hpp"
#include "myxo/laws/substratum.hpp"
#include "myxo/pipeline.hpp"
#include "myxo/units.hpp"

namespace myxo {
namespace {

// A periodic run wraps every position into the box; one farther than kFarSides box sides from
// it is a unit mistake or a typo, not a placement (1e6 um in a 28 um box would wrap silently).
constexpr double kFarSides = 10;

void check_near_box(const CsvCells& csv, const std::string& file, double side) {
  const double lo = -kFarSides * side, hi = (1 + kFarSides) * side;
  for (size_t p = 0; p < csv.line.size(); ++p) {
    const double x = csv.xy_m[2 * p], y = csv.xy_m[2 * p + 1];
    if (x < lo || x > hi || y < lo || y > hi)
      throw ScenarioError(file + ":" + std::to_string(csv.line[p]) + ": position (" + format_number(units::to_um(x)) +
                          ", " + format_number(units::to_um(y)) + ") um is far outside the periodic box; allowed: " +
                          format_number(units::to_um(lo)) + " .. " + format_number(units::to_um(hi)) + " um (" +
                          format_number(kFarSides) + " box sides of domain.side = " +
                          format_number(units::to_um(side)) + " um around it)");
  }
}

}  // namespace

// initial_population without the scenario's name in its messages.
static Population initial_population_of(const Scenario& s, const ModelParams& m) {
  // The initial configuration draws from its own stream, so the run's stream
  // (reversal times) does not depend on how many placements were tried.
  Rng rng(s.seed * 0x9E3779B97F4A7C15ull + 0x5851F42D4C957F2Dull);
  const double box = m.domain.side;
  const InitParams& in = s.init;
  switch (in.kind) {
    case InitKind::Straight:
      return init::straight(m.cell, in.offset_fraction, in.angle);
    case InitKind::TwoRandom:
      return init::two_random(m.cell, in.square > 0 ? in.square : m.cell.L, rng);
    case InitKind::Random:
      return init::random(m.cell, in.cells, box, false, rng, m.domain.periodic);
    case InitKind::AlignedRandom: {
      Population p = init::random(m.cell, in.cells, box, true, rng, m.domain.periodic);
      if (!in.random_direction) std::fill(p.ke.begin(), p.ke.end(), 1);
      return p;
    }
    case InitKind::AlignedPacked: {
      Population p = init::aligned_packed(m.cell, in.cells, box, rng);
      if (!in.random_direction) std::fill(p.ke.begin(), p.ke.end(), 1);
      return p;
    }
    case InitKind::Spiral:
      return init::spiral(m.cell, in.cells, box, m.domain.periodic);
    case InitKind::Dropped:
      return init::dropped(m.cell, in.cells, box, in.height > 0 ? in.height : init::dropped_height(m.cell, in.cells, box), rng);
    case InitKind::H5md: {
      if (const std::string why = input_file::problem(in.file, UINTMAX_MAX); !why.empty())
        throw ScenarioError(in.file + ": " + why);  // HDF5 would block on a FIFO
      const TrajectoryReader reader(in.file);
      Population p = init::from_frame(reader.read(in.frame));
      if (p.N != m.cell.N)
        throw std::runtime_error(in.file + ": frame has " + std::to_string(p.N) + " particles per cell, scenario " +
                                 std::to_string(m.cell.N));
      return p;
    }
    case InitKind::Csv: {
      CsvCells csv;
      try {
        csv = read_cells_csv(in.file);
      } catch (const std::runtime_error& e) {
        throw ScenarioError(e.what());  // bad input: exit code 2 like a bad scenario
      }
      if (csv.N != m.cell.N)
        throw ScenarioError(in.file + ": cells have " + std::to_string(csv.N) +
                            " particles, scenario cell.particles = " + std::to_string(m.cell.N));
      if (m.domain.periodic) check_near_box(csv, in.file, box);
      return init::from_positions(csv.N, csv.xy_m, csv.direction);
    }
  }
  throw std::logic_error("unknown init kind");
}

Population initial_population(const Scenario& s, const ModelParams& m) {
  try {
    Population p = initial_population_of(s, m);
    if (s.init.jitter > 0) {  // its own stream: the placement and the run's streams are unchanged (D75)
      Rng jit(s.seed * 0x9E3779B97F4A7C15ull + 0x4F1BBCDCBFA53E0Bull);
      for (Eigen::Index i = 0; i < p.r.rows(); ++i)
        for (int d = 0; d < 2; ++d) p.r(i, d) += jit.uniform(-s.init.jitter, s.init.jitter);
    }
    if (scene_dim(m) == 3) {  // 2D starts lie on the substratum (6.2); their own stream for the roughness
      Rng rough(s.seed * 0x9E3779B97F4A7C15ull + 0x2545F4914F6CDD1Dull);
      return init::on_substratum(p, m.cell.W, s.init.roughness, &rough);
    }
    if (p.dim() == 3)
      throw ScenarioError(s.init.file + ": the frame is 3D; set model.dim = 3 (docs/MODEL.md D65)");
    return p;
  } catch (const ScenarioError& e) {  // name the scenario and the key too: "<scenario>: init.file: <file>: ..."
    throw ScenarioError((s.source.empty() ? std::string("<scenario>") : s.source) + ": init.file: " + e.what());
  }
}

}  // namespace myxo
