#pragma once
// Population measures of thesis 2.2 "Analysis of results", 3.2 "Analysis of results" (two-cell
// collisions) and 4.2 "Cell movement pattern analysis". They read frames only (myxo::Frame,
// SI units). docs/ANALYSIS.md gives each formula, its thesis section and every reading decision.
#include <cstdint>
#include <vector>

#include "myxo/frame.hpp"

namespace myxo::analysis {

enum class Orientation {
  PoleToPole,      // o_j = k^e (r_1 - r_N), Chapter 2
  LeadingSegment,  // the leading segment, Chapter 4
};

// ---- alignment.cpp: global alignment (thesis 2.2) ---------------------------------------------

// Average orientation correlation C(t) = (1/K) sum_{j != k} [2 cos^2 theta_jk - 1]
// over the K = M(M-1) ordered pairs, computed in O(M) from the nematic order
// parameter: sum_{j != k} cos 2(theta_j - theta_k) = |sum_j e^{2 i theta_j}|^2 - M.
// 1 for parallel cells, -1 for two perpendicular cells, ~0 for random orientations.
double alignment(const Frame& f, Orientation def = Orientation::PoleToPole);

// Unit orientation vector of cell c (pointing from trailing to leading end).
void orientation(const Frame& f, int c, Orientation def, double& ox, double& oy);

// Mean over cells of each cell's mean particle speed (m/s). Needs f.velocity.
double mean_speed(const Frame& f);

// ---- speed.cpp: cell speed from displacements (thesis 4.2 "average cell speed") --------------

// Speed of every cell (m/s) between frames a and b (same cells and N, b.time > a.time): the mean
// over the cell's particles of |r_i(b) - r_i(a) - s_c| / (b.time - a.time). s_c is the whole-cell
// periodic shift (a box multiple per axis) that brings particle 0's displacement to its minimum
// image; s_c = 0 in an open domain. Throws std::invalid_argument on mismatched frames.
std::vector<double> cell_speeds_from_displacement(const Frame& a, const Frame& b);
// Mean over cells of cell_speeds_from_displacement (m/s); 0 for no cells.
double mean_speed_from_displacement(const Frame& a, const Frame& b);

// ---- autocorrelation.cpp: orientation autocorrelation C^a (thesis 2.2) -------------------------

struct Autocorrelation {
  double dt = 0;          // lag step = frame interval, s
  std::vector<double> C;  // C[k] = C^a(k dt), C[0] = 1 (for frames with cells)
};

// C^a(dt) = (1/M) sum_j (1/n_dt) sum_t [2 cos^2 theta(o_j(t), o_j(t + dt)) - 1], n_dt = number of
// t with t + dt among the frames. Frames must hold the same cells and be equally spaced in time
// (relative tolerance 1e-6 of the interval), else std::invalid_argument. max_lag: largest lag in
// frames (-1: all, i.e. frames - 1).
Autocorrelation orientation_autocorrelation(const std::vector<Frame>& frames,
                                            Orientation def = Orientation::PoleToPole,
                                            int max_lag = -1);

// Streaming form of the same sum: keeps the last max_lag + 1 orientations per cell (all of them
// when max_lag = -1), O(M * lags) work per frame. Same results as orientation_autocorrelation.
class AutocorrelationAccumulator {
 public:
  explicit AutocorrelationAccumulator(Orientation def = Orientation::PoleToPole, int max_lag = -1);
  void add(const Frame& f);  // throws std::invalid_argument on unequal spacing or cell count
  Autocorrelation result() const;
  int frames() const { return frames_; }

