#pragma once
// The force-law registry. A force law is one unit, registered by name in sim/forces/laws.def
// (one line), living in its own file in sim/forces/laws/. It owns:
//   - its scenario keys (unit, default, allowed range, thesis reference: written once),
//   - the conversion from user units beyond a unit factor (B -> k^a for the angular spring),
//   - the rule that decides whether a scene needs it (a scene that does not is not charged),
//   - its construction, its forces and, where it is conservative, its energy,
//   - its entry in summary.json's "parameters" (the SI values of its keys).
// Model (model.hpp), the scenario schema, docs/SCENARIOS.md's key tables (checked by
// test_scenario), the energies and summary.json all come from here.
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "myxo/body_axes.hpp"
#include "myxo/keys.hpp"
#include "myxo/params.hpp"
#include "myxo/population.hpp"

namespace myxo {

class CellStiffness;
class NeighbourGrid;
class NeighbourList;

// What a force term may read while it adds forces.
struct ForceContext {
  const Population& pop;     // topology, engine directions
  const Positions& r;        // positions being evaluated (an integrator stage)
  const BodyAxes& axes;      // tangents and normals at r
  // Broad phase valid at r (nullptr if no term needs it): every pair of segments within the
  // scene's largest reach is among its candidates, with perhaps more (a Verlet list's skin).
  const NeighbourGrid* grid;
  // Per particle, 1 if it is in the biofilm at r (thesis 6.2; SurfaceTension's, 3D scenes only):
  // the engines leave the others out. nullptr: every particle is (2D scenes).
  const std::vector<uint8_t>* biofilm = nullptr;
  // The Verlet list grid belongs to, with its candidate pairs if a term asked for them
  // (uses_pairs); nullptr: use grid alone.
  const NeighbourList* list = nullptr;
};

// One constructed force term of a scene. Terms are evaluated cell by cell: a term writes only
// the rows of the cells it is asked for, so cells can be spread over threads without racing and
// the sum is the same bit for bit whatever the thread count.
class ForceTerm {
 public:
  virtual ~ForceTerm() = default;
  virtual std::string name() const = 0;
  // Adds the forces (N) on the particles of cells [first, last) to F.
  virtual void add(const ForceContext& ctx, int first, int last, Positions& F) const = 0;
  // Called by the Model once per evaluation at ctx.r, after the broad phase and before add() on
  // any block (ctx.axes are not yet computed): work that all blocks share (SegmentContact: each
  // pair's contact solved once). May use OpenMP threads itself. A term used without it must
  // still work in add().
  virtual void prepare(const ForceContext& /*ctx*/) {}
  // An engine term (F^e of the power balance) rather than a conservative one (F^c = -grad E).
  virtual bool engine() const { return false; }
  // Conservative terms: the potential energy (J) over cells [first, last), whose gradient the
  // forces are minus. nullopt for terms with no energy (engines).
  virtual std::optional<double> energy(const ForceContext& /*ctx*/, int /*first*/, int /*last*/) const {
    return std::nullopt;
  }
  // Strain energy per segment (J) of cells [first, last) added to out (cells*(N-1) entries):
  // terms that have one (SegmentContact, thesis 5.2) return true.
  virtual bool segment_energy(const ForceContext& /*ctx*/, int /*first*/, int /*last*/,
                              std::vector<double>& /*out*/) const {
    return false;
  }
  // Whether it acts between cells through a broad phase: ctx.grid (built only when some term
  // reads it) or, with own_broad_phase(), one of its own; and the largest segment distance at
  // which it acts (the shared grid finds every pair closer than the largest reach of the terms
  // that read it).
  virtual bool needs_grid() const { return false; }
  virtual double reach() const { return 0; }
  // A term within cells (not needs_grid): the largest |i - j| over the particles j of a cell
  // whose positions its force on particle i of that cell reads, reading ctx.axes at i counting
  // as reading i - 1 and i + 1 (the tangent's neighbours); -1: not stated, any particle of the
  // cell. The stiff integrator differences the particles 2 R + 1 apart together, as their
  // Jacobian columns share no row (docs/NUMERICS.md "Grouped differences"); a test moves far
  // particles and checks each law's forces do not change.
  virtual int chain_reach() const { return -1; }
  // A term between cells (needs_grid) that builds its own broad phase in prepare() over the few
  // segments it acts on and never reads ctx.grid: the shared grid is neither built nor widened
  // for its reach (HeadTailGuiding: heads and tails only, docs/NUMERICS.md "Kernel cost").
  virtual bool own_broad_phase() const { return false; }
  // Whether it reads ctx.list's candidate pairs (the Model then keeps them with the grid).
  virtual bool uses_pairs() const { return false; }
  // A term that uses pairs: segments i, j of one cell with |i - j| < pair_gap() never interact,
  // and the list leaves them out (the least of the terms' gaps if several use pairs).
  virtual int pair_gap() const { return 1; }
  // The stiff integrator's share of the term's forces between cells (docs/MODEL.md D74): adds to
  // K, for cells [first, last) at ctx.r (after prepare()), an approximation of dF_a/dr_b for
  // particles a, b of one cell that the within-cell Jacobian cannot see. False if it has none.
  virtual bool add_cell_stiffness(const ForceContext& /*ctx*/, int /*first*/, int /*last*/,
                                  CellStiffness& /*K*/) const {
    return false;
  }
  // The biofilm membership this term computes in prepare() (ForceContext::biofilm), or nullptr.
  virtual const std::vector<uint8_t>* biofilm() const { return nullptr; }
};

// sum over cells [first, last) and particles i of f(|r_{i+gap} - r_i|), in a fixed order: the
// energy of a law between particles `gap` apart in a cell (springs: 1, the limiter: 2).
template <int D, class Fn>
double sum_over_pairs(const ForceContext& ctx, int first, int last, int gap, Fn&& f) {
  const int N = ctx.pop.N;
  double e = 0;
  for (int c = first; c < last; ++c)
    for (int i = 0; i + gap < N; ++i) {
      const int a = c * N + i;
      e += f((at<D>(ctx.r, a + gap) - at<D>(ctx.r, a)).norm());
    }
  return e;
}

// A key's problem found by a law's conversion: the reader adds the file and the allowed text.
struct KeyError : std::runtime_error {
  KeyError(std::string key_, const std::string& problem) : std::runtime_error(problem), key(std::move(key_)) {}
  std::string key;
};

class ForceLaw {
 public:
  virtual ~ForceLaw() = default;
  virtual const char* name() const = 0;  // the thesis's name: "LinearSpring"
  // The scenario keys it owns (in ModelParams, SI).
  virtual std::vector<Key<ModelParams>> keys() const { return {}; }
  // After the keys are read (`given`: the dotted keys the scenario set): conversions and checks
  // that need more than one key. Throws KeyError.
  virtual void convert(ModelParams& /*m*/, const std::set<std::string>& /*given*/) const {}
  // Whether a scene with these parameters needs the law (else it is not constructed).
  virtual bool needed(const ModelParams& m) const = 0;
  // The force term; nullptr for laws that act on the mobility instead (LateralRestriction).
  virtual std::unique_ptr<ForceTerm> make(const ModelParams& m) const = 0;
};

// A key of a law that keeps its value in ModelParams::law_values (a law added without a field in
// params.hpp): Real or Boolean (stored as 0 / 1), SI default `fallback` when not given.
Key<ModelParams> law_value_key(std::string path, KeyType type, Unit u, Range range, double fallback,
                               std::string thesis, std::string doc, std::string note = "");
// A Choice key of a law in ModelParams::law_values, stored as the index of its text in `choices`;
// `fallback` is the index when not given.
Key<ModelParams> law_choice_key(std::string path, std::vector<std::string> choices, double fallback, std::string thesis,
                                std::string doc);
// Its value: the scenario's, else the fallback.
double law_value(const ModelParams& m, const std::string& path, double fallback);

// Every registered law, in registration order (which is the order forces are summed in).
const std::vector<const ForceLaw*>& force_laws();
// Laws that other stages ask about directly (the Simulation applies the restriction).
const ForceLaw& lateral_restriction_law();
// The law of that name, or nullptr.
const ForceLaw* find_force_law(const std::string& name);

}  // namespace myxo
