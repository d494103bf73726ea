// H5MD 1.1 trajectory writer/reader on the HDF5 C API. Layout: docs/FORMAT.md.
#include "myxo/h5md.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace myxo {
namespace {

constexpr int kFormatVersion = 1;  // /parameters@myxo_format: bump on incompatible layout changes

// ---------------------------------------------------------------- RAII and errors

// Owns one HDF5 identifier; closes it with the matching H5?close.
class Id {
 public:
  using Closer = herr_t (*)(hid_t);
  Id() = default;
  Id(hid_t id, Closer c) : id_(id), close_(c) {}
  Id(Id&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), close_(o.close_) {}
  Id& operator=(Id&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
      close_ = o.close_;
    }
    return *this;
  }
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  ~Id() { reset(); }
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = H5I_INVALID_HID;
  }
  hid_t release() { return std::exchange(id_, H5I_INVALID_HID); }  // caller closes
  hid_t get() const { return id_; }
  explicit operator bool() const { return id_ >= 0; }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

// Turns off HDF5's automatic error-stack printing while in scope: failures become
// exceptions carrying the innermost HDF5 message instead.
class QuietErrors {
 public:
  QuietErrors() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

std::string hdf5_message() {
  std::string msg;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* e, void* out) -> herr_t {
        if (n == 0 && e && e->desc) *static_cast<std::string*>(out) = e->desc;
        return 0;
      },
      &msg);
  H5Eclear2(H5E_DEFAULT);
  return msg.empty() ? "HDF5 error" : msg;
}

// Every failure names the file. `bad_format` selects the "not an H5MD myxo trajectory" wording.
struct Ctx {
  std::string path;
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(path + ": " + what);
  }
  [[noreturn]] void fail_h5(const std::string& what) const { fail(what + ": " + hdf5_message()); }
  [[noreturn]] void bad_format(const std::string& what) const {
    H5Eclear2(H5E_DEFAULT);
    fail("not an H5MD myxo trajectory: " + what);
  }
  hid_t valid(hid_t id, const std::string& what) const {
    if (id < 0) fail_h5(what);
    return id;
  }
  void check(herr_t rc, const char* what) const {
    if (rc < 0) fail_h5(what);
  }
};

Id make(hid_t id, Id::Closer c, const Ctx& ctx, const std::string& what) {
  return Id(ctx.valid(id, what), c);
}

