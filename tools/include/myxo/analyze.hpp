#pragma once
// Whole-trajectory analysis: reads an H5MD trajectory (myxo::TrajectoryReader) frame by frame,
// computes every measure of myxo/analysis.hpp and writes out_dir/timeseries.csv,
// out_dir/autocorrelation.csv, out_dir/analysis.json and (plots) out_dir/*.png via gnuplot.
// docs/ANALYSIS.md describes every column and key.
#include <string>
#include <vector>

#include "myxo/analysis.hpp"

namespace myxo::analysis {

struct AnalyzeOptions {
  Orientation orientation = Orientation::PoleToPole;  // alignment, C^a, clusters, C_t2
  double skip_s = 0;              // discard frames with time < first time + skip_s (thesis 4.2: 1 h)
  bool clusters = true;           // clusters, tracking, stability
  bool autocorrelation = true;    // C^a and its decay time
  double autocorrelation_max_lag_s = 0;  // 0: every lag of the analysed window
  std::string out_dir;            // created if missing; empty: write nothing
  bool plots = true;              // PNGs via gnuplot (std::runtime_error if gnuplot is missing)
  double v_b = 4e-6 / 60;         // m/s, speed normalisation
  double cluster_separation = -1; // m; < 0: W/4
  double cluster_max_angle = 3.14159265358979323846 / 6;  // rad
};

struct AnalyzeSummary {
  int frames_total = 0, frames_analysed = 0, cells = 0;
  double t_first_s = 0, t_last_s = 0;          // analysed window
  double mean_alignment = 0;                   // mean C over analysed frames
  double mean_speed_over_vb = 0;               // mean over analysed frames with a speed
  int speed_frames = 0;                        // frames that had a speed (velocity or displacement)
  bool speed_from_velocity = false;            // true: Frame::velocity; false: displacements
  double mean_max_cluster_size = 0;            // cells
  double mean_max_cluster_fraction = 0;        // / cells (thesis 4.2 "clustering")
  double mean_clusters = 0;
  double mean_clustered_fraction = 0;
  int rotation_frames = 0;                     // analysed frames with velocities (D77)
  double mean_rotating_fraction = 0;           // cells in rotating aggregates / cells, mean
  int final_rotating_aggregates = 0;           // at the last analysed frame with velocities
  double final_rotating_fraction = 0;
  Stability stability;                         // over the analysed frames
  double stability_minutes = 0;                // mean residence in minutes
  bool autocorrelation_done = false;
  std::string autocorrelation_note;            // why it was skipped, if it was
  DecayTime decay;                             // of C^a
  bool two_cell = false;                       // cells == 2: collision measures filled
  TwoCellCollision collision;                  // first vs last analysed frame
};

// Throws std::runtime_error on unreadable files, an empty analysed window, or missing gnuplot
// (when plots). Per-frame tracked cluster ids: see tracked_cluster_ids.
AnalyzeSummary analyze_trajectory(const std::string& h5_path, const AnalyzeOptions& opt = {});

// Tracked cluster id per cell for every frame of the file (ids[frame][cell], -1 single cells),
// tracked from the first frame: what the renderer puts into Frame::cluster.
std::vector<std::vector<int32_t>> tracked_cluster_ids(const std::string& h5_path,
                                                      const ClusterOptions& opt = {});

// Writes a gnuplot script plotting column `column` (1-based) of csv against column 1 to png_path
// and runs gnuplot (output::run_gnuplot). Throws std::runtime_error("gnuplot not found ...") if
// it is not on PATH.
void plot_csv(const std::string& csv_path, int column, const std::string& xlabel,
              const std::string& ylabel, const std::string& png_path);

}  // namespace myxo::analysis
