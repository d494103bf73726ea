// TrajectoryWriter: appends frames to a myxo H5MD trajectory (layout: h5md_layout.hpp, docs/FORMAT.md).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "h5md_layout.hpp"
#include "myxo/h5md.hpp"

namespace myxo {

using h5::Id;
using h5md::Series;

struct TrajectoryWriter::Impl {
  h5::Ctx ctx;
  TrajectoryMeta meta;
  int format = h5md::kFormatVersion;  // an appended file keeps its own
  Id file;  // declared first: destroyed last
  h5md::Elements el;
  std::vector<double> edges;  // the per-frame box/edges value (periodic, format 2)
  std::vector<double> pad;    // positions or velocities widened to the stored columns
  hsize_t n = 0;           // frames in the file
  double last_time = 0;    // time of frame n-1
  bool open = false;
  hsize_t reserved = 0;    // bytes reserved around the file's end (h5::reserve), freed at close
  hsize_t grown = 0;       // the largest growth of the file in one frame so far
  hsize_t size = 0;        // the file's size after the last flush

  // Space for the next frame, reserved before anything of it is written: a full disk stops the
  // run here with every earlier frame readable, not in H5Fflush with a broken file. Four frames'
  // raw bytes (all optional fields counted), twice the largest growth seen, and 128 KiB for
  // HDF5's metadata (B-tree nodes, new chunks of the 256-row step/time/edges datasets).
  void reserve_next(const char* what, bool creating = false) {
    const hsize_t cells = static_cast<hsize_t>(meta.cells), N = static_cast<hsize_t>(meta.N);
    const hsize_t raw = 8 * cells * N * 3 * 2 + 5 * cells + 8 * cells * N + 72 + 6 * 16;
    reserved = std::max<hsize_t>({4 * raw + (hsize_t{128} << 10), 2 * grown, reserved});
    const int err = h5::reserve(file, reserved, ctx);
    if (err == 0) return;
    std::ostringstream m;
    m << "no space left on its file system for " << what << " (" << (reserved >> 10)
      << " KiB could not be reserved: " << std::error_code(err, std::generic_category()).message() << "); ";
    if (creating)
      m << "nothing written, the file removed";
    else
      m << "the file holds " << n << " frame" << (n == 1 ? "" : "s") << ", all readable";
    ctx.fail(m.str());
  }

  void flushed() {
    hsize_t now = 0;
    if (H5Fget_filesize(file.get(), &now) >= 0) {
      if (now > size) grown = std::max(grown, now - size);
      size = now;
    }
  }

  void close() {
    if (!open) return;
    open = false;
    h5::QuietErrors quiet;
    herr_t rc = H5Fflush(file.get(), H5F_SCOPE_GLOBAL);
    el = h5md::Elements{};
    herr_t rc2 = H5Fclose(file.release());
    if (reserved > 0) h5::release_reserve(ctx.path, 2 * reserved);
    if (rc < 0 || rc2 < 0) ctx.fail_h5("cannot close trajectory");
  }

  // Optional element `name` for field `present`: created at the first frame, then required.
  void optional_series(std::optional<Series>& s, bool present, const char* name, const char* field, hid_t ftype,
                       hid_t mtype, std::vector<hsize_t> frame, const char* unit, double t) {
    if (n == 0) {  // the first frame decides which optional fields the file has
      if (s) {
        s.reset();
        h5::remove(file.get(), name, ctx);
      }
      if (present) s = h5md::create_series(file.get(), name, ftype, mtype, std::move(frame), unit, 1, ctx);
      return;
    }
    if (present != s.has_value()) {
      std::ostringstream m;
      m << "frame at t=" << t << " s " << (present ? "has " : "lacks ") << field << " but the file's frames "
        << (present ? "do not store it" : "store it") << " (the first frame decides)";
      ctx.fail(m.str());
    }
  }

  void check(const Frame& f, int64_t step, const Checkpoint* ck) const {
    const size_t cells = static_cast<size_t>(meta.cells), N = static_cast<size_t>(meta.N),
                 dims = static_cast<size_t>(meta.dims);
    std::ostringstream at;
    at << "frame at t=" << f.time << " s: ";
    auto bad = [&](const std::string& what) { ctx.fail(at.str() + what); };
    if (f.N != meta.N) bad("N=" + std::to_string(f.N) + " but the file has N=" + std::to_string(meta.N));
    if (f.dims != meta.dims) bad("dims=" + std::to_string(f.dims) + " but the file has " + std::to_string(meta.dims));
    if (f.position.size() != cells * N * dims)
      bad("position has " + std::to_string(f.position.size()) + " values, expected cells*N*dims=" +
          std::to_string(cells * N * dims));
    if (f.direction.size() != cells)
      bad("direction has " + std::to_string(f.direction.size()) + " values, expected cells=" + std::to_string(cells));
    if (f.periodic != meta.periodic) bad("periodic flag differs from the file's");
    if (meta.periodic)
      for (size_t d = 0; d < dims; ++d)
        if (f.box[d] != meta.box[d]) bad("box differs from the file's");
    if (f.width != meta.width) bad("width differs from the file's");
    if (!f.velocity.empty() && f.velocity.size() != f.position.size())
      bad("velocity has " + std::to_string(f.velocity.size()) + " values, expected " + std::to_string(f.position.size()));
    if (!f.cluster.empty() && f.cluster.size() != cells)
      bad("cluster has " + std::to_string(f.cluster.size()) + " values, expected " + std::to_string(cells));
    if (!f.segment_energy.empty() && f.segment_energy.size() != cells * (N - 1))
      bad("segment_energy has " + std::to_string(f.segment_energy.size()) + " values, expected cells*(N-1)=" +
          std::to_string(cells * (N - 1)));
    if (!std::isfinite(f.time)) bad("time is not finite");
    if (n > 0 && !(f.time > last_time)) {
      std::ostringstream m;
      m << "time must increase (last frame at t=" << last_time << " s)";
      bad(m.str());
    }
    if (ck) {
      if (ck->time != f.time || ck->step != step) bad("checkpoint time/step differ from the frame's");
      if (ck->t_last_reversal.size() != cells || ck->T_R.size() != cells)
        bad("checkpoint t_last_reversal and T_R need one value per cell");
    }
  }