// Does `loc/name` exist (single path component or a path whose parents exist)?
bool exists(hid_t loc, const std::string& path) {
  // H5Lexists fails if an intermediate group is missing: walk component by component.
  std::string prefix;
  std::istringstream in(path);
  for (std::string part; std::getline(in, part, '/');) {
    prefix += (prefix.empty() ? "" : "/") + part;
    if (H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (H5Oexists_by_name(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return true;
}

Id open_group(hid_t loc, const std::string& name, const Ctx& ctx) {
  return make(H5Gopen2(loc, name.c_str(), H5P_DEFAULT), H5Gclose, ctx, "cannot open group " + name);
}

Id create_group(hid_t loc, const std::string& name, const Ctx& ctx) {
  Id lcpl = make(H5Pcreate(H5P_LINK_CREATE), H5Pclose, ctx, "H5Pcreate");
  ctx.check(H5Pset_create_intermediate_group(lcpl.get(), 1), "H5Pset_create_intermediate_group");
  return make(H5Gcreate2(loc, name.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), H5Gclose, ctx,
              "cannot create group " + name);
}

Id vlen_string_type(const Ctx& ctx) {
  Id t = make(H5Tcopy(H5T_C_S1), H5Tclose, ctx, "H5Tcopy");
  ctx.check(H5Tset_size(t.get(), H5T_VARIABLE), "H5Tset_size");
  ctx.check(H5Tset_cset(t.get(), H5T_CSET_UTF8), "H5Tset_cset");
  return t;
}

// ---------------------------------------------------------------- attributes

Id new_attr(hid_t loc, const char* name, hid_t type, hid_t space, const Ctx& ctx) {
  if (H5Aexists(loc, name) > 0) ctx.check(H5Adelete(loc, name), "H5Adelete");
  return make(H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, ctx,
              std::string("cannot create attribute ") + name);
}

void attr_strings(hid_t loc, const char* name, const std::vector<std::string>& v, bool scalar,
                  const Ctx& ctx) {
  Id type = vlen_string_type(ctx);
  hsize_t n = v.size();
  Id space = scalar ? make(H5Screate(H5S_SCALAR), H5Sclose, ctx, "H5Screate")
                    : make(H5Screate_simple(1, &n, nullptr), H5Sclose, ctx, "H5Screate_simple");
  Id a = new_attr(loc, name, type.get(), space.get(), ctx);
  std::vector<const char*> ptrs;
  for (const auto& s : v) ptrs.push_back(s.c_str());
  ctx.check(H5Awrite(a.get(), type.get(), ptrs.data()), "H5Awrite");
}

void attr_string(hid_t loc, const char* name, const std::string& s, const Ctx& ctx) {
  attr_strings(loc, name, {s}, true, ctx);
}

// Scalar (n == 0) or 1-D numeric attribute; overwritten in place when it exists with that shape.
void attr_numeric(hid_t loc, const char* name, hid_t file_type, hid_t mem_type, const void* data,
                  hsize_t n, const Ctx& ctx) {
  if (H5Aexists(loc, name) > 0) {
    Id a = make(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose, ctx, "H5Aopen");
    Id sp = make(H5Aget_space(a.get()), H5Sclose, ctx, "H5Aget_space");
    hssize_t have = H5Sget_simple_extent_npoints(sp.get());
    if (have == static_cast<hssize_t>(n == 0 ? 1 : n)) {
      ctx.check(H5Awrite(a.get(), mem_type, data), "H5Awrite");
      return;
    }
  }
  Id space = n == 0 ? make(H5Screate(H5S_SCALAR), H5Sclose, ctx, "H5Screate")
                    : make(H5Screate_simple(1, &n, nullptr), H5Sclose, ctx, "H5Screate_simple");
  Id a = new_attr(loc, name, file_type, space.get(), ctx);
  ctx.check(H5Awrite(a.get(), mem_type, data), "H5Awrite");
}

// Reads a string stored either as variable- or fixed-length, from an attribute or dataset.
template <class GetType, class Read>
std::vector<std::string> read_strings_impl(hid_t space, GetType get_type, Read read, const Ctx& ctx,
                                           const std::string& what) {
  hssize_t n = H5Sget_simple_extent_npoints(space);
  if (n < 0) ctx.fail_h5(what);
  Id ftype(get_type(), H5Tclose);
  if (!ftype || H5Tget_class(ftype.get()) != H5T_STRING) ctx.bad_format(what + " is not a string");
  std::vector<std::string> out;
  if (H5Tis_variable_str(ftype.get()) > 0) {
    Id mt = vlen_string_type(ctx);
    std::vector<char*> buf(static_cast<size_t>(n), nullptr);
    if (read(mt.get(), buf.data()) < 0) ctx.fail_h5("cannot read " + what);
    for (char* s : buf) {
      out.emplace_back(s ? s : "");
      if (s) H5free_memory(s);
    }
  } else {
    size_t len = H5Tget_size(ftype.get());
    Id mt = make(H5Tcopy(H5T_C_S1), H5Tclose, ctx, "H5Tcopy");
    ctx.check(H5Tset_size(mt.get(), len), "H5Tset_size");
    std::vector<char> buf(static_cast<size_t>(n) * len);
    if (read(mt.get(), buf.data()) < 0) ctx.fail_h5("cannot read " + what);
    for (hssize_t i = 0; i < n; ++i) {
      std::string s(buf.data() + i * len, len);
      out.emplace_back(s.c_str());  // stop at the first NUL padding byte
    }
  }
  return out;
}

std::vector<std::string> read_attr_strings(hid_t loc, const char* name, const Ctx& ctx) {
  if (H5Aexists(loc, name) <= 0) ctx.bad_format(std::string("missing attribute ") + name);
  Id a = make(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose, ctx, "H5Aopen");
  Id sp = make(H5Aget_space(a.get()), H5Sclose, ctx, "H5Aget_space");
  return read_strings_impl(
      sp.get(), [&] { return H5Aget_type(a.get()); },
      [&](hid_t mt, void* buf) { return H5Aread(a.get(), mt, buf); }, ctx,
      std::string("attribute ") + name);
}

std::string read_attr_string(hid_t loc, const char* name, const Ctx& ctx) {
  auto v = read_attr_strings(loc, name, ctx);
  if (v.size() != 1) ctx.bad_format(std::string("attribute ") + name + " is not a single string");
  return v[0];
}

// Reads a numeric attribute with exactly `n` elements (n == 1 covers scalars).
void read_attr_numeric(hid_t loc, const char* name, hid_t mem_type, void* out, hssize_t n,
                       const Ctx& ctx) {
  if (H5Aexists(loc, name) <= 0) ctx.bad_format(std::string("missing attribute ") + name);
  Id a = make(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose, ctx, "H5Aopen");
  Id sp = make(H5Aget_space(a.get()), H5Sclose, ctx, "H5Aget_space");
  if (H5Sget_simple_extent_npoints(sp.get()) != n)
    ctx.bad_format(std::string("attribute ") + name + " has the wrong size");
  Id t = make(H5Aget_type(a.get()), H5Tclose, ctx, "H5Aget_type");
  H5T_class_t cls = H5Tget_class(t.get());
  if (cls != H5T_INTEGER && cls != H5T_FLOAT)
    ctx.bad_format(std::string("attribute ") + name + " is not numeric");
  ctx.check(H5Aread(a.get(), mem_type, out), "H5Aread");
}

// ---------------------------------------------------------------- plain datasets

void dataset_string(hid_t loc, const char* name, const std::string& s, const Ctx& ctx) {
  Id type = vlen_string_type(ctx);
  Id space = make(H5Screate(H5S_SCALAR), H5Sclose, ctx, "H5Screate");
  Id d = make(H5Dcreate2(loc, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
              H5Dclose, ctx, std::string("cannot create dataset ") + name);
  const char* p = s.c_str();
  ctx.check(H5Dwrite(d.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &p), "H5Dwrite");
}

std::string read_dataset_string(hid_t loc, const char* name, const Ctx& ctx) {
  if (!exists(loc, name)) ctx.bad_format(std::string("missing dataset parameters/") + name);
  Id d = make(H5Dopen2(loc, name, H5P_DEFAULT), H5Dclose, ctx, "H5Dopen2");
  Id sp = make(H5Dget_space(d.get()), H5Sclose, ctx, "H5Dget_space");
  auto v = read_strings_impl(
      sp.get(), [&] { return H5Dget_type(d.get()); },
      [&](hid_t mt, void* buf) { return H5Dread(d.get(), mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf); },
      ctx, std::string("parameters/") + name);
  if (v.size() != 1) ctx.bad_format(std::string("parameters/") + name + " is not a single string");
  return v[0];
}

// Fixed-shape numeric dataset (n == 0: scalar). Overwritten in place if it exists with that size.
void dataset_numeric(hid_t loc, const char* name, hid_t file_type, hid_t mem_type, const void* data,
                     hsize_t n, const Ctx& ctx) {
  if (exists(loc, name)) {
    Id d = make(H5Dopen2(loc, name, H5P_DEFAULT), H5Dclose, ctx, "H5Dopen2");
    Id sp = make(H5Dget_space(d.get()), H5Sclose, ctx, "H5Dget_space");
    if (H5Sget_simple_extent_npoints(sp.get()) == static_cast<hssize_t>(n == 0 ? 1 : n)) {
      if (n > 0 || H5Sget_simple_extent_type(sp.get()) == H5S_SCALAR) {
        ctx.check(H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "H5Dwrite");
        return;
      }
    }
    d.reset();
    ctx.check(H5Ldelete(loc, name, H5P_DEFAULT), "H5Ldelete");
  }
  Id space = n == 0 ? make(H5Screate(H5S_SCALAR), H5Sclose, ctx, "H5Screate")
                    : make(H5Screate_simple(1, &n, nullptr), H5Sclose, ctx, "H5Screate_simple");
  Id d = make(H5Dcreate2(loc, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
              H5Dclose, ctx, std::string("cannot create dataset ") + name);
  if (n > 0 || data) ctx.check(H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "H5Dwrite");
}

void read_dataset_numeric(hid_t loc, const char* name, hid_t mem_type, void* out, hssize_t n,
                          const Ctx& ctx, const std::string& where) {
  if (!exists(loc, name)) ctx.bad_format("missing dataset " + where + name);
  Id d = make(H5Dopen2(loc, name, H5P_DEFAULT), H5Dclose, ctx, "H5Dopen2");
  Id sp = make(H5Dget_space(d.get()), H5Sclose, ctx, "H5Dget_space");
  if (H5Sget_simple_extent_npoints(sp.get()) != n)
    ctx.bad_format("dataset " + where + name + " has the wrong size");
  Id t = make(H5Dget_type(d.get()), H5Tclose, ctx, "H5Dget_type");
  H5T_class_t cls = H5Tget_class(t.get());
  if (cls != H5T_INTEGER && cls != H5T_FLOAT) ctx.bad_format("dataset " + where + name + " is not numeric");
  ctx.check(H5Dread(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out), "H5Dread");
}

// ---------------------------------------------------------------- time series (H5MD element)

// An H5MD time-dependent element: group with value[frames][...], step[frames], time[frames].
struct Series {
  std::string name;            // path below the file root, e.g. "particles/cells/position"
  Id group, value, step, time;
  std::vector<hsize_t> frame;  // shape of one frame of `value`
  hid_t mem_type = H5I_INVALID_HID;  // native memory type of `value`

  hsize_t frame_elems() const {
    hsize_t n = 1;
    for (auto d : frame) n *= d;
    return n;
  }
};

Id create_extensible(hid_t loc, const char* name, hid_t file_type, const std::vector<hsize_t>& frame,
                     hsize_t chunk_frames, const Ctx& ctx) {
  std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{chunk_frames};
  for (auto d : frame) {
    dims.push_back(d);
    maxdims.push_back(d);
    chunk.push_back(d);
  }
  Id space = make(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxdims.data()), H5Sclose,
                  ctx, "H5Screate_simple");
  Id dcpl = make(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, ctx, "H5Pcreate");
  ctx.check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), "H5Pset_chunk");
  return make(H5Dcreate2(loc, name, file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), H5Dclose,
              ctx, std::string("cannot create dataset ") + name);
}

Series create_series(hid_t file, const std::string& name, hid_t file_type, hid_t mem_type,
                     std::vector<hsize_t> frame, const char* unit, const Ctx& ctx) {
  Series s;
  s.name = name;
  s.frame = std::move(frame);
  s.mem_type = mem_type;
  s.group = create_group(file, name, ctx);
  s.value = create_extensible(s.group.get(), "value", file_type, s.frame, 1, ctx);  // one frame per chunk
  if (unit) attr_string(s.value.get(), "unit", unit, ctx);
  s.step = create_extensible(s.group.get(), "step", H5T_STD_I64LE, {}, 256, ctx);
  s.time = create_extensible(s.group.get(), "time", H5T_IEEE_F64LE, {}, 256, ctx);
  attr_string(s.time.get(), "unit", "s", ctx);
  return s;
}

hsize_t length(const Id& d, const Ctx& ctx) {
  Id sp = make(H5Dget_space(d.get()), H5Sclose, ctx, "H5Dget_space");
  hsize_t dims[H5S_MAX_RANK];
  if (H5Sget_simple_extent_dims(sp.get(), dims, nullptr) < 1) ctx.fail_h5("H5Sget_simple_extent_dims");
  return dims[0];
}

// Opens an existing element and checks that one frame of `value` has shape `frame`.
Series open_series(hid_t file, const std::string& name, hid_t mem_type, std::vector<hsize_t> frame,
                   const Ctx& ctx) {
  Series s;
  s.name = name;
  s.frame = std::move(frame);
  s.mem_type = mem_type;
  for (const char* part : {"value", "step", "time"})
    if (!exists(file, name + "/" + part)) ctx.bad_format("missing dataset " + name + "/" + part);
  s.group = open_group(file, name, ctx);
  s.value = make(H5Dopen2(s.group.get(), "value", H5P_DEFAULT), H5Dclose, ctx, "H5Dopen2 " + name + "/value");
  s.step = make(H5Dopen2(s.group.get(), "step", H5P_DEFAULT), H5Dclose, ctx, "H5Dopen2 " + name + "/step");
  s.time = make(H5Dopen2(s.group.get(), "time", H5P_DEFAULT), H5Dclose, ctx, "H5Dopen2 " + name + "/time");
  Id sp = make(H5Dget_space(s.value.get()), H5Sclose, ctx, "H5Dget_space");
  int rank = H5Sget_simple_extent_ndims(sp.get());
  std::vector<hsize_t> dims(static_cast<size_t>(rank > 0 ? rank : 1));
  H5Sget_simple_extent_dims(sp.get(), dims.data(), nullptr);
  if (rank != static_cast<int>(s.frame.size()) + 1 ||
      !std::equal(s.frame.begin(), s.frame.end(), dims.begin() + 1)) {
    std::ostringstream m;
    m << name << "/value has shape (";
    for (int i = 0; i < rank; ++i) m << (i ? "," : "") << dims[static_cast<size_t>(i)];
    m << "), expected (frames";
    for (auto d : s.frame) m << "," << d;
    m << ")";
    ctx.bad_format(m.str());
  }
  return s;
}

hsize_t series_length(const Series& s, const Ctx& ctx) {
  return std::min({length(s.value, ctx), length(s.step, ctx), length(s.time, ctx)});
}

// Grows `d` to index+1 rows (or shrinks, when a stale longer dataset is rewritten) and writes row `index`.
void write_row(const Id& d, hid_t mem_type, const std::vector<hsize_t>& frame, hsize_t index,
               const void* data, const Ctx& ctx) {
  std::vector<hsize_t> dims{index + 1}, start{index}, count{1};
  for (auto f : frame) {
    dims.push_back(f);
    start.push_back(0);
    count.push_back(f);
  }
  ctx.check(H5Dset_extent(d.get(), dims.data()), "H5Dset_extent");
  Id fs = make(H5Dget_space(d.get()), H5Sclose, ctx, "H5Dget_space");
  ctx.check(H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
            "H5Sselect_hyperslab");
  Id ms = make(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), H5Sclose, ctx,
               "H5Screate_simple");
  ctx.check(H5Dwrite(d.get(), mem_type, ms.get(), fs.get(), H5P_DEFAULT, data), "H5Dwrite");
}

void read_row(const Id& d, hid_t mem_type, const std::vector<hsize_t>& frame, hsize_t index, void* out,
              const Ctx& ctx) {
  std::vector<hsize_t> start{index}, count{1};
  for (auto f : frame) {
    start.push_back(0);
    count.push_back(f);
  }
  Id fs = make(H5Dget_space(d.get()), H5Sclose, ctx, "H5Dget_space");
  ctx.check(H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
            "H5Sselect_hyperslab");
  Id ms = make(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), H5Sclose, ctx,
               "H5Screate_simple");
  ctx.check(H5Dread(d.get(), mem_type, ms.get(), fs.get(), H5P_DEFAULT, out), "H5Dread");
}

template <class T>
std::vector<T> read_column(const Id& d, hid_t mem_type, hsize_t n, const Ctx& ctx) {
  std::vector<T> out(n);
  if (n == 0) return out;
  Id fs = make(H5Dget_space(d.get()), H5Sclose, ctx, "H5Dget_space");
  hsize_t start = 0;
  ctx.check(H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, &start, nullptr, &n, nullptr), "H5Sselect_hyperslab");
  Id ms = make(H5Screate_simple(1, &n, nullptr), H5Sclose, ctx, "H5Screate_simple");
  ctx.check(H5Dread(d.get(), mem_type, ms.get(), fs.get(), H5P_DEFAULT, out.data()), "H5Dread");
  return out;
}

