#pragma once
// What myxo's trajectory files contain (docs/FORMAT.md), shared by the writer and the reader:
// paths, the H5MD time-dependent element, meta data, checkpoint. Private to myxo_io.
#include <optional>
#include <string>
#include <vector>

#include "hdf5.hpp"
#include "myxo/h5md.hpp"

namespace myxo::h5md {

// /parameters@myxo_format. 1: positions/velocities stored with `dims` (2) columns, box of
// dimension 2 with fixed edges. 2: always 3 columns (z = 0 for 2D runs), box of dimension 3 with
// time-dependent 3x3 edges, the model's dimension in /parameters/dimension.
constexpr int kFormatVersion = 2;
constexpr int kOldestFormat = 1;

inline constexpr const char* kPosition = "particles/cells/position";
inline constexpr const char* kVelocity = "particles/cells/velocity";
inline constexpr const char* kBox = "particles/cells/box";
inline constexpr const char* kEdges = "particles/cells/box/edges";
inline constexpr const char* kDirection = "observables/direction";
inline constexpr const char* kCluster = "observables/cluster";
inline constexpr const char* kSegmentEnergy = "observables/segment_energy";
inline constexpr const char* kCheckpoint = "checkpoint";

h5::Ctx make_ctx(const std::string& path);  // errors say "not an H5MD myxo trajectory"

// An H5MD time-dependent element: group with value[frames][...], step[frames], time[frames].
struct Series {
  std::string name;            // path below the file root, e.g. "particles/cells/position"
  h5::Id group, value, step, time;
  std::vector<hsize_t> frame;  // stored shape of one frame of `value`
  hid_t mem_type = H5I_INVALID_HID;  // native memory type of `value`
};
// `value` gets `chunk_rows` frames per chunk (step/time: 256); `unit` may be null.
Series create_series(hid_t file, const std::string& name, hid_t file_type, hid_t mem_type,
                     std::vector<hsize_t> frame, const char* unit, hsize_t chunk_rows, const h5::Ctx& ctx);
// Opens an existing element; bad_format unless one frame of `value` has shape `frame`.
Series open_series(hid_t file, const std::string& name, hid_t mem_type, std::vector<hsize_t> frame,
                   const h5::Ctx& ctx);
hsize_t series_length(const Series& s, const h5::Ctx& ctx);  // min over value, step, time
void truncate_series(Series& s, hsize_t n, const h5::Ctx& ctx);

// Columns stored per particle: format 1 stores the model's dims, format 2 always 3.
int stored_dims(int format, const TrajectoryMeta& m);
std::vector<hsize_t> particle_frame(const TrajectoryMeta& m, int format);  // {cells*N, stored_dims}
// The 3x3 box edge matrix (row-major, diagonal) of format 2: the box, and for a 2D run the cell
// width as z edge (MDAnalysis needs three positive edges).
std::vector<double> edge_matrix(const TrajectoryMeta& m);

void validate_meta(const TrajectoryMeta& m, const h5::Ctx& ctx);
void write_meta(hid_t file, const TrajectoryMeta& m, const h5::Ctx& ctx);  // format kFormatVersion
struct FileMeta {
  TrajectoryMeta meta;
  int format = 0;
};
FileMeta read_meta(hid_t file, const h5::Ctx& ctx);  // formats kOldestFormat..kFormatVersion

// The elements of an existing file and its complete-frame count.
struct Elements {
  Series position, direction;
  std::optional<Series> velocity, cluster, segment_energy, edges;
  hsize_t frames = 0;  // min over all value, step, time lengths
  std::vector<Series*> all();  // present elements, position first
};
Elements open_elements(hid_t file, const FileMeta& fm, const h5::Ctx& ctx);

void write_checkpoint(hid_t file, const Checkpoint& ck, int cells, const h5::Ctx& ctx);
std::optional<Checkpoint> read_checkpoint(hid_t file, int cells, const h5::Ctx& ctx);  // nullopt: absent/incomplete
// Index of the frame (among the first n) that checkpoint `ck` belongs to, or -1.
int find_frame(const std::vector<double>& times, const std::vector<int64_t>& steps, hsize_t n, const Checkpoint& ck);

}  // namespace myxo::h5md
