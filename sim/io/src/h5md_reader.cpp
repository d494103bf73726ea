// TrajectoryReader: reads myxo H5MD trajectories of every supported format (h5md_layout.hpp).
// It trusts the file no further than its storage (docs/FORMAT.md "Reader limits"): the
// parameters, every dataset's rank, type and extent are checked against each other and against
// the allocated storage before anything is allocated, and every value read is checked.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "h5md_layout.hpp"
#include "hdf5_inspect.hpp"
#include "myxo/h5md.hpp"

namespace myxo {

namespace {

std::string num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

// The parameters: counts, dimension, width and box within the reader's limits.
void check_meta(const TrajectoryMeta& m, const h5::Ctx& ctx) {
  using L = TrajectoryLimits;
  if (m.cells > L::kMaxCells)
    ctx.bad_format("parameters/cells " + std::to_string(m.cells) + " is out of range; allowed: 1 to " +
                   std::to_string(L::kMaxCells));
  if (m.N > L::kMaxN)
    ctx.bad_format("parameters/N " + std::to_string(m.N) + " is out of range; allowed: 1 to " + std::to_string(L::kMaxN));
  const double frame_bytes = static_cast<double>(m.cells) * m.N * 3 * sizeof(double);
  if (frame_bytes > L::kMaxFrameBytes)
    ctx.bad_format("parameters/cells x parameters/N = " + std::to_string(static_cast<long long>(m.cells) * m.N) +
                   " particles need " + num(frame_bytes) + " bytes per frame; allowed: at most " +
                   num(L::kMaxFrameBytes));
  if (!(m.width > 0 && m.width <= L::kMaxWidth))
    ctx.bad_format("parameters/width " + num(m.width) + " m is out of range; allowed: > 0 and <= " + num(L::kMaxWidth) +
                   " m");
  for (int d = 0; d < 3; ++d) {
    const double b = m.box[d];
    const bool used = m.periodic && d < m.dims;
    if (!(b >= 0 && b <= L::kMaxBox) || (used && !(b > 0)) || b > L::kMaxBoxPerWidth * m.width)
      ctx.bad_format("parameters/box[" + std::to_string(d) + "] " + num(b) + " m is out of range; allowed: " +
                     (used ? "> 0" : ">= 0 (0: unused)") + " and <= " + num(L::kMaxBox) + " m and <= " +
                     num(L::kMaxBoxPerWidth) + " x parameters/width");
  }
}

// Ranks, element types and extents of one element against the storage the file holds.
void check_series(const h5md::Series& s, hsize_t frames, const h5::Ctx& ctx) {
  const std::pair<const char*, const h5::Id*> parts[] = {{"value", &s.value}, {"step", &s.step}, {"time", &s.time}};
  for (const auto& [part, id] : parts) {
    const std::string name = s.name + "/" + part;
    const H5T_class_t c = h5::type_class(*id, ctx);
    if (c != H5T_INTEGER && c != H5T_FLOAT) ctx.bad_format(name + " is not numeric");
    if (id != &s.value && h5::shape(*id, ctx).size() != 1) ctx.bad_format(name + " must be 1-dimensional (one per frame)");
    const hsize_t stored = h5::stored_rows(*id, ctx);
    if (stored < frames)
      ctx.bad_format(name + " has " + std::to_string(h5::rows(*id, ctx)) + " frames but the file stores only " +
                     std::to_string(stored) + " of them");
  }
}

// Frame times finite and strictly increasing, steps >= 0.
void check_times(const std::vector<double>& t, const std::vector<int64_t>& steps, const h5::Ctx& ctx) {
  const std::string name = std::string(h5md::kPosition);
  for (size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i]) || (i > 0 && !(t[i] > t[i - 1])))
      ctx.bad_format(name + "/time: frame " + std::to_string(i) + " has time " + num(t[i]) +
                     " s; allowed: finite and greater than the frame before");
    if (steps[i] < 0)
      ctx.bad_format(name + "/step: frame " + std::to_string(i) + " has step " + std::to_string(steps[i]) +
                     "; allowed: >= 0");
  }
}

template <class T, class Ok>
void check_values(const std::vector<T>& v, const Ok& ok, const char* element, int frame, const char* allowed,
                  const h5::Ctx& ctx) {
  for (size_t i = 0; i < v.size(); ++i)
    if (!ok(v[i]))
      ctx.bad_format(std::string(element) + "/value: frame " + std::to_string(frame) + " holds " +
                     num(static_cast<double>(v[i])) + " at element " + std::to_string(i) + "; allowed: " + allowed);
}

}  // namespace

struct TrajectoryReader::Impl {
  h5::Ctx ctx;
  h5md::FileMeta fm;
  h5::Id file;  // declared before the elements: closed last
  h5md::Elements el;
  std::vector<double> times;
  std::vector<int64_t> steps;
  std::optional<Checkpoint> ck;  // only if it belongs to a complete frame
  int ck_frame = -1;
};