void truncate_series(Series& s, hsize_t n, const Ctx& ctx) {
  for (Id* d : {&s.value, &s.step, &s.time}) {
    Id sp = make(H5Dget_space(d->get()), H5Sclose, ctx, "H5Dget_space");
    int rank = H5Sget_simple_extent_ndims(sp.get());
    std::vector<hsize_t> dims(static_cast<size_t>(rank));
    H5Sget_simple_extent_dims(sp.get(), dims.data(), nullptr);
    dims[0] = n;
    ctx.check(H5Dset_extent(d->get(), dims.data()), "H5Dset_extent");
  }
}

// ---------------------------------------------------------------- layout: names and meta

const char* const kPosition = "particles/cells/position";
const char* const kVelocity = "particles/cells/velocity";
const char* const kDirection = "observables/direction";
const char* const kCluster = "observables/cluster";
const char* const kSegmentEnergy = "observables/segment_energy";
const char* const kCheckpoint = "checkpoint";

std::vector<hsize_t> particle_frame(const TrajectoryMeta& m) {
  return {static_cast<hsize_t>(m.cells) * static_cast<hsize_t>(m.N), static_cast<hsize_t>(m.dims)};
}

void validate_meta(const TrajectoryMeta& m, const Ctx& ctx) {
  if (m.cells < 1) ctx.fail("TrajectoryMeta.cells must be >= 1");
  if (m.N < 1) ctx.fail("TrajectoryMeta.N must be >= 1");
  if (m.dims != 2 && m.dims != 3) ctx.fail("TrajectoryMeta.dims must be 2 or 3");
  if (m.periodic)
    for (int d = 0; d < m.dims; ++d)
      if (!(m.box[d] > 0) || !std::isfinite(m.box[d])) ctx.fail("periodic box edges must be finite and > 0");
}