 private:
  Orientation def_;
  int max_lag_, frames_ = 0, cells_ = -1;
  double t0_ = 0, dt_ = 0;
  std::vector<double> ring_;  // (max_lag+1 or growing) x cells x 2: cos 2theta, sin 2theta
  std::vector<double> sum_;   // per lag: sum over t and cells
  std::vector<long long> count_;  // per lag: n_dt
};

struct DecayTime {
  bool reached = false;  // false: C^a stayed >= threshold over all lags
  double time = 0;       // s; first lag with C^a < threshold, linearly interpolated between the
                         // last sample >= threshold and the first below; 0 when !reached
};
DecayTime decay_time(const Autocorrelation& a, double threshold = 0.05);

// ---- clusters.cpp: clusters (thesis 4.2 "cell clustering", after Starruss et al.) ------------

struct ClusterOptions {
  Orientation orientation = Orientation::LeadingSegment;  // Chapter 4's definition
  double separation = -1;       // surface gap, m; < 0: W/4 with W = Frame::width
  double max_angle = 3.14159265358979323846 / 6;  // polar angle between orientations, rad
};

struct Clusters {
  std::vector<int32_t> label;       // per cell: cluster index 0..count-1, -1 for a single cell
  std::vector<int> size;            // per cluster (>= 2 cells each), indexed by label
  int count = 0;                    // clusters of >= 2 cells
  int max_size = 0;                 // largest connected component in cells (1 if all single,
                                    // 0 for an empty frame)
  double clustered_fraction = 0;    // cells in clusters of >= 2 / cells
};

// Cells j, k are neighbours when (a) the minimum distance between some segment of j and some
// segment of k (centre lines, periodic minimum image) is < W + separation, and (b) the polar angle
// between o_j and o_k is <= max_angle. Clusters are the connected components of >= 2 cells.
// Labels are numbered by the smallest cell index in each cluster (cluster 0 holds the lowest
// clustered cell). Uses a uniform grid of segment midpoints: O(cells * N) at bounded density.
Clusters find_clusters(const Frame& f, const ClusterOptions& opt = {});

// The O(M^2 N^2) definition, for tests only.
Clusters find_clusters_brute_force(const Frame& f, const ClusterOptions& opt = {});

// Minimum distance between 2D segments [p0,p1] and [q0,q1] (no periodicity).
double segment_distance(const double p0[2], const double p1[2], const double q0[2], const double q1[2]);

// ---- rotation.cpp: rotating aggregates (thesis 5.3; docs/MODEL.md D77) ---------------------

// The milling order of each cluster (indexed by label): |sum_i (r_i - R) x v_i| / sum_i |r_i - R|
// |v_i| over its particles in the substrate plane, R their centroid (periodic frames: each
// particle by the minimum image next to the cluster's first particle, so a cluster must span less
// than half the box). 1 for a rigid rotation about R, 0 for a translation. Needs Frame::velocity
// (std::invalid_argument otherwise).
std::vector<double> milling_order(const Frame& f, const Clusters& cl);

struct RotationOptions {
  int min_cells = 10;       // an aggregate holds at least this many cells
  double min_order = 0.5;   // and turns: milling order at least this
  // What joins cells into one aggregate: touching (thesis 4.2's gap W/4) whatever their
  // orientation, since the trapped and bent cells of a real aggregate break 4.2's chain of
  // neighbours within 30 degrees (D77).
  ClusterOptions contact{Orientation::LeadingSegment, -1, 3.14159265358979323846};
  // A touching group that does not turn as a whole (a stream joining two aggregates) is split by
  // the cells' own centres of rotation (D77): where at least min_cells centres of the group lie
  // within centre_gap of one another (DBSCAN), their cells are a candidate. A candidate counts
  // when it holds min_cells cells, has milling order min_order and turns about itself: the mean of
  // its centres lies within max_offset x the mean distance of its particles from its centroid (a
  // curved stream turns about a point outside itself).
  bool split = true;
  double centre_gap = 2.5e-6;  // m, half a cell length
  double max_offset = 0.5;
  double max_radius = 20e-6;   // m: a centre farther from its cell's centroid is no centre
  double min_spread = 0.01;    // smallest eigenvalue / trace of sum |v|^2 t t^T: the path bends
};
struct Rotation {
  int aggregates = 0;            // rotating aggregates: touching groups with >= min_cells cells and
                                 // milling order >= min_order, and the candidates split from others
  double rotating_fraction = 0;  // cells in them / cells
  int split_aggregates = 0;      // of aggregates: those split from a touching group
};
// A cell's centre of rotation: where the normals to its particles' velocities meet (least
// squares, weights |v|^2; exact for a rigid motion), in the frame's coordinates next to its
// particle 0. False when the velocity directions barely change along the cell (a straight path:
// smallest eigenvalue of sum v v^T below min_spread of its trace) or the centre lies farther than
// max_radius from the cell's centroid. Needs Frame::velocity.
bool rotation_centre(const Frame& f, int cell, const RotationOptions& opt, double centre[2]);
// Of the given clusters (every option of opt but opt.contact).
Rotation find_rotating(const Frame& f, const Clusters& cl, const RotationOptions& opt = {});
// Of the frame's touching cells (find_clusters with opt.contact).
Rotation find_rotating(const Frame& f, const RotationOptions& opt = {});

// ---- tracking.cpp: cluster tracking and stability (thesis 4.2 "cluster stability") ----------

// Feed frames in time order. A cluster of the new frame inherits the tracked id of the previous
// frame's cluster A when A is its best Jaccard match (n_i / n_u) among the previous clusters AND
// it is A's best match among the new clusters (mutual best, n_i > 0). Otherwise it gets a new id.
// Ids start at 0 and are never reused. Ties: larger intersection wins, then the smaller id
// (previous side) / smaller cluster label (new side). At a split the part that is the mutual best
// match (normally the larger) keeps the id; at a merge the merged cluster keeps the id of its
// mutual best parent (normally the larger) and the other ids end.
class ClusterTracker {
 public:
  // Returns the tracked id per cell (-1 for single cells); suitable for Frame::cluster.
  std::vector<int32_t> next(const Clusters& c);
  std::vector<int32_t> next(const Frame& f, const ClusterOptions& opt = {}) { return next(find_clusters(f, opt)); }
  int32_t ids_issued() const { return next_id_; }

