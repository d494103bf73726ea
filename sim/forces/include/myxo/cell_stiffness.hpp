#pragma once
// Where a force term writes the stiffness of its forces between cells for the stiff integrator
// (docs/MODEL.md D74). The integrator's Jacobian is block diagonal, one block per cell; a contact
// couples two cells' blocks. A pair law k (W - d) between a point of each of two segments, with
// weights (1 - w, w) on the segment's particles, has the stiffness -k c c^T (x) n n^T, with c the
// weights of both segments (those of the other one negative). Its block-diagonal bound
//   2 k (w_x w_x^T + w_y w_y^T) (x) n n^T   (>= k c c^T: Cauchy-Schwarz)
// goes into the blocks, so that every contact mode's eigenvalue lies within the blocks' (where
// the W-method damps it, docs/NUMERICS.md), and the rest, Q = 2 K_d - K, is kept as a list of
// couplings that the integrator's stage solves iterate on (Model::contact_residual). Within one
// cell the pair's stiffness is exact in the block. The Model multiplies by the drag's mobility:
//   J(a, b) += M_a dF_a/dr_b.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "myxo/anisotropic_drag.hpp"
#include "myxo/body_axes.hpp"

namespace myxo {

// One side of a pair between cells, seen from segment x (first particle row px, weight wx) with
// the other segment y (py, wy): (Q U)_a = k w_a M_a n (n . (u_x + u_y)) for x's particles a,
// u = the weighted sum of the segment's particles' U.
struct PairCoupling {
  int px, py;
  double wx, wy, k;
  double n[3];
  double mn[2][3];  // M_a n for x's particles px, px + 1
};

class CellStiffness {
 public:
  // J: (D N) x (D N cells), column-major; cell c's block in columns [c D N, (c+1) D N), row and
  // column D i + x for coordinate x of particle i of the cell. axes: at the state. couplings: where
  // the pairs between cells go (nullptr: not kept).
  CellStiffness(Eigen::MatrixXd& J, int N, int D, const BodyAxes& axes, const AnisotropicDrag& drag,
                const std::vector<uint8_t>* restricted, std::vector<PairCoupling>* couplings = nullptr)
      : J_(J), N_(N), D_(D), axes_(axes), drag_(drag), restricted_(restricted), couplings_(couplings) {}
  // A pair force k (W - d) n on segment x's point (weights 1 - wx, wx on rows px, px + 1) from
  // segment y's (py; 1 - wy, wy), seen from x: x's block gets its part (see above). Each pair is
  // added once from each side.
  void add_pair(int px, double wx, int py, double wy, double k, const double* n);
  // dF_a/dr_b += coeff n n^T, for particle rows a and b of one cell (n: D entries).
  void add_rank1(int a, int b, double coeff, const double* n);

 private:
  Eigen::MatrixXd& J_;
  int N_, D_;
  const BodyAxes& axes_;
  const AnisotropicDrag& drag_;
  const std::vector<uint8_t>* restricted_;
  std::vector<PairCoupling>* couplings_;
};

}  // namespace myxo