  // `xy` (dims columns) as stored: itself, or copied into `pad` with z = 0.
  const double* widened(const std::vector<double>& xy) {
    const size_t have = static_cast<size_t>(meta.dims), want = static_cast<size_t>(h5md::stored_dims(format, meta));
    if (have == want) return xy.data();
    const size_t rows = xy.size() / have;
    pad.assign(rows * want, 0.0);
    for (size_t r = 0; r < rows; ++r)
      for (size_t d = 0; d < have; ++d) pad[r * want + d] = xy[r * have + d];
    return pad.data();
  }

  void write(const Frame& f, int64_t step, const Checkpoint* ck) {
    if (!open) ctx.fail("write() after close()");
    h5::QuietErrors quiet;
    check(f, step, ck);
    reserve_next("the next frame");
    const hsize_t cells = static_cast<hsize_t>(meta.cells), seg = cells * static_cast<hsize_t>(meta.N - 1);
    optional_series(el.velocity, !f.velocity.empty(), h5md::kVelocity, "velocity", H5T_IEEE_F64LE,
                    H5T_NATIVE_DOUBLE, h5md::particle_frame(meta, format), "m s-1", f.time);
    optional_series(el.cluster, !f.cluster.empty(), h5md::kCluster, "cluster", H5T_STD_I32LE, H5T_NATIVE_INT32,
                    {cells}, nullptr, f.time);
    optional_series(el.segment_energy, !f.segment_energy.empty() && seg > 0, h5md::kSegmentEnergy,
                    "segment_energy", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {seg}, "J", f.time);

    // Values first, then steps, then times: a frame counts only once all three exist everywhere.
    // Position and velocity are written one at a time: they may share the `pad` buffer.
    h5::write_row(el.position.value, H5T_NATIVE_DOUBLE, el.position.frame, n, widened(f.position), ctx);
    if (el.velocity)
      h5::write_row(el.velocity->value, H5T_NATIVE_DOUBLE, el.velocity->frame, n, widened(f.velocity), ctx);
    h5::write_row(el.direction.value, H5T_NATIVE_INT8, el.direction.frame, n, f.direction.data(), ctx);
    if (el.cluster) h5::write_row(el.cluster->value, H5T_NATIVE_INT32, el.cluster->frame, n, f.cluster.data(), ctx);
    if (el.segment_energy)
      h5::write_row(el.segment_energy->value, H5T_NATIVE_DOUBLE, el.segment_energy->frame, n,
                    f.segment_energy.data(), ctx);
    if (el.edges) h5::write_row(el.edges->value, H5T_NATIVE_DOUBLE, el.edges->frame, n, edges.data(), ctx);
    const auto all = el.all();
    for (Series* s : all) h5::write_row(s->step, H5T_NATIVE_INT64, {}, n, &step, ctx);
    for (Series* s : all) h5::write_row(s->time, H5T_NATIVE_DOUBLE, {}, n, &f.time, ctx);
    if (ck) h5md::write_checkpoint(file.get(), *ck, meta.cells, ctx);
    h5::flush(file, ctx);
    flushed();
    ++n;
    last_time = f.time;
  }
};

TrajectoryWriter::TrajectoryWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

TrajectoryWriter::TrajectoryWriter(const std::string& path, const TrajectoryMeta& meta, bool overwrite)
    : impl_(std::make_unique<Impl>()) {
  Impl& w = *impl_;
  w.ctx = h5md::make_ctx(path);
  w.meta = meta;
  h5md::validate_meta(meta, w.ctx);
  std::error_code ec;
  if (!overwrite && std::filesystem::exists(path, ec)) w.ctx.fail("file exists (overwrite=false)");
  h5::QuietErrors quiet;
  w.file = h5::create_file(path, overwrite, w.ctx);
  try {
    w.reserve_next("a new trajectory", true);
  } catch (const std::exception&) {  // nothing but HDF5's superblock written: remove the file
    (void)H5Fclose(w.file.release());
    std::filesystem::remove(path, ec);
    throw;
  }
  const hid_t f = w.file.get();
  h5md::write_meta(f, meta, w.ctx);
  // Positions carry no `unit` attribute: MDAnalysis refuses "m" (docs/FORMAT.md); they are in m.
  w.el.position = h5md::create_series(f, h5md::kPosition, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                                      h5md::particle_frame(meta, w.format), nullptr, 1, w.ctx);
  w.el.direction = h5md::create_series(f, h5md::kDirection, H5T_STD_I8LE, H5T_NATIVE_INT8,
                                       {static_cast<hsize_t>(meta.cells)}, nullptr, 1, w.ctx);
  if (meta.periodic) {
    w.el.edges = h5md::create_series(f, h5md::kEdges, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3, 3}, "m", 256, w.ctx);
    w.edges = h5md::edge_matrix(meta);
  }
  h5::flush(w.file, w.ctx);
  w.flushed();
  w.open = true;
}