 private:
  std::vector<int32_t> prev_label_;  // per cell, label in the previous frame
  std::vector<int32_t> prev_id_;     // per previous label, tracked id
  std::vector<int> prev_size_;
  int32_t next_id_ = 0;
};

// Cluster stability from tracked ids over equally weighted frames (ids[frame][cell]). A residence
// is a maximal run of consecutive frames in which a cell carries the same tracked id >= 0; its
// duration is its frame count. For each cell that is in a cluster in at least one frame, take the
// mean residence duration; stability = mean over those cells / number of frames, in (0, 1]
// (1: every clustered cell stayed in one cluster all the time). 0 if no cell ever clustered.
struct Stability {
  double stability = 0;        // normalised by the run duration (frames)
  double mean_residence_frames = 0;
  int cells_ever_clustered = 0;
  long long residences = 0;
};
Stability cluster_stability(const std::vector<std::vector<int32_t>>& ids);

// Streaming form: add() frames in time order, result() at the end. Same results.
class StabilityAccumulator {
 public:
  void add(const std::vector<int32_t>& ids);
  Stability result() const;

 private:
  int frames_ = 0;
  std::vector<int32_t> current_;    // per cell: id of the running residence (-1 none)
  std::vector<long long> total_;    // per cell: frames spent in clusters
  std::vector<long long> count_;    // per cell: residences begun
};

// ---- collision.cpp: two-cell collisions (thesis 2.3 and 3.2 "Analysis of results") ----------

// Orientational stability C_t2 = (1/K) sum_j [2 cos^2 theta(o_j(t_i), o_j(t_f)) - 1] with K the
// number of cells (2 in the thesis). 1 when no cell turned. Frames must hold the same cells.
double orientational_stability(const Frame& initial, const Frame& final,
                               Orientation def = Orientation::PoleToPole);

// Largest change of orientation of any cell between the frames, degrees in [0, 180] (polar angle
// between o_j(t_i) and o_j(t_f)).
double max_turn_degrees(const Frame& initial, const Frame& final,
                        Orientation def = Orientation::PoleToPole);

// Thesis 2.3: a run is an effective collision when at least one cell changed orientation by
// threshold_deg (5) or more. (A configuration counts when this holds for at least one bending
// stiffness: OR the per-run results of the same configuration.)
bool effective_collision(const Frame& initial, const Frame& final,
                         Orientation def = Orientation::PoleToPole, double threshold_deg = 5.0);

struct TwoCellCollision {
  double C_t2 = 1;          // orientational stability
  double C_initial = 0;     // pair alignment C before (initial frame)
  double C_final = 0;       // pair alignment C after (final frame)
  double max_turn_deg = 0;
  bool effective = false;
};
TwoCellCollision two_cell_collision(const Frame& initial, const Frame& final,
                                    Orientation def = Orientation::PoleToPole,
                                    double threshold_deg = 5.0);

}  // namespace myxo::analysis