void write_meta(hid_t file, const TrajectoryMeta& m, const Ctx& ctx) {
  Id h5md = create_group(file, "h5md", ctx);
  const int version[2] = {1, 1};
  attr_numeric(h5md.get(), "version", H5T_STD_I32LE, H5T_NATIVE_INT, version, 2, ctx);
  {
    Id author = create_group(h5md.get(), "author", ctx);
    const char* user = std::getenv("USER");
    attr_string(author.get(), "name", user && *user ? user : "unknown", ctx);
    Id creator = create_group(h5md.get(), "creator", ctx);
    attr_string(creator.get(), "name", m.creator, ctx);
    attr_string(creator.get(), "version", m.creator_version, ctx);
  }
  Id box = create_group(file, "particles/cells/box", ctx);
  attr_numeric(box.get(), "dimension", H5T_STD_I32LE, H5T_NATIVE_INT, &m.dims, 0, ctx);
  attr_strings(box.get(), "boundary",
               std::vector<std::string>(static_cast<size_t>(m.dims), m.periodic ? "periodic" : "none"), false, ctx);
  if (m.periodic) {
    dataset_numeric(box.get(), "edges", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, m.box, static_cast<hsize_t>(m.dims), ctx);
    Id e = make(H5Dopen2(box.get(), "edges", H5P_DEFAULT), H5Dclose, ctx, "H5Dopen2");
    attr_string(e.get(), "unit", "m", ctx);
  }
  Id par = create_group(file, "parameters", ctx);
  attr_numeric(par.get(), "myxo_format", H5T_STD_I32LE, H5T_NATIVE_INT, &kFormatVersion, 0, ctx);
  dataset_numeric(par.get(), "cells", H5T_STD_I32LE, H5T_NATIVE_INT, &m.cells, 0, ctx);
  dataset_numeric(par.get(), "N", H5T_STD_I32LE, H5T_NATIVE_INT, &m.N, 0, ctx);
  dataset_numeric(par.get(), "width", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &m.width, 0, ctx);
  dataset_numeric(par.get(), "box", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, m.box, 3, ctx);
  {
    Id w = make(H5Dopen2(par.get(), "width", H5P_DEFAULT), H5Dclose, ctx, "H5Dopen2");
    attr_string(w.get(), "unit", "m", ctx);
    Id b = make(H5Dopen2(par.get(), "box", H5P_DEFAULT), H5Dclose, ctx, "H5Dopen2");
    attr_string(b.get(), "unit", "m", ctx);
  }
  dataset_string(par.get(), "scenario", m.scenario_text, ctx);
  dataset_string(par.get(), "parameters_json", m.parameters_json, ctx);
}

