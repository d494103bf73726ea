#pragma once
// Population measures (thesis 2.2 "Analysis of results"). They read frames only.
#include "myxo/frame.hpp"

namespace myxo::analysis {

enum class Orientation {
  PoleToPole,      // o_j = k^e (r_1 - r_N), Chapter 2
  LeadingSegment,  // the leading segment, Chapter 4
};

// Average orientation correlation C(t) = (1/K) sum_{j != k} [2 cos^2 theta_jk - 1]
// over the K = M(M-1) ordered pairs, computed in O(M) from the nematic order
// parameter: sum_{j != k} cos 2(theta_j - theta_k) = |sum_j e^{2 i theta_j}|^2 - M.
// 1 for parallel cells, -1 for two perpendicular cells, ~0 for random orientations.
double alignment(const Frame& f, Orientation def = Orientation::PoleToPole);

// Unit orientation vector of cell c (pointing from trailing to leading end).
void orientation(const Frame& f, int c, Orientation def, double& ox, double& oy);

// Mean over cells of each cell's mean particle speed (m/s). Needs f.velocity.
double mean_speed(const Frame& f);

}  // namespace myxo::analysis
