// The layout of myxo's H5MD trajectory files (docs/FORMAT.md), shared by writer and reader.
#include "h5md_layout.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace myxo::h5md {

using h5::Ctx;
using h5::Id;

Ctx make_ctx(const std::string& path) {
  Ctx ctx;
  ctx.path = path;
  ctx.bad_format_prefix = "not an H5MD myxo trajectory";
  return ctx;
}

// ---------------------------------------------------------------- time-dependent elements

Series create_series(hid_t file, const std::string& name, hid_t file_type, hid_t mem_type,
                     std::vector<hsize_t> frame, const char* unit, hsize_t chunk_rows, const Ctx& ctx) {
  Series s;
  s.name = name;
  s.frame = std::move(frame);
  s.mem_type = mem_type;
  s.group = h5::create_group(file, name, ctx);
  s.value = h5::create_rows(s.group.get(), "value", file_type, s.frame, chunk_rows, ctx);
  if (unit) h5::write_attr(s.value.get(), "unit", unit, ctx);
  s.step = h5::create_rows(s.group.get(), "step", H5T_STD_I64LE, {}, 256, ctx);
  s.time = h5::create_rows(s.group.get(), "time", H5T_IEEE_F64LE, {}, 256, ctx);
  h5::write_attr(s.time.get(), "unit", "s", ctx);
  return s;
}

Series open_series(hid_t file, const std::string& name, hid_t mem_type, std::vector<hsize_t> frame, const Ctx& ctx) {
  Series s;
  s.name = name;
  s.frame = std::move(frame);
  s.mem_type = mem_type;
  for (const char* part : {"value", "step", "time"})
    if (!h5::exists(file, name + "/" + part)) ctx.bad_format("missing dataset " + name + "/" + part);
  s.group = h5::open_group(file, name, ctx);
  s.value = h5::open_dataset(s.group.get(), "value", ctx);
  s.step = h5::open_dataset(s.group.get(), "step", ctx);
  s.time = h5::open_dataset(s.group.get(), "time", ctx);
  const auto dims = h5::shape(s.value, ctx);
  if (dims.size() != s.frame.size() + 1 || !std::equal(s.frame.begin(), s.frame.end(), dims.begin() + 1)) {
    std::ostringstream m;
    m << name << "/value has shape (";
    for (size_t i = 0; i < dims.size(); ++i) m << (i ? "," : "") << dims[i];
    m << "), expected (frames";
    for (auto d : s.frame) m << "," << d;
    m << ")";
    ctx.bad_format(m.str());
  }
  return s;
}

hsize_t series_length(const Series& s, const Ctx& ctx) {
  return std::min({h5::rows(s.value, ctx), h5::rows(s.step, ctx), h5::rows(s.time, ctx)});
}

void truncate_series(Series& s, hsize_t n, const Ctx& ctx) {
  for (const Id* d : {&s.value, &s.step, &s.time}) h5::set_rows(*d, n, ctx);
}

// ---------------------------------------------------------------- meta

int stored_dims(int format, const TrajectoryMeta& m) { return format == 1 ? m.dims : 3; }

std::vector<hsize_t> particle_frame(const TrajectoryMeta& m, int format) {
  return {static_cast<hsize_t>(m.cells) * static_cast<hsize_t>(m.N), static_cast<hsize_t>(stored_dims(format, m))};
}

std::vector<double> edge_matrix(const TrajectoryMeta& m) {
  std::vector<double> e(9, 0.0);
  e[0] = m.box[0];
  e[4] = m.box[1];
  e[8] = m.dims == 3 ? m.box[2] : m.width;
  return e;
}

void validate_meta(const TrajectoryMeta& m, const Ctx& ctx) {
  if (m.cells < 1) ctx.fail("TrajectoryMeta.cells must be >= 1");
  if (m.N < 1) ctx.fail("TrajectoryMeta.N must be >= 1");
  if (m.dims != 2 && m.dims != 3) ctx.fail("TrajectoryMeta.dims must be 2 or 3");
  if (m.periodic) {
    for (int d = 0; d < m.dims; ++d)
      if (!(m.box[d] > 0) || !std::isfinite(m.box[d])) ctx.fail("periodic box edges must be finite and > 0");
    if (m.dims == 2 && (!(m.width > 0) || !std::isfinite(m.width)))
      ctx.fail("TrajectoryMeta.width must be finite and > 0 (it is the z edge of a periodic 2D box)");
  }
}

