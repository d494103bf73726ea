#pragma once
// Dense LU with partial pivoting of many small square blocks (Rosenbrock's one block per cell):
// factors and pivots in one contiguous array each, the block size a template parameter for the
// sizes the model has (2D and 3D cells of N = 2 and N = 10), so the loops are unrolled and
// vectorised: each block is factored and solved on a local copy (no alias the compiler must
// check), with the same operations per element in the same order as the run-time-size path
// (trajectories were bit-identical before and after the change: docs/NUMERICS.md "Kernel cost"). Eigen's dynamic-size PartialPivLU spent ~30% of a Movie 2.6 run in its blocked
// kernels and triangular solves for 20 x 20 blocks (docs/NUMERICS.md "Kernel cost"). A zero pivot
// gives non-finite factors, as Eigen's does: the integrator rejects such a step.
// Blocks of 20 and 30 (N = 10 cells in 2D and 3D) that are zero beyond 5 and 8 off the diagonal,
// which a cell's own Jacobian is, are factored within their band with the same pivots
// (docs/NUMERICS.md "BlockLU within the band"); others by the dense path.
#include <vector>

namespace myxo {

class BlockLU {
 public:
  // Factors blocks M_c = d I - J_c, where J holds the blocks side by side, column-major with
  // leading dimension nb (J_c at J + c nb^2). Blocks are split over OpenMP threads when many.
  // same_J: J is unchanged since the last call (only d differs), so each block's band, which d
  // does not change, is taken from that call instead of read again (ignored if the sizes differ).
  void factorize(const double* J, int nb, int blocks, double d, bool same_J = false);
  // x_c <- M_c^-1 x_c for every block; x holds the blocks' vectors one after the other.
  void solve_in_place(double* x) const;
  int block_size() const { return nb_; }

 private:
  int nb_ = 0, blocks_ = 0;
  std::vector<double> lu_;  // per block: L (unit, below the diagonal) and U, column-major, with
                            // 1 / U(j, j) in place of U's diagonal
  std::vector<int> piv_;    // per block: the row swapped with row k at step k
  std::vector<unsigned char> banded_;  // per block: factored by the banded variant (L's rows not
                                       // swapped after their step; U within twice the band)
};

}  // namespace myxo