TrajectoryWriter TrajectoryWriter::append(const std::string& path, double after_time) {
  auto impl = std::make_unique<Impl>();
  Impl& w = *impl;
  w.ctx = h5md::make_ctx(path);
  if (std::isnan(after_time)) w.ctx.fail("append: after_time is NaN");
  h5::QuietErrors quiet;
  w.file = h5::open_file(path, H5F_ACC_RDWR, w.ctx);
  const hid_t f = w.file.get();
  const h5md::FileMeta fm = h5md::read_meta(f, w.ctx);
  w.meta = fm.meta;
  w.format = fm.format;
  w.el = h5md::open_elements(f, fm, w.ctx);
  if (w.el.edges) w.edges = h5md::edge_matrix(w.meta);
  // Keep the leading frames with time <= after_time (times increase).
  const hsize_t frames = w.el.frames;
  auto times = h5::read_column<double>(w.el.position.time, H5T_NATIVE_DOUBLE, frames, w.ctx);
  auto steps = h5::read_column<int64_t>(w.el.position.step, H5T_NATIVE_INT64, frames, w.ctx);
  hsize_t keep = 0;
  while (keep < frames && times[keep] <= after_time) ++keep;
  for (Series* s : w.el.all()) h5md::truncate_series(*s, keep, w.ctx);
  w.el.frames = keep;
  // The checkpoint is valid only while its frame is in the file.
  if (h5::exists(f, h5md::kCheckpoint)) {
    auto ck = h5md::read_checkpoint(f, w.meta.cells, w.ctx);
    if (!ck || h5md::find_frame(times, steps, keep, *ck) < 0) h5::remove(f, h5md::kCheckpoint, w.ctx);
  }
  w.n = keep;
  w.last_time = keep ? times[keep - 1] : 0.0;
  w.reserve_next("a resumed run");
  h5::flush(w.file, w.ctx);
  w.flushed();
  w.open = true;
  return TrajectoryWriter(std::move(impl));
}

TrajectoryWriter TrajectoryWriter::append(const std::string& path, double after_time, const TrajectoryMeta& expected) {
  TrajectoryWriter w = append(path, after_time);
  const TrajectoryMeta& m = w.meta();
  bool same = m.cells == expected.cells && m.N == expected.N && m.dims == expected.dims &&
              m.periodic == expected.periodic;
  for (int d = 0; same && d < 3; ++d) same = m.box[d] == expected.box[d];
  if (!same) {
    std::ostringstream s;
    s << path << ": append: file has cells=" << m.cells << " N=" << m.N << " dims=" << m.dims
      << " periodic=" << m.periodic << " box=(" << m.box[0] << "," << m.box[1] << "," << m.box[2]
      << "), run has cells=" << expected.cells << " N=" << expected.N << " dims=" << expected.dims
      << " periodic=" << expected.periodic << " box=(" << expected.box[0] << "," << expected.box[1] << ","
      << expected.box[2] << ")";
    throw std::runtime_error(s.str());
  }
  return w;
}

void TrajectoryWriter::write(const Frame& f, int64_t step, const Checkpoint* ck) {
  if (!impl_) throw std::logic_error("TrajectoryWriter: moved-from");
  impl_->write(f, step, ck);
}
const TrajectoryMeta& TrajectoryWriter::meta() const { return impl_->meta; }
int TrajectoryWriter::frames() const { return static_cast<int>(impl_->n); }
int TrajectoryWriter::format() const { return impl_->format; }
void TrajectoryWriter::close() {
  if (impl_) impl_->close();
}
TrajectoryWriter::~TrajectoryWriter() {
  try {
    close();
  } catch (...) {  // destructors must not throw; call close() to see errors
  }
}
TrajectoryWriter::TrajectoryWriter(TrajectoryWriter&&) noexcept = default;
TrajectoryWriter& TrajectoryWriter::operator=(TrajectoryWriter&& o) noexcept {
  if (this != &o) {
    try {
      close();
    } catch (...) {
    }
    impl_ = std::move(o.impl_);
  }
  return *this;
}

}  // namespace myxo
