#pragma once
// The substratum of the 3D model (thesis 6.2): the plane z = 0. A particle closer than W/2 to it
// gets the reaction F_i^r = -k^r (r_z - W/2) z-hat (upwards), k^r = k^c unless
// substratum.stiffness is given. Energy sum (1/2) k^r (W/2 - r_z)^2 over those particles.
// The law also owns the scene's dimension, model.dim (2 or 3; ModelParams::law_values): it and
// SurfaceTension are needed only when model.dim = 3, so a 2D scene never constructs them.
#include "myxo/force_law.hpp"

namespace myxo {

namespace dim_key {
inline constexpr const char* dim = "model.dim";
inline constexpr const char* substratum_stiffness = "substratum.stiffness";
}  // namespace dim_key

// The scene's dimension from model.dim (2 when not given).
inline int scene_dim(const ModelParams& m) { return static_cast<int>(law_value(m, dim_key::dim, 2.0)); }
// k^r (N/m): substratum.stiffness if given, else k^c (thesis 6.2: "k^r = k^c").
inline double substratum_stiffness(const ModelParams& m) {
  return law_value(m, dim_key::substratum_stiffness, m.cell.k_c);
}

class Substratum final : public ForceTerm {
 public:
  Substratum(double k_r, double W) : k_(k_r), half_w_(0.5 * W) {}
  std::string name() const override { return "Substratum"; }
  int chain_reach() const override { return 0; }  // r_i alone
  void add(const ForceContext& ctx, int first, int last, Positions& F) const override;
  std::optional<double> energy(const ForceContext& ctx, int first, int last) const override;
 private:
  double k_, half_w_;
};

}  // namespace myxo