namespace {

void unit(hid_t loc, const char* dataset, const char* u, const Ctx& ctx) {
  Id d = h5::open_dataset(loc, dataset, ctx);
  h5::write_attr(d.get(), "unit", u, ctx);
}

// box@dimension and @boundary of either format; sets m.dims (format 1) and m.periodic.
void read_box(hid_t file, int format, TrajectoryMeta& m, const Ctx& ctx) {
  if (!h5::exists(file, kBox)) ctx.bad_format(std::string("missing group /") + kBox);
  Id box = h5::open_group(file, kBox, ctx);
  int dimension = 0;
  h5::read_attr(box.get(), "dimension", H5T_NATIVE_INT, &dimension, 1, ctx);
  if (format == 1) {
    if (dimension != 2 && dimension != 3) ctx.bad_format("box dimension " + std::to_string(dimension));
    m.dims = dimension;
  } else if (dimension != 3) {
    ctx.bad_format("box dimension " + std::to_string(dimension) + " (myxo_format 2 stores 3)");
  }
  auto boundary = h5::read_attr_strings(box.get(), "boundary", ctx);
  if (boundary.size() != static_cast<size_t>(dimension)) ctx.bad_format("box boundary has the wrong length");
  const std::string& b = boundary[0];
  m.periodic = b == "periodic";
  for (size_t d = 0; d < boundary.size(); ++d) {
    // Format 2: x and y alike, z "none" (a 3D file written before D59 may have z as x and y).
    const bool z = format != 1 && d == 2;
    const bool ok = z ? boundary[d] == "none" || (m.dims == 3 && boundary[d] == b) : boundary[d] == b;
    if (!ok || (b != "periodic" && b != "none"))
      ctx.bad_format(!z && format == 1 ? "box boundary must be all \"periodic\" or all \"none\""
                                       : "box boundary must be x, y both \"periodic\" or both \"none\", z \"none\"");
  }
}

}  // namespace

void write_meta(hid_t file, const TrajectoryMeta& m, const Ctx& ctx) {
  Id h5md = h5::create_group(file, "h5md", ctx);
  const int version[2] = {1, 1};
  h5::write_attr(h5md.get(), "version", H5T_STD_I32LE, H5T_NATIVE_INT, version, 2, ctx);
  {
    Id author = h5::create_group(h5md.get(), "author", ctx);
    const char* user = std::getenv("USER");
    h5::write_attr(author.get(), "name", user && *user ? user : "unknown", ctx);
    Id creator = h5::create_group(h5md.get(), "creator", ctx);
    h5::write_attr(creator.get(), "name", m.creator, ctx);
    h5::write_attr(creator.get(), "version", m.creator_version, ctx);
  }
  Id box = h5::create_group(file, kBox, ctx);
  const int three = 3;
  h5::write_attr(box.get(), "dimension", H5T_STD_I32LE, H5T_NATIVE_INT, &three, 0, ctx);
  const std::string b = m.periodic ? "periodic" : "none";
  // z never wraps (D27), in 2D and 3D alike: "none" (D59).
  h5::write_attr(box.get(), "boundary", std::vector<std::string>{b, b, "none"}, ctx);
  // The time-dependent box/edges element (periodic runs) is created with the other elements.
  Id par = h5::create_group(file, "parameters", ctx);
  h5::write_attr(par.get(), "myxo_format", H5T_STD_I32LE, H5T_NATIVE_INT, &kFormatVersion, 0, ctx);
  h5::write_dataset(par.get(), "cells", H5T_STD_I32LE, H5T_NATIVE_INT, &m.cells, 0, ctx);
  h5::write_dataset(par.get(), "N", H5T_STD_I32LE, H5T_NATIVE_INT, &m.N, 0, ctx);
  h5::write_dataset(par.get(), "dimension", H5T_STD_I32LE, H5T_NATIVE_INT, &m.dims, 0, ctx);
  h5::write_dataset(par.get(), "width", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &m.width, 0, ctx);
  h5::write_dataset(par.get(), "box", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, m.box, 3, ctx);
  unit(par.get(), "width", "m", ctx);
  unit(par.get(), "box", "m", ctx);
  h5::write_dataset(par.get(), "scenario", m.scenario_text, ctx);
  h5::write_dataset(par.get(), "parameters_json", m.parameters_json, ctx);
}

