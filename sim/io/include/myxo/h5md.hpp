#pragma once
// Trajectory files in H5MD 1.1 layout (HDF5). See docs/FORMAT.md for every path.
// One writer appends frames and flushes after each, so a killed process leaves a
// file that reads up to its last complete frame. Units: SI throughout.
// Files store 3 columns per particle (z = 0 for a 2D run) so that MDAnalysis and VMD open
// them; read() returns the model's `dims` columns, bit-exact. Older (format 1, 2-column)
// files are still read and appended to in their own layout.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "myxo/frame.hpp"

namespace myxo {

struct TrajectoryMeta {         // written once, at creation
  int cells = 0, N = 0, dims = 2;  // dims: the model's dimension (2, or 3 for a future 3D state)
  bool periodic = false; double box[3] = {0, 0, 0}; double width = 0.5e-6;
  std::string scenario_text;    // the scenario TOML as run (after overrides)
  std::string parameters_json;  // resolved SI parameters as JSON
  std::string creator = "myxo", creator_version = "0.1.0";
};

struct Checkpoint {             // everything needed to resume exactly; overwritten at each frame
  double time = 0; int64_t step = 0; double next_step_size = 0; uint64_t rng_state = 0;
  std::vector<double> t_last_reversal, T_R;  // per cell
  // positions and directions come from the frame with the same time and step (the last one written)
};

class TrajectoryWriter {
 public:
  // Create a new file. If it exists: replaced when overwrite, else std::runtime_error.
  TrajectoryWriter(const std::string& path, const TrajectoryMeta&, bool overwrite = true);
  // Open an existing file written by this class, drop frames with time > after_time (and the
  // checkpoint if its frame was dropped), continue appending. Incomplete trailing frames of a
  // killed run are dropped too.
  static TrajectoryWriter append(const std::string& path, double after_time);
  // Same, and additionally check that the file's cells, N, dims, periodic, box match `expected`.
  static TrajectoryWriter append(const std::string& path, double after_time, const TrajectoryMeta& expected);

  // Append one frame (value datasets before step/time), then the checkpoint if given, then H5Fflush.
  // The frame must match the meta (cells, N, dims, periodic, box, width) and carry the same
  // optional fields as the first frame of the file. ck->time/step must equal f.time/step.
  void write(const Frame& f, int64_t step, const Checkpoint* ck = nullptr);
  const TrajectoryMeta& meta() const;
  int frames() const;           // frames in the file so far
  int format() const;           // /parameters@myxo_format of the file (append keeps an older file's)
  void close();                 // idempotent; write() after close() throws
  ~TrajectoryWriter();
  TrajectoryWriter(TrajectoryWriter&&) noexcept;
  TrajectoryWriter& operator=(TrajectoryWriter&&) noexcept;
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;

 private:
  struct Impl;
  explicit TrajectoryWriter(std::unique_ptr<Impl>);
  std::unique_ptr<Impl> impl_;
};

// What TrajectoryReader accepts (docs/FORMAT.md "Reader limits"); a file outside them is
// refused with "<path>: not an H5MD myxo trajectory: <dataset> ...; allowed: ...". Every value
// read must be finite (times also strictly increasing), directions +1 or -1, clusters >= -1.
struct TrajectoryLimits {
  static constexpr int kMaxCells = 1000000;           // as the scenario key init.cells
  static constexpr int kMaxN = 1000;                  // particles per cell (cell.particles: <= 100)
  static constexpr double kMaxFrameBytes = 1 << 30;   // cells x N x 3 doubles read per frame
  static constexpr long long kMaxFrames = 10000000;   // the scenario allows 10^6 frames per run
  static constexpr double kMaxWidth = 1e-3;           // m
  static constexpr double kMaxBox = 1.0;              // m, each edge
  static constexpr double kMaxBoxPerWidth = 1e5;      // box edge / width (analysis grids scale with it)
  // A truncated file is read into memory (HDF5 copies it twice more): at most 256 MiB, of which
  // at most 64 MiB lost.
  static constexpr unsigned long long kMaxTruncatedBytes = 1ULL << 28;
  static constexpr unsigned long long kMaxTruncatedLost = 1ULL << 26;
};

class TrajectoryReader {
 public:
  // Throws std::runtime_error("<path>: not an H5MD myxo trajectory: ...") or "<path>: cannot open: ...".
  explicit TrajectoryReader(const std::string& path);
  const TrajectoryMeta& meta() const;
  int dimension() const;               // the run's dimension, 2 or 3 (= meta().dims; read() gives that many columns)
  int format() const;                  // /parameters@myxo_format: 1 (2D columns) or 2 (3 columns)
  int frames() const;                  // number of complete frames (min over all dataset lengths)
  std::vector<double> times() const;   // s, one per complete frame
  std::vector<int64_t> steps() const;  // integration step, one per complete frame
  Frame read(int index) const;         // index -1: last; includes optional fields that were stored
  // True when a checkpoint exists and belongs to a complete frame (same step and time); normally
  // the last one. To resume: ck = checkpoint(); f = read(checkpoint_frame());
  // TrajectoryWriter::append(path, ck.time) then continues from f and ck.
  bool has_checkpoint() const;
  Checkpoint checkpoint() const;       // throws if !has_checkpoint()
  int checkpoint_frame() const;        // index of the checkpoint's frame; throws if !has_checkpoint()
  ~TrajectoryReader();
  TrajectoryReader(TrajectoryReader&&) noexcept;
  TrajectoryReader& operator=(TrajectoryReader&&) noexcept;
  TrajectoryReader(const TrajectoryReader&) = delete;
  TrajectoryReader& operator=(const TrajectoryReader&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace myxo