TrajectoryMeta read_meta(hid_t file, const Ctx& ctx) {
  TrajectoryMeta m;
  if (!exists(file, "h5md")) ctx.bad_format("missing group /h5md");
  Id h5md = open_group(file, "h5md", ctx);
  int version[2] = {0, 0};
  read_attr_numeric(h5md.get(), "version", H5T_NATIVE_INT, version, 2, ctx);
  if (version[0] != 1) ctx.bad_format("H5MD version " + std::to_string(version[0]) + " is not 1.x");
  if (!exists(file, "h5md/creator")) ctx.bad_format("missing group /h5md/creator");
  {
    Id creator = open_group(h5md.get(), "creator", ctx);
    m.creator = read_attr_string(creator.get(), "name", ctx);
    m.creator_version = read_attr_string(creator.get(), "version", ctx);
  }
  if (!exists(file, "parameters")) ctx.bad_format("missing group /parameters");
  Id par = open_group(file, "parameters", ctx);
  int format = 0;
  if (H5Aexists(par.get(), "myxo_format") <= 0) ctx.bad_format("missing attribute /parameters@myxo_format");
  read_attr_numeric(par.get(), "myxo_format", H5T_NATIVE_INT, &format, 1, ctx);
  if (format != kFormatVersion)
    ctx.bad_format("myxo_format " + std::to_string(format) + " is not supported (expected " +
                   std::to_string(kFormatVersion) + ")");
  read_dataset_numeric(par.get(), "cells", H5T_NATIVE_INT, &m.cells, 1, ctx, "parameters/");
  read_dataset_numeric(par.get(), "N", H5T_NATIVE_INT, &m.N, 1, ctx, "parameters/");
  read_dataset_numeric(par.get(), "width", H5T_NATIVE_DOUBLE, &m.width, 1, ctx, "parameters/");
  read_dataset_numeric(par.get(), "box", H5T_NATIVE_DOUBLE, m.box, 3, ctx, "parameters/");
  m.scenario_text = read_dataset_string(par.get(), "scenario", ctx);
  m.parameters_json = read_dataset_string(par.get(), "parameters_json", ctx);
  if (!exists(file, "particles/cells/box")) ctx.bad_format("missing group /particles/cells/box");
  Id box = open_group(file, "particles/cells/box", ctx);
  read_attr_numeric(box.get(), "dimension", H5T_NATIVE_INT, &m.dims, 1, ctx);
  if (m.dims != 2 && m.dims != 3) ctx.bad_format("box dimension " + std::to_string(m.dims));
  auto boundary = read_attr_strings(box.get(), "boundary", ctx);
  if (boundary.size() != static_cast<size_t>(m.dims)) ctx.bad_format("box boundary has the wrong length");
  m.periodic = boundary[0] == "periodic";
  for (const auto& b : boundary)
    if (b != boundary[0] || (b != "periodic" && b != "none"))
      ctx.bad_format("box boundary must be all \"periodic\" or all \"none\"");
  if (m.cells < 1 || m.N < 1) ctx.bad_format("parameters/cells and parameters/N must be >= 1");
  return m;
}

}  // namespace