FileMeta read_meta(hid_t file, const Ctx& ctx) {
  FileMeta fm;
  TrajectoryMeta& m = fm.meta;
  if (!h5::exists(file, "h5md")) ctx.bad_format("missing group /h5md");
  Id h5md = h5::open_group(file, "h5md", ctx);
  int version[2] = {0, 0};
  h5::read_attr(h5md.get(), "version", H5T_NATIVE_INT, version, 2, ctx);
  if (version[0] != 1) ctx.bad_format("H5MD version " + std::to_string(version[0]) + " is not 1.x");
  if (!h5::exists(file, "h5md/creator")) ctx.bad_format("missing group /h5md/creator");
  {
    Id creator = h5::open_group(h5md.get(), "creator", ctx);
    m.creator = h5::read_attr_string(creator.get(), "name", ctx);
    m.creator_version = h5::read_attr_string(creator.get(), "version", ctx);
  }
  if (!h5::exists(file, "parameters")) ctx.bad_format("missing group /parameters");
  Id par = h5::open_group(file, "parameters", ctx);
  if (!h5::has_attr(par.get(), "myxo_format")) ctx.bad_format("missing attribute /parameters@myxo_format");
  h5::read_attr(par.get(), "myxo_format", H5T_NATIVE_INT, &fm.format, 1, ctx);
  if (fm.format < kOldestFormat || fm.format > kFormatVersion)
    ctx.bad_format("myxo_format " + std::to_string(fm.format) + " is not supported (this myxo reads " +
                   std::to_string(kOldestFormat) + " to " + std::to_string(kFormatVersion) + ")");
  const std::string where = "parameters/";
  h5::read_dataset(par.get(), "cells", H5T_NATIVE_INT, &m.cells, 1, ctx, where);
  h5::read_dataset(par.get(), "N", H5T_NATIVE_INT, &m.N, 1, ctx, where);
  if (fm.format >= 2) {
    h5::read_dataset(par.get(), "dimension", H5T_NATIVE_INT, &m.dims, 1, ctx, where);
    if (m.dims != 2 && m.dims != 3) ctx.bad_format("parameters/dimension " + std::to_string(m.dims));
  }
  h5::read_dataset(par.get(), "width", H5T_NATIVE_DOUBLE, &m.width, 1, ctx, where);
  h5::read_dataset(par.get(), "box", H5T_NATIVE_DOUBLE, m.box, 3, ctx, where);
  m.scenario_text = h5::read_dataset_string(par.get(), "scenario", ctx, where);
  m.parameters_json = h5::read_dataset_string(par.get(), "parameters_json", ctx, where);
  read_box(file, fm.format, m, ctx);
  if (m.cells < 1 || m.N < 1) ctx.bad_format("parameters/cells and parameters/N must be >= 1");
  return fm;
}

// ---------------------------------------------------------------- elements of a file

std::vector<Series*> Elements::all() {
  std::vector<Series*> v{&position, &direction};
  for (auto* o : {&velocity, &cluster, &segment_energy, &edges})
    if (*o) v.push_back(&**o);
  return v;
}

