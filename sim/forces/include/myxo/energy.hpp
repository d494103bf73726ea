#pragma once
// Potential energy of a scene's conservative force terms (J), by term: each term's
// ForceTerm::energy, whose minus gradient its forces are (SegmentContact: with the thesis's
// contact rule; with contacts.parallel = "interval" not within 10 degrees of parallel, D20).
// Used by the overdamped power balance (myxo/power_balance.hpp, docs/NUMERICS.md).
#include <string>
#include <utility>
#include <vector>

namespace myxo {

struct EnergyTerms {
  std::vector<std::pair<std::string, double>> terms;  // (term name, J), in the Model's term order
  double total() const {
    double e = 0;
    for (const auto& t : terms) e += t.second;
    return e;
  }
  // The energy of the named term; 0 when the scene has no such term.
  double of(const std::string& name) const {
    for (const auto& t : terms)
      if (t.first == name) return t.second;
    return 0;
  }
};

}  // namespace myxo
