#pragma once
// The pseudo surface tension of the 3D model (thesis 6.2, docs/MODEL.md D67): a particle outside
// the biofilm (myxo/biofilm.hpp) gets F_i^s = -k^s (F^e/N) z-hat and no engine force (the engines
// read the membership through ForceContext::biofilm). k^s is dimensionless (F^e/N is a force):
// k^s = 20 gives 200 pN per particle at F^e = 100 pN, N = 10. The membership is computed once per
// force evaluation, in prepare(), from the broad phase (reach W + d_e). Energy: k^s (F^e/N) r_z
// summed over the particles outside (the potential of the force while the membership holds).
// Keys: surface_tension.enabled, surface_tension.scale (k^s), surface_tension.separation (d_e).
// Needed when model.dim = 3 and surface_tension.enabled.
#include <cstdint>
#include <vector>

#include "myxo/biofilm.hpp"
#include "myxo/force_law.hpp"

namespace myxo {

namespace surface_key {
inline constexpr const char* enabled = "surface_tension.enabled";
inline constexpr const char* scale = "surface_tension.scale";
inline constexpr const char* separation = "surface_tension.separation";
inline constexpr double scale_default = 20;         // thesis 6.2: k^s = 20
inline constexpr double separation_default = 0.05e-6;  // thesis 6.2: d_e = 0.05 um
}  // namespace surface_key

// The biofilm rule of a scene (W, d_e, periodic side, the contacts' same-cell gap).
BiofilmRule biofilm_rule(const ModelParams& m);

class SurfaceTension final : public ForceTerm {
 public:
  SurfaceTension(double k_s, double F_e, const BiofilmRule& rule) : force_(k_s * F_e), rule_(rule), film_(rule) {}
  std::string name() const override { return "SurfaceTension"; }
  void prepare(const ForceContext& ctx) override;
  void add(const ForceContext& ctx, int first, int last, Positions& F) const override;
  std::optional<double> energy(const ForceContext& ctx, int first, int last) const override;
  bool needs_grid() const override { return true; }
  double reach() const override { return rule_.W + rule_.d_e; }
  const std::vector<uint8_t>* biofilm() const override { return &in_; }
 private:
  // in_ for ctx.r: prepare()'s if it was at ctx.r, else computed here (a term used by hand).
  const std::vector<uint8_t>& membership(const ForceContext& ctx, std::vector<uint8_t>& local) const;
  double force_;  // k^s F^e (divided by N per particle)
  BiofilmRule rule_;
  Biofilm film_;
  std::vector<uint8_t> in_;
  const double* built_for_ = nullptr;
  long rows_ = 0;
};

}  // namespace myxo