Elements open_elements(hid_t file, const FileMeta& fm, const Ctx& ctx) {
  const TrajectoryMeta& m = fm.meta;
  const hsize_t cells = static_cast<hsize_t>(m.cells);
  Elements o;
  if (!h5::exists(file, kPosition)) ctx.bad_format(std::string("missing group /") + kPosition);
  if (!h5::exists(file, kDirection)) ctx.bad_format(std::string("missing group /") + kDirection);
  o.position = open_series(file, kPosition, H5T_NATIVE_DOUBLE, particle_frame(m, fm.format), ctx);
  o.direction = open_series(file, kDirection, H5T_NATIVE_INT8, {cells}, ctx);
  if (h5::exists(file, kVelocity))
    o.velocity = open_series(file, kVelocity, H5T_NATIVE_DOUBLE, particle_frame(m, fm.format), ctx);
  if (h5::exists(file, kCluster)) o.cluster = open_series(file, kCluster, H5T_NATIVE_INT32, {cells}, ctx);
  if (h5::exists(file, kSegmentEnergy))
    o.segment_energy = open_series(file, kSegmentEnergy, H5T_NATIVE_DOUBLE,
                                   {cells * static_cast<hsize_t>(m.N - 1)}, ctx);
  if (fm.format >= 2 && m.periodic) {  // format 1: a fixed edges dataset, not an element
    if (!h5::exists(file, kEdges)) ctx.bad_format(std::string("missing group /") + kEdges);
    o.edges = open_series(file, kEdges, H5T_NATIVE_DOUBLE, {3, 3}, ctx);
  }
  o.frames = series_length(o.position, ctx);
  for (Series* s : o.all()) o.frames = std::min(o.frames, series_length(*s, ctx));
  return o;
}

// ---------------------------------------------------------------- checkpoint

void write_checkpoint(hid_t file, const Checkpoint& ck, int cells, const Ctx& ctx) {
  Id g = h5::exists(file, kCheckpoint) ? h5::open_group(file, kCheckpoint, ctx)
                                       : h5::create_group(file, kCheckpoint, ctx);
  const hsize_t n = static_cast<hsize_t>(cells);
  h5::write_dataset(g.get(), "t_last_reversal", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, ck.t_last_reversal.data(), n, ctx);
  h5::write_dataset(g.get(), "T_R", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, ck.T_R.data(), n, ctx);
  h5::write_attr(g.get(), "next_step_size", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &ck.next_step_size, 0, ctx);
  h5::write_attr(g.get(), "rng_state", H5T_STD_U64LE, H5T_NATIVE_UINT64, &ck.rng_state, 0, ctx);
  // step and time last: they tie the checkpoint to its frame.
  h5::write_attr(g.get(), "step", H5T_STD_I64LE, H5T_NATIVE_INT64, &ck.step, 0, ctx);
  h5::write_attr(g.get(), "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &ck.time, 0, ctx);
}

std::optional<Checkpoint> read_checkpoint(hid_t file, int cells, const Ctx& ctx) {
  if (!h5::exists(file, kCheckpoint)) return std::nullopt;
  try {
    Id g = h5::open_group(file, kCheckpoint, ctx);
    Checkpoint ck;
    h5::read_attr(g.get(), "time", H5T_NATIVE_DOUBLE, &ck.time, 1, ctx);
    h5::read_attr(g.get(), "step", H5T_NATIVE_INT64, &ck.step, 1, ctx);
    h5::read_attr(g.get(), "next_step_size", H5T_NATIVE_DOUBLE, &ck.next_step_size, 1, ctx);
    h5::read_attr(g.get(), "rng_state", H5T_NATIVE_UINT64, &ck.rng_state, 1, ctx);
    ck.t_last_reversal.resize(static_cast<size_t>(cells));
    ck.T_R.resize(static_cast<size_t>(cells));
    h5::read_dataset(g.get(), "t_last_reversal", H5T_NATIVE_DOUBLE, ck.t_last_reversal.data(), cells, ctx,
                     "checkpoint/");
    h5::read_dataset(g.get(), "T_R", H5T_NATIVE_DOUBLE, ck.T_R.data(), cells, ctx, "checkpoint/");
    return ck;
  } catch (const std::runtime_error&) {
    H5Eclear2(H5E_DEFAULT);
    return std::nullopt;
  }
}

int find_frame(const std::vector<double>& times, const std::vector<int64_t>& steps, hsize_t n, const Checkpoint& ck) {
  for (hsize_t i = n; i-- > 0;)
    if (times[i] == ck.time && steps[i] == ck.step) return static_cast<int>(i);
  return -1;
}

}  // namespace myxo::h5md