TrajectoryReader::TrajectoryReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  Impl& r = *impl_;
  r.ctx = h5md::make_ctx(path);
  h5::QuietErrors quiet;
  // A truncated file (D52): opened from memory, padded with zeros to its stored end; only the
  // frames whose storage lies wholly inside the real bytes count, and there is no checkpoint.
  std::optional<h5::TruncatedImage> cut = h5::truncated_image(path, TrajectoryLimits::kMaxTruncatedBytes,
                                                                   TrajectoryLimits::kMaxTruncatedLost, r.ctx);
  r.file = cut ? h5::open_image(cut->bytes, r.ctx) : h5::open_file(path, H5F_ACC_RDONLY, r.ctx);
  if (cut) cut->bytes = {};
  r.fm = h5md::read_meta(r.file.get(), r.ctx);
  check_meta(r.fm.meta, r.ctx);
  r.el = h5md::open_elements(r.file.get(), r.fm, r.ctx);
  for (const h5md::Series* s : r.el.all()) check_series(*s, r.el.frames, r.ctx);
  if (cut)
    for (const h5md::Series* s : r.el.all())
      for (const h5::Id* d : {&s->value, &s->step, &s->time})
        r.el.frames = std::min(r.el.frames, h5::rows_before(*d, cut->real_size, r.ctx));
  if (r.el.frames > static_cast<hsize_t>(TrajectoryLimits::kMaxFrames))
    r.ctx.bad_format(std::to_string(r.el.frames) + " frames; allowed: at most " +
                     std::to_string(TrajectoryLimits::kMaxFrames));
  r.times = h5::read_column<double>(r.el.position.time, H5T_NATIVE_DOUBLE, r.el.frames, r.ctx);
  r.steps = h5::read_column<int64_t>(r.el.position.step, H5T_NATIVE_INT64, r.el.frames, r.ctx);
  check_times(r.times, r.steps, r.ctx);
  if (!cut) r.ck = h5md::read_checkpoint(r.file.get(), r.fm.meta.cells, r.ctx);
  if (r.ck) r.ck_frame = h5md::find_frame(r.times, r.steps, r.el.frames, *r.ck);
  if (r.ck_frame < 0) r.ck.reset();
}

TrajectoryReader::~TrajectoryReader() = default;
TrajectoryReader::TrajectoryReader(TrajectoryReader&&) noexcept = default;
TrajectoryReader& TrajectoryReader::operator=(TrajectoryReader&&) noexcept = default;

const TrajectoryMeta& TrajectoryReader::meta() const { return impl_->fm.meta; }
int TrajectoryReader::dimension() const { return impl_->fm.meta.dims; }
int TrajectoryReader::format() const { return impl_->fm.format; }
int TrajectoryReader::frames() const { return static_cast<int>(impl_->el.frames); }
std::vector<double> TrajectoryReader::times() const { return impl_->times; }
std::vector<int64_t> TrajectoryReader::steps() const { return impl_->steps; }

Frame TrajectoryReader::read(int index) const {
  const Impl& r = *impl_;
  const int n = frames();
  const int i = index < 0 ? n + index : index;
  if (i < 0 || i >= n)
    throw std::out_of_range(r.ctx.path + ": frame " + std::to_string(index) + " out of range (" +
                            std::to_string(n) + " frames)");
  h5::QuietErrors quiet;
  const TrajectoryMeta& m = r.fm.meta;
  Frame f;
  f.time = r.times[static_cast<size_t>(i)];
  f.N = m.N;
  f.dims = m.dims;
  f.periodic = m.periodic;
  for (int d = 0; d < 3; ++d) f.box[d] = m.box[d];
  f.width = m.width;
  const size_t cells = static_cast<size_t>(m.cells), N = static_cast<size_t>(m.N);
  const hsize_t h = static_cast<hsize_t>(i);
  const auto finite = [](double x) { return std::isfinite(x); };
  // Only the model's columns of position and velocity (x, y of a 2D run; the stored z is 0).
  const std::vector<hsize_t> xyz{static_cast<hsize_t>(cells * N), static_cast<hsize_t>(m.dims)};
  f.position.resize(cells * N * static_cast<size_t>(m.dims));
  h5::read_row(r.el.position.value, H5T_NATIVE_DOUBLE, xyz, h, f.position.data(), r.ctx);
  check_values(f.position, finite, h5md::kPosition, i, "finite", r.ctx);
  f.direction.resize(cells);
  h5::read_row(r.el.direction.value, H5T_NATIVE_INT8, r.el.direction.frame, h, f.direction.data(), r.ctx);
  check_values(f.direction, [](int8_t k) { return k == 1 || k == -1; }, h5md::kDirection, i, "+1 or -1", r.ctx);
  if (r.el.velocity) {
    f.velocity.resize(f.position.size());
    h5::read_row(r.el.velocity->value, H5T_NATIVE_DOUBLE, xyz, h, f.velocity.data(), r.ctx);
    check_values(f.velocity, finite, h5md::kVelocity, i, "finite", r.ctx);
  }
  if (r.el.cluster) {
    f.cluster.resize(cells);
    h5::read_row(r.el.cluster->value, H5T_NATIVE_INT32, r.el.cluster->frame, h, f.cluster.data(), r.ctx);
    check_values(f.cluster, [](int32_t c) { return c >= -1; }, h5md::kCluster, i, ">= -1", r.ctx);
  }
  if (r.el.segment_energy) {
    f.segment_energy.resize(cells * (N - 1));
    h5::read_row(r.el.segment_energy->value, H5T_NATIVE_DOUBLE, r.el.segment_energy->frame, h,
                 f.segment_energy.data(), r.ctx);
    check_values(f.segment_energy, finite, h5md::kSegmentEnergy, i, "finite", r.ctx);
  }
  return f;
}

bool TrajectoryReader::has_checkpoint() const { return impl_->ck.has_value(); }
Checkpoint TrajectoryReader::checkpoint() const {
  if (!impl_->ck) throw std::runtime_error(impl_->ctx.path + ": no checkpoint for a complete frame");
  return *impl_->ck;
}
int TrajectoryReader::checkpoint_frame() const {
  if (!impl_->ck) throw std::runtime_error(impl_->ctx.path + ": no checkpoint for a complete frame");
  return impl_->ck_frame;
}

}  // namespace myxo