// ================================================================ writer

struct TrajectoryWriter::Impl {
  Ctx ctx;
  TrajectoryMeta meta;
  Id file;  // declared first: destroyed last
  Series position, direction;
  std::optional<Series> velocity, cluster, segment_energy;
  hsize_t n = 0;           // frames in the file
  double last_time = 0;    // time of frame n-1
  bool open = false;

  void close() {
    if (!open) return;
    open = false;
    QuietErrors quiet;
    herr_t rc = H5Fflush(file.get(), H5F_SCOPE_GLOBAL);
    velocity.reset();
    cluster.reset();
    segment_energy.reset();
    position = Series{};
    direction = Series{};
    herr_t rc2 = H5Fclose(file.release());
    if (rc < 0 || rc2 < 0) ctx.fail_h5("cannot close trajectory");
  }

  // Optional element `name` for field `present`: created at the first frame, then required.
  void optional_series(std::optional<Series>& s, bool present, const char* name, const char* field, hid_t ftype,
                       hid_t mtype, std::vector<hsize_t> frame, const char* unit, double t) {
    if (n == 0) {  // the first frame decides which optional fields the file has
      if (s) {
        s.reset();
        ctx.check(H5Ldelete(file.get(), name, H5P_DEFAULT), "H5Ldelete");
      }
      if (present) s = create_series(file.get(), name, ftype, mtype, std::move(frame), unit, ctx);
      return;
    }
    if (present != s.has_value()) {
      std::ostringstream m;
      m << "frame at t=" << t << " s " << (present ? "has " : "lacks ") << field << " but the file's frames "
        << (present ? "do not store it" : "store it") << " (the first frame decides)";
      ctx.fail(m.str());
    }
  }

  void write(const Frame& f, int64_t step, const Checkpoint* ck) {
    if (!open) ctx.fail("write() after close()");
    QuietErrors quiet;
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

    const hsize_t h_cells = cells, h_seg = cells * (N - 1);
    optional_series(velocity, !f.velocity.empty(), kVelocity, "velocity", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                    particle_frame(meta), "m s-1", f.time);
    optional_series(cluster, !f.cluster.empty(), kCluster, "cluster", H5T_STD_I32LE, H5T_NATIVE_INT32, {h_cells},
                    nullptr, f.time);
    optional_series(segment_energy, !f.segment_energy.empty() && h_seg > 0, kSegmentEnergy, "segment_energy",
                    H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {h_seg}, "J", f.time);

    std::vector<Series*> all{&position, &direction};
    for (auto* o : {&velocity, &cluster, &segment_energy})
      if (*o) all.push_back(&**o);
    auto data_of = [&](const Series* s) -> const void* {
      if (s == &position) return f.position.data();
      if (s == &direction) return f.direction.data();
      if (velocity && s == &*velocity) return f.velocity.data();
      if (cluster && s == &*cluster) return f.cluster.data();
      return f.segment_energy.data();
    };
    // Values first, then steps, then times: a frame counts only once all three exist everywhere.
    for (Series* s : all) write_row(s->value, s->mem_type, s->frame, n, data_of(s), ctx);
    for (Series* s : all) write_row(s->step, H5T_NATIVE_INT64, {}, n, &step, ctx);
    for (Series* s : all) write_row(s->time, H5T_NATIVE_DOUBLE, {}, n, &f.time, ctx);
    if (ck) write_checkpoint(*ck);
    ctx.check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "H5Fflush");
    ++n;
    last_time = f.time;
  }

  void write_checkpoint(const Checkpoint& ck) {
    Id g = exists(file.get(), kCheckpoint) ? open_group(file.get(), kCheckpoint, ctx)
                                           : create_group(file.get(), kCheckpoint, ctx);
    const hsize_t cells = static_cast<hsize_t>(meta.cells);
    dataset_numeric(g.get(), "t_last_reversal", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, ck.t_last_reversal.data(), cells,
                    ctx);
    dataset_numeric(g.get(), "T_R", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, ck.T_R.data(), cells, ctx);
    attr_numeric(g.get(), "next_step_size", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &ck.next_step_size, 0, ctx);
    attr_numeric(g.get(), "rng_state", H5T_STD_U64LE, H5T_NATIVE_UINT64, &ck.rng_state, 0, ctx);
    // step and time last: they tie the checkpoint to its frame.
    attr_numeric(g.get(), "step", H5T_STD_I64LE, H5T_NATIVE_INT64, &ck.step, 0, ctx);
    attr_numeric(g.get(), "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &ck.time, 0, ctx);
  }
};

