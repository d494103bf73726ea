#pragma once
#include "myxo/force_law.hpp"

namespace myxo {

// The engines of thesis 2.2 ("Engine forces"); cell.engine chooses one, cell.engine_force sets
// F^e (core keys: the drag's zeta^t depends on them too).
// F^e/N along the tangent on every particle (cell.engine = "distributed").
class DistributedEngine final : public ForceTerm {
 public:
  explicit DistributedEngine(double F_e) : F_(F_e) {}
  std::string name() const override { return "DistributedEngine"; }
  int chain_reach() const override { return 1; }  // along the tangent at i
  void add(const ForceContext& ctx, int first, int last, Positions& F) const override;
  bool engine() const override { return true; }
 private:
  double F_;
};

// F^e along the tangent on the trailing particle (cell.engine = "rear").
class RearEngine final : public ForceTerm {
 public:
  explicit RearEngine(double F_e) : F_(F_e) {}
  std::string name() const override { return "RearEngine"; }
  int chain_reach() const override { return 1; }  // along the tangent at the trailing particle
  void add(const ForceContext& ctx, int first, int last, Positions& F) const override;
  bool engine() const override { return true; }
 private:
  double F_;
};

}  // namespace myxo
