#pragma once
// Initial configurations (thesis 2.3, 2.A, 4.2). None creates an overlap
// (segments closer than W) that the first step would have to blow apart:
// a placement that cannot be made without one throws std::runtime_error.
#include <string>
#include <vector>

#include "myxo/frame.hpp"
#include "myxo/params.hpp"
#include "myxo/population.hpp"
#include "myxo/rng.hpp"

namespace myxo::init {

// One straight cell, leading particle at the origin, gliding at angle `angle` (rad);
// the trailing particle is offset sideways by offset_fraction * W (thesis 2.3).
Population straight(const CellParams& cell, double offset_fraction, double angle);
// Two cells with random orientations, leading particles uniform in a square of side `square`.
Population two_random(const CellParams& cell, double square, Rng& rng);
// `cells` straight cells at random positions in a periodic box of side `box`,
// with random orientations (aligned = false) or all along x (aligned = true);
// engine directions random. periodic = false: an open plane, cells placed in the
// square [-box/2, box/2]^2 and tested for overlap without the periodic image.
Population random(const CellParams& cell, int cells, double box, bool aligned, Rng& rng, bool periodic = true);
// Aligned along x and densely packed in rows (thesis Fig 2.7, Ch 4): each row
// shifted along x at random, each cell +x or -x at random.
Population aligned_packed(const CellParams& cell, int cells, double box, Rng& rng);
// One spirally arranged aggregate (thesis 5.3, docs/MODEL.md D32): the cells lie head to tail
// along an Archimedean spiral r = L + (kSpiralArmSpacing W / 2 pi) theta around the box centre
// (periodic) or the origin, bent to the arm, each heading inwards (k^e = +1, particle 0 at the
// inner end) with its head kSpiralPoleGap beyond W behind the tail of the cell ahead. Throws if
// the aggregate does not fit the box or (never for N >= 2 at these spacings) overlaps.
inline constexpr double kSpiralArmSpacing = 1.1;  // turns 1.1 W apart: a 0.05 um gap between them
inline constexpr double kSpiralPoleGap = 0.1e-6;  // m: inside the guiding gap d_g = 0.25 um
Population spiral(const CellParams& cell, int cells, double box, bool periodic = true);
// The 3D model (thesis 6.2, docs/MODEL.md D68). A 2D configuration laid on the substratum: z = W/2
// for every particle, plus uniform [0, roughness) from rng when roughness > 0 (a flat start has
// no force out of the plane: the 3D run would be the 2D one). A 3D population is returned as is.
Population on_substratum(const Population& flat, double W, double roughness = 0, Rng* rng = nullptr);
// `cells` straight cells "dropped": random positions in the periodic box of side `box`, random 3D
// orientations (uniform on the sphere), every particle between z = W/2 and z = height, no two
// segments closer than W; engine directions random. Throws if they do not fit.
Population dropped(const CellParams& cell, int cells, double box, double height, Rng& rng);
// The slab the dropped cells fill when init.height is not given: W/2 + the height holding
// kDroppedDensity cells per volume over the box (at least L): 0.01 cells/um^3, dilute enough for
// random addition of randomly oriented rods, the pile landing within about a minute (D68).
inline constexpr double kDroppedDensity = 0.01e18;  // cells per m^3
double dropped_height(const CellParams& cell, int cells, double box);
// Positions (m, row-major cells*N x 2) and directions from a file or a frame.
Population from_positions(int N, const std::vector<double>& xy, const std::vector<int>& direction);
Population from_frame(const Frame& frame);

// The smallest distance between segments of different cells, or between
// non-adjacent segments of one cell (minimum image when box > 0). For tests
// and checks: O(segments) through a grid.
double min_separation(const Population& pop, double box);

}  // namespace myxo::init