namespace {

// Opens the checkpoint group; nullopt when absent or incomplete.
std::optional<Checkpoint> read_checkpoint(hid_t file, int cells, const Ctx& ctx) {
  if (!exists(file, kCheckpoint)) return std::nullopt;
  try {
    Id g = open_group(file, kCheckpoint, ctx);
    Checkpoint ck;
    read_attr_numeric(g.get(), "time", H5T_NATIVE_DOUBLE, &ck.time, 1, ctx);
    read_attr_numeric(g.get(), "step", H5T_NATIVE_INT64, &ck.step, 1, ctx);
    read_attr_numeric(g.get(), "next_step_size", H5T_NATIVE_DOUBLE, &ck.next_step_size, 1, ctx);
    read_attr_numeric(g.get(), "rng_state", H5T_NATIVE_UINT64, &ck.rng_state, 1, ctx);
    ck.t_last_reversal.resize(static_cast<size_t>(cells));
    ck.T_R.resize(static_cast<size_t>(cells));
    read_dataset_numeric(g.get(), "t_last_reversal", H5T_NATIVE_DOUBLE, ck.t_last_reversal.data(), cells, ctx,
                         "checkpoint/");
    read_dataset_numeric(g.get(), "T_R", H5T_NATIVE_DOUBLE, ck.T_R.data(), cells, ctx, "checkpoint/");
    return ck;
  } catch (const std::runtime_error&) {
    H5Eclear2(H5E_DEFAULT);
    return std::nullopt;
  }
}

// Index of the frame (among the first n) that checkpoint `ck` belongs to, or -1.
int find_frame(const std::vector<double>& times, const std::vector<int64_t>& steps, hsize_t n,
               const Checkpoint& ck) {
  for (hsize_t i = n; i-- > 0;)
    if (times[i] == ck.time && steps[i] == ck.step) return static_cast<int>(i);
  return -1;
}

Id open_file(const std::string& path, unsigned flags, const Ctx& ctx) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) ctx.fail("cannot open: no such file");
  htri_t is = H5Fis_hdf5(path.c_str());
  if (is == 0) ctx.bad_format("not an HDF5 file");
  if (is < 0) ctx.fail_h5("cannot open");
  hid_t f = H5Fopen(path.c_str(), flags, H5P_DEFAULT);
  if (f < 0) ctx.fail_h5("cannot open");
  return Id(f, H5Fclose);
}

struct Opened {  // the elements of an existing file
  Series position, direction;
  std::optional<Series> velocity, cluster, segment_energy;
  hsize_t frames = 0;
};

Opened open_elements(hid_t file, const TrajectoryMeta& m, const Ctx& ctx) {
  Opened o;
  if (!exists(file, kPosition)) ctx.bad_format(std::string("missing group /") + kPosition);
  if (!exists(file, kDirection)) ctx.bad_format(std::string("missing group /") + kDirection);
  o.position = open_series(file, kPosition, H5T_NATIVE_DOUBLE, particle_frame(m), ctx);
  o.direction = open_series(file, kDirection, H5T_NATIVE_INT8, {static_cast<hsize_t>(m.cells)}, ctx);
  o.frames = std::min(series_length(o.position, ctx), series_length(o.direction, ctx));
  if (exists(file, kVelocity)) {
    o.velocity = open_series(file, kVelocity, H5T_NATIVE_DOUBLE, particle_frame(m), ctx);
    o.frames = std::min(o.frames, series_length(*o.velocity, ctx));
  }
  if (exists(file, kCluster)) {
    o.cluster = open_series(file, kCluster, H5T_NATIVE_INT32, {static_cast<hsize_t>(m.cells)}, ctx);
    o.frames = std::min(o.frames, series_length(*o.cluster, ctx));
  }
  if (exists(file, kSegmentEnergy)) {
    o.segment_energy = open_series(file, kSegmentEnergy, H5T_NATIVE_DOUBLE,
                                   {static_cast<hsize_t>(m.cells) * static_cast<hsize_t>(m.N - 1)}, ctx);
    o.frames = std::min(o.frames, series_length(*o.segment_energy, ctx));
  }
  return o;
}

}  // namespace

TrajectoryWriter::TrajectoryWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

TrajectoryWriter::TrajectoryWriter(const std::string& path, const TrajectoryMeta& meta, bool overwrite)
    : impl_(std::make_unique<Impl>()) {
  Impl& w = *impl_;
  w.ctx.path = path;
  w.meta = meta;
  validate_meta(meta, w.ctx);
  std::error_code ec;
  if (!overwrite && std::filesystem::exists(path, ec)) w.ctx.fail("file exists (overwrite=false)");
  QuietErrors quiet;
  // Default (earliest) file-format bounds on purpose: newer superblocks carry a "file open for write"
  // flag that makes a file left by a killed process unreadable without h5clear.
  hid_t f = H5Fcreate(path.c_str(), overwrite ? H5F_ACC_TRUNC : H5F_ACC_EXCL, H5P_DEFAULT, H5P_DEFAULT);
  if (f < 0) w.ctx.fail_h5("cannot create");
  w.file = Id(f, H5Fclose);
  write_meta(f, meta, w.ctx);
  w.position = create_series(f, kPosition, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, particle_frame(meta), "m", w.ctx);
  w.direction = create_series(f, kDirection, H5T_STD_I8LE, H5T_NATIVE_INT8, {static_cast<hsize_t>(meta.cells)},
                              nullptr, w.ctx);
  w.ctx.check(H5Fflush(f, H5F_SCOPE_GLOBAL), "H5Fflush");
  w.open = true;
}

