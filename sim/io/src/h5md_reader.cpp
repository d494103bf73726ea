// TrajectoryReader: reads myxo H5MD trajectories of every supported format (h5md_layout.hpp).
#include <optional>
#include <stdexcept>
#include <utility>

#include "h5md_layout.hpp"
#include "myxo/h5md.hpp"

namespace myxo {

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
  r.file = h5::open_file(path, H5F_ACC_RDONLY, r.ctx);
  r.fm = h5md::read_meta(r.file.get(), r.ctx);
  r.el = h5md::open_elements(r.file.get(), r.fm, r.ctx);
  r.times = h5::read_column<double>(r.el.position.time, H5T_NATIVE_DOUBLE, r.el.frames, r.ctx);
  r.steps = h5::read_column<int64_t>(r.el.position.step, H5T_NATIVE_INT64, r.el.frames, r.ctx);
  r.ck = h5md::read_checkpoint(r.file.get(), r.fm.meta.cells, r.ctx);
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
  // Only the model's columns of position and velocity (x, y of a 2D run; the stored z is 0).
  const std::vector<hsize_t> xyz{static_cast<hsize_t>(cells * N), static_cast<hsize_t>(m.dims)};
  f.position.resize(cells * N * static_cast<size_t>(m.dims));
  h5::read_row(r.el.position.value, H5T_NATIVE_DOUBLE, xyz, h, f.position.data(), r.ctx);
  f.direction.resize(cells);
  h5::read_row(r.el.direction.value, H5T_NATIVE_INT8, r.el.direction.frame, h, f.direction.data(), r.ctx);
  if (r.el.velocity) {
    f.velocity.resize(f.position.size());
    h5::read_row(r.el.velocity->value, H5T_NATIVE_DOUBLE, xyz, h, f.velocity.data(), r.ctx);
  }
  if (r.el.cluster) {
    f.cluster.resize(cells);
    h5::read_row(r.el.cluster->value, H5T_NATIVE_INT32, r.el.cluster->frame, h, f.cluster.data(), r.ctx);
  }
  if (r.el.segment_energy) {
    f.segment_energy.resize(cells * (N - 1));
    h5::read_row(r.el.segment_energy->value, H5T_NATIVE_DOUBLE, r.el.segment_energy->frame, h,
                 f.segment_energy.data(), r.ctx);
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
