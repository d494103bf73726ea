// The flailing measure of thesis Fig 2.A.1: path lengths of the leading and the trailing particle
// (myxo/sweep.hpp; docs/MODEL.md D64).
#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

#include "myxo/h5md.hpp"
#include "myxo/output.hpp"
#include "myxo/sweep.hpp"

namespace myxo {

FlailingPaths flailing_paths(const std::string& trajectory, double skip_s) {
  const TrajectoryReader r(trajectory);
  const std::vector<double> times = r.times();
  FlailingPaths p;
  Frame prev;
  bool have = false;
  double lead = 0, trail = 0;
  for (int i = 0; i < r.frames(); ++i) {
    if (times[i] < skip_s - 1e-9) continue;
    Frame f = r.read(i);
    if (have && f.cells() == prev.cells() && f.N == prev.N && f.dims == prev.dims) {
      const int N = f.N, D = f.dims;
      for (int c = 0; c < f.cells(); ++c) {
        // The leading end by the engine direction at the start of the interval (+1: particle 0).
        const bool zero_leads = prev.direction.empty() || prev.direction[c] > 0;
        const int ends[2] = {zero_leads ? 0 : N - 1, zero_leads ? N - 1 : 0};
        for (int e = 0; e < 2; ++e) {
          const size_t k = (static_cast<size_t>(c) * N + ends[e]) * D;
          double d2 = 0;
          for (int j = 0; j < D; ++j) {
            double d = f.position[k + j] - prev.position[k + j];
            if (f.periodic && j < 2 && f.box[j] > 0) d -= f.box[j] * std::round(d / f.box[j]);  // minimum image
            d2 += d * d;
          }
          (e == 0 ? lead : trail) += std::sqrt(d2);
        }
      }
      p.intervals++;
      p.t_last_s = f.time;
    } else if (!have) {
      p.t_first_s = f.time;
    }
    prev = std::move(f);
    have = true;
  }
  const int cells = have ? prev.cells() : 0;
  if (cells > 0 && p.intervals > 0) {
    p.s_lead_m = lead / cells;
    p.s_trail_m = trail / cells;
    p.ratio = p.s_lead_m > 0 ? p.s_trail_m / p.s_lead_m : std::numeric_limits<double>::quiet_NaN();
  }
  return p;
}

void write_flailing_json(const FlailingPaths& p, const std::string& path) {
  const nlohmann::json j = {{"s_lead_um", p.s_lead_m * 1e6}, {"s_trail_um", p.s_trail_m * 1e6},
                            {"s_trail_over_s_lead", p.ratio}, {"from_s", p.t_first_s}, {"to_s", p.t_last_s},
                            {"intervals", p.intervals}};
  output::write_file_atomic(path, j.dump(2) + "\n");
}

}  // namespace myxo
