#include <filesystem>
#include <stdexcept>

#include "myxo/csv_cells.hpp"
#include "myxo/h5md.hpp"
#include "myxo/init.hpp"
#include "myxo/pipeline.hpp"

namespace myxo {

Population initial_population(const Scenario& s, const ModelParams& m) {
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
    case InitKind::H5md: {
      const TrajectoryReader reader(in.file);
      Population p = init::from_frame(reader.read(in.frame));
      if (p.N != m.cell.N)
        throw std::runtime_error(in.file + ": frame has " + std::to_string(p.N) + " particles per cell, scenario " +
                                 std::to_string(m.cell.N));
      return p;
    }
    case InitKind::Csv: {
      const CsvCells csv = read_cells_csv(in.file);
      if (csv.N != m.cell.N)
        throw std::runtime_error(in.file + ": cells have " + std::to_string(csv.N) +
                                 " particles, scenario cell.particles = " + std::to_string(m.cell.N));
      return init::from_positions(csv.N, csv.xy_m, csv.direction);
    }
  }
  throw std::logic_error("unknown init kind");
}

}  // namespace myxo