TrajectoryWriter TrajectoryWriter::append(const std::string& path, double after_time) {
  auto impl = std::make_unique<Impl>();
  Impl& w = *impl;
  w.ctx.path = path;
  if (std::isnan(after_time)) w.ctx.fail("append: after_time is NaN");
  QuietErrors quiet;
  w.file = open_file(path, H5F_ACC_RDWR, w.ctx);
  hid_t f = w.file.get();
  w.meta = read_meta(f, w.ctx);
  Opened o = open_elements(f, w.meta, w.ctx);
  // Keep the leading frames with time <= after_time (times increase).
  auto times = read_column<double>(o.position.time, H5T_NATIVE_DOUBLE, o.frames, w.ctx);
  auto steps = read_column<int64_t>(o.position.step, H5T_NATIVE_INT64, o.frames, w.ctx);
  hsize_t keep = 0;
  while (keep < o.frames && times[keep] <= after_time) ++keep;
  for (Series* s : {&o.position, &o.direction}) truncate_series(*s, keep, w.ctx);
  for (auto* s : {&o.velocity, &o.cluster, &o.segment_energy})
    if (*s) truncate_series(**s, keep, w.ctx);
  // The checkpoint is valid only while its frame is in the file.
  if (exists(f, kCheckpoint)) {
    auto ck = read_checkpoint(f, w.meta.cells, w.ctx);
    if (!ck || find_frame(times, steps, keep, *ck) < 0)
      w.ctx.check(H5Ldelete(f, kCheckpoint, H5P_DEFAULT), "H5Ldelete checkpoint");
  }
  w.position = std::move(o.position);
  w.direction = std::move(o.direction);
  w.velocity = std::move(o.velocity);
  w.cluster = std::move(o.cluster);
  w.segment_energy = std::move(o.segment_energy);
  w.n = keep;
  w.last_time = keep ? times[keep - 1] : 0.0;
  w.ctx.check(H5Fflush(f, H5F_SCOPE_GLOBAL), "H5Fflush");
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

// ================================================================ reader

struct TrajectoryReader::Impl {
  Ctx ctx;
  TrajectoryMeta meta;
  Id file;
  Opened el;
  std::vector<double> times;
  std::vector<int64_t> steps;
  std::optional<Checkpoint> ck;  // only if it belongs to a complete frame
  int ck_frame = -1;
};

TrajectoryReader::TrajectoryReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  Impl& r = *impl_;
  r.ctx.path = path;
  QuietErrors quiet;
  r.file = open_file(path, H5F_ACC_RDONLY, r.ctx);
  r.meta = read_meta(r.file.get(), r.ctx);
  r.el = open_elements(r.file.get(), r.meta, r.ctx);
  r.times = read_column<double>(r.el.position.time, H5T_NATIVE_DOUBLE, r.el.frames, r.ctx);
  r.steps = read_column<int64_t>(r.el.position.step, H5T_NATIVE_INT64, r.el.frames, r.ctx);
  r.ck = read_checkpoint(r.file.get(), r.meta.cells, r.ctx);
  if (r.ck) r.ck_frame = find_frame(r.times, r.steps, r.el.frames, *r.ck);
  if (r.ck_frame < 0) r.ck.reset();
}

TrajectoryReader::~TrajectoryReader() = default;
TrajectoryReader::TrajectoryReader(TrajectoryReader&&) noexcept = default;
TrajectoryReader& TrajectoryReader::operator=(TrajectoryReader&&) noexcept = default;

const TrajectoryMeta& TrajectoryReader::meta() const { return impl_->meta; }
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
  QuietErrors quiet;
  const TrajectoryMeta& m = r.meta;
  Frame f;
  f.time = r.times[static_cast<size_t>(i)];
  f.N = m.N;
  f.dims = m.dims;
  f.periodic = m.periodic;
  for (int d = 0; d < 3; ++d) f.box[d] = m.box[d];
  f.width = m.width;
  const size_t cells = static_cast<size_t>(m.cells), N = static_cast<size_t>(m.N);
  const hsize_t h = static_cast<hsize_t>(i);
  f.position.resize(cells * N * static_cast<size_t>(m.dims));
  read_row(r.el.position.value, H5T_NATIVE_DOUBLE, r.el.position.frame, h, f.position.data(), r.ctx);
  f.direction.resize(cells);
  read_row(r.el.direction.value, H5T_NATIVE_INT8, r.el.direction.frame, h, f.direction.data(), r.ctx);
  if (r.el.velocity) {
    f.velocity.resize(f.position.size());
    read_row(r.el.velocity->value, H5T_NATIVE_DOUBLE, r.el.velocity->frame, h, f.velocity.data(), r.ctx);
  }
  if (r.el.cluster) {
    f.cluster.resize(cells);
    read_row(r.el.cluster->value, H5T_NATIVE_INT32, r.el.cluster->frame, h, f.cluster.data(), r.ctx);
  }
  if (r.el.segment_energy) {
    f.segment_energy.resize(cells * (N - 1));
    read_row(r.el.segment_energy->value, H5T_NATIVE_DOUBLE, r.el.segment_energy->frame, h,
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
