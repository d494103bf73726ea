// The HDF5 C API wrapper of myxo_io (see hdf5.hpp).
#include "hdf5.hpp"

#include "myxo/input_file.hpp"

#include <fcntl.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace myxo::h5 {

namespace {
// No HDF5 atexit handler: after a failed H5Fclose (a write error, e.g. a full disk) HDF5 1.10's
// shutdown dereferences the half-closed file and crashes (SIGSEGV at exit, the run's own error
// lost). Every file myxo opens is closed by its owner before exit. Must run before any other
// HDF5 call: a static initialiser of the library's own wrapper.
[[maybe_unused]] const bool kNoAtexit = (H5dont_atexit(), true);
}  // namespace

QuietErrors::QuietErrors() {
  H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}
QuietErrors::~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

std::string message() {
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

void Ctx::fail(const std::string& what) const {
  std::string line = path + ": " + what;  // one line: HDF5's messages hold newlines
  std::replace(line.begin(), line.end(), '\n', ' ');
  throw std::runtime_error(line);
}
void Ctx::fail_h5(const std::string& what) const { fail(what + ": " + message()); }
void Ctx::bad_format(const std::string& what) const {
  H5Eclear2(H5E_DEFAULT);
  std::string line = path + ": " + bad_format_prefix + ": " + what;
  std::replace(line.begin(), line.end(), '\n', ' ');
  throw InputError(line);  // readable HDF5, wrong content: the user's file, exit 2
}

namespace {

Id scalar_or_1d(hsize_t n, const Ctx& ctx) {
  return n == 0 ? make(H5Screate(H5S_SCALAR), H5Sclose, ctx, "H5Screate")
                : make(H5Screate_simple(1, &n, nullptr), H5Sclose, ctx, "H5Screate_simple");
}

Id vlen_string_type(const Ctx& ctx) {
  Id t = make(H5Tcopy(H5T_C_S1), H5Tclose, ctx, "H5Tcopy");
  ctx.check(H5Tset_size(t.get(), H5T_VARIABLE), "H5Tset_size");
  ctx.check(H5Tset_cset(t.get(), H5T_CSET_UTF8), "H5Tset_cset");
  return t;
}

bool is_numeric(hid_t type) {
  H5T_class_t cls = H5Tget_class(type);
  return cls == H5T_INTEGER || cls == H5T_FLOAT;
}

// Reads strings stored either as variable- or fixed-length, from an attribute or dataset.
template <class GetType, class Read>
std::vector<std::string> read_strings(hid_t space, GetType get_type, Read read, const Ctx& ctx,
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

Id new_attr(hid_t loc, const char* name, hid_t type, hid_t space, const Ctx& ctx) {
  if (H5Aexists(loc, name) > 0) ctx.check(H5Adelete(loc, name), "H5Adelete");
  return make(H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, ctx,
              std::string("cannot create attribute ") + name);
}

void write_attr_strings(hid_t loc, const char* name, const std::vector<std::string>& v, bool scalar,
                        const Ctx& ctx) {
  Id type = vlen_string_type(ctx);
  Id space = scalar_or_1d(scalar ? 0 : v.size(), ctx);
  Id a = new_attr(loc, name, type.get(), space.get(), ctx);
  std::vector<const char*> ptrs;
  for (const auto& s : v) ptrs.push_back(s.c_str());
  ctx.check(H5Awrite(a.get(), type.get(), ptrs.data()), "H5Awrite");
}

Id open_attr(hid_t loc, const char* name, const Ctx& ctx) {
  if (H5Aexists(loc, name) <= 0) ctx.bad_format(std::string("missing attribute ") + name);
  return make(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose, ctx, "H5Aopen");
}

// Hyperslab `start`/`count` of `d`'s file space, and a packed memory space of shape `count`.
std::pair<Id, Id> slab(const Id& d, const std::vector<hsize_t>& start, const std::vector<hsize_t>& count,
                       const Ctx& ctx) {
  Id fs = make(H5Dget_space(d.get()), H5Sclose, ctx, "H5Dget_space");
  ctx.check(H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
            "H5Sselect_hyperslab");
  Id ms = make(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), H5Sclose, ctx,
               "H5Screate_simple");
  return {std::move(fs), std::move(ms)};
}

}  // namespace

// ---------------------------------------------------------------- files, groups, links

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

Id create_file(const std::string& path, bool overwrite, const Ctx& ctx) {
  hid_t f = H5Fcreate(path.c_str(), overwrite ? H5F_ACC_TRUNC : H5F_ACC_EXCL, H5P_DEFAULT, H5P_DEFAULT);
  if (f < 0) ctx.fail_h5("cannot create");
  return Id(f, H5Fclose);
}

void flush(const Id& file, const Ctx& ctx) { ctx.check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "H5Fflush"); }

int reserve(const Id& file, hsize_t bytes, const Ctx& ctx) {
  hsize_t size = 0;
  ctx.check(H5Fget_filesize(file.get(), &size), "H5Fget_filesize");
  void* handle = nullptr;
  ctx.check(H5Fget_vfd_handle(file.get(), H5P_DEFAULT, &handle), "H5Fget_vfd_handle");
  const int fd = *static_cast<int*>(handle);
  const hsize_t from = size > bytes ? size - bytes : 0;
  int rc = 0;
  do {
    rc = ::fallocate(fd, FALLOC_FL_KEEP_SIZE, static_cast<off_t>(from), static_cast<off_t>(size + bytes - from));
  } while (rc != 0 && errno == EINTR);
  if (rc == 0) return 0;
  if (errno == ENOSPC || errno == EDQUOT || errno == EFBIG) return errno;  // the space is not there
  // Anything else (EOPNOTSUPP on NFS and the like): fall back to the file system's free space.
  struct statvfs fs {};
  if (::fstatvfs(fd, &fs) != 0) return 0;  // cannot tell: let HDF5 try
  return static_cast<hsize_t>(fs.f_bavail) * fs.f_frsize < bytes ? ENOSPC : 0;
}

void release_reserve(const std::string& path, hsize_t bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) return;
  const off_t end = ::lseek(fd, 0, SEEK_END);
  if (end >= 0) (void)::fallocate(fd, FALLOC_FL_PUNCH_HOLE | FALLOC_FL_KEEP_SIZE, end, static_cast<off_t>(bytes));
  ::close(fd);
}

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

Id open_dataset(hid_t loc, const std::string& name, const Ctx& ctx) {
  return make(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose, ctx, "H5Dopen2 " + name);
}

void remove(hid_t loc, const std::string& name, const Ctx& ctx) {
  ctx.check(H5Ldelete(loc, name.c_str(), H5P_DEFAULT), ("H5Ldelete " + name).c_str());
}

// ---------------------------------------------------------------- attributes

bool has_attr(hid_t loc, const char* name) { return H5Aexists(loc, name) > 0; }

void write_attr(hid_t loc, const char* name, const std::string& s, const Ctx& ctx) {
  write_attr_strings(loc, name, {s}, true, ctx);
}

void write_attr(hid_t loc, const char* name, const std::vector<std::string>& v, const Ctx& ctx) {
  write_attr_strings(loc, name, v, false, ctx);
}

void write_attr(hid_t loc, const char* name, hid_t file_type, hid_t mem_type, const void* data, hsize_t n,
                const Ctx& ctx) {
  if (H5Aexists(loc, name) > 0) {
    Id a = make(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose, ctx, "H5Aopen");
    Id sp = make(H5Aget_space(a.get()), H5Sclose, ctx, "H5Aget_space");
    if (H5Sget_simple_extent_npoints(sp.get()) == static_cast<hssize_t>(n == 0 ? 1 : n)) {
      ctx.check(H5Awrite(a.get(), mem_type, data), "H5Awrite");
      return;
    }
  }
  Id space = scalar_or_1d(n, ctx);
  Id a = new_attr(loc, name, file_type, space.get(), ctx);
  ctx.check(H5Awrite(a.get(), mem_type, data), "H5Awrite");
}

std::vector<std::string> read_attr_strings(hid_t loc, const char* name, const Ctx& ctx) {
  Id a = open_attr(loc, name, ctx);
  Id sp = make(H5Aget_space(a.get()), H5Sclose, ctx, "H5Aget_space");
  return read_strings(
      sp.get(), [&] { return H5Aget_type(a.get()); },
      [&](hid_t mt, void* buf) { return H5Aread(a.get(), mt, buf); }, ctx, std::string("attribute ") + name);
}

std::string read_attr_string(hid_t loc, const char* name, const Ctx& ctx) {
  auto v = read_attr_strings(loc, name, ctx);
  if (v.size() != 1) ctx.bad_format(std::string("attribute ") + name + " is not a single string");
  return v[0];
}

void read_attr(hid_t loc, const char* name, hid_t mem_type, void* out, hssize_t n, const Ctx& ctx) {
  Id a = open_attr(loc, name, ctx);
  Id sp = make(H5Aget_space(a.get()), H5Sclose, ctx, "H5Aget_space");
  if (H5Sget_simple_extent_npoints(sp.get()) != n)
    ctx.bad_format(std::string("attribute ") + name + " has the wrong size");
  Id t = make(H5Aget_type(a.get()), H5Tclose, ctx, "H5Aget_type");
  if (!is_numeric(t.get())) ctx.bad_format(std::string("attribute ") + name + " is not numeric");
  ctx.check(H5Aread(a.get(), mem_type, out), "H5Aread");
}

// ---------------------------------------------------------------- fixed-shape datasets

void write_dataset(hid_t loc, const char* name, const std::string& s, const Ctx& ctx) {
  Id type = vlen_string_type(ctx);
  Id space = scalar_or_1d(0, ctx);
  Id d = make(H5Dcreate2(loc, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose,
              ctx, std::string("cannot create dataset ") + name);
  const char* p = s.c_str();
  ctx.check(H5Dwrite(d.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &p), "H5Dwrite");
}

std::string read_dataset_string(hid_t loc, const char* name, const Ctx& ctx, const std::string& where) {
  if (!exists(loc, name)) ctx.bad_format("missing dataset " + where + name);
  Id d = open_dataset(loc, name, ctx);
  Id sp = make(H5Dget_space(d.get()), H5Sclose, ctx, "H5Dget_space");
  auto v = read_strings(
      sp.get(), [&] { return H5Dget_type(d.get()); },
      [&](hid_t mt, void* buf) { return H5Dread(d.get(), mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf); }, ctx,
      where + name);
  if (v.size() != 1) ctx.bad_format(where + name + " is not a single string");
  return v[0];
}

void write_dataset(hid_t loc, const char* name, hid_t file_type, hid_t mem_type, const void* data, hsize_t n,
                   const Ctx& ctx) {
  if (exists(loc, name)) {
    Id d = open_dataset(loc, name, ctx);
    Id sp = make(H5Dget_space(d.get()), H5Sclose, ctx, "H5Dget_space");
    if (H5Sget_simple_extent_npoints(sp.get()) == static_cast<hssize_t>(n == 0 ? 1 : n) &&
        (n > 0 || H5Sget_simple_extent_type(sp.get()) == H5S_SCALAR)) {
      ctx.check(H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "H5Dwrite");
      return;
    }
    d.reset();
    remove(loc, name, ctx);
  }
  Id space = scalar_or_1d(n, ctx);
  Id d = make(H5Dcreate2(loc, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose, ctx,
              std::string("cannot create dataset ") + name);
  if (n > 0 || data) ctx.check(H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "H5Dwrite");
}

void read_dataset(hid_t loc, const char* name, hid_t mem_type, void* out, hssize_t n, const Ctx& ctx,
                  const std::string& where) {
  if (!exists(loc, name)) ctx.bad_format("missing dataset " + where + name);
  Id d = open_dataset(loc, name, ctx);
  Id sp = make(H5Dget_space(d.get()), H5Sclose, ctx, "H5Dget_space");
  if (H5Sget_simple_extent_npoints(sp.get()) != n) ctx.bad_format("dataset " + where + name + " has the wrong size");
  Id t = make(H5Dget_type(d.get()), H5Tclose, ctx, "H5Dget_type");
  if (!is_numeric(t.get())) ctx.bad_format("dataset " + where + name + " is not numeric");
  ctx.check(H5Dread(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out), "H5Dread");
}

// ---------------------------------------------------------------- resizable datasets

Id create_rows(hid_t loc, const char* name, hid_t file_type, const std::vector<hsize_t>& frame, hsize_t chunk_rows,
               const Ctx& ctx) {
  std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{chunk_rows};
  for (auto d : frame) {
    dims.push_back(d);
    maxdims.push_back(d);
    chunk.push_back(d);
  }
  Id space = make(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxdims.data()), H5Sclose, ctx,
                  "H5Screate_simple");
  Id dcpl = make(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, ctx, "H5Pcreate");
  ctx.check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), "H5Pset_chunk");
  return make(H5Dcreate2(loc, name, file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), H5Dclose, ctx,
              std::string("cannot create dataset ") + name);
}

std::vector<hsize_t> shape(const Id& d, const Ctx& ctx) {
  Id sp = make(H5Dget_space(d.get()), H5Sclose, ctx, "H5Dget_space");
  int rank = H5Sget_simple_extent_ndims(sp.get());
  if (rank < 0) ctx.fail_h5("H5Sget_simple_extent_ndims");
  std::vector<hsize_t> dims(static_cast<size_t>(rank));
  if (rank > 0 && H5Sget_simple_extent_dims(sp.get(), dims.data(), nullptr) < 0)
    ctx.fail_h5("H5Sget_simple_extent_dims");
  return dims;
}

hsize_t rows(const Id& d, const Ctx& ctx) {
  auto dims = shape(d, ctx);
  if (dims.empty()) ctx.fail("scalar dataset has no rows");
  return dims[0];
}

void set_rows(const Id& d, hsize_t n, const Ctx& ctx) {
  auto dims = shape(d, ctx);
  if (dims.empty()) ctx.fail("scalar dataset has no rows");
  dims[0] = n;
  ctx.check(H5Dset_extent(d.get(), dims.data()), "H5Dset_extent");
}

void write_row(const Id& d, hid_t mem_type, const std::vector<hsize_t>& frame, hsize_t index, const void* data,
               const Ctx& ctx) {
  std::vector<hsize_t> dims{index + 1}, start{index}, count{1};
  for (auto f : frame) {
    dims.push_back(f);
    start.push_back(0);
    count.push_back(f);
  }
  ctx.check(H5Dset_extent(d.get(), dims.data()), "H5Dset_extent");
  auto [fs, ms] = slab(d, start, count, ctx);
  ctx.check(H5Dwrite(d.get(), mem_type, ms.get(), fs.get(), H5P_DEFAULT, data), "H5Dwrite");
}

void read_row(const Id& d, hid_t mem_type, const std::vector<hsize_t>& count, hsize_t index, void* out,
              const Ctx& ctx) {
  std::vector<hsize_t> start{index}, cnt{1};
  for (auto c : count) {
    start.push_back(0);
    cnt.push_back(c);
  }
  auto [fs, ms] = slab(d, start, cnt, ctx);
  ctx.check(H5Dread(d.get(), mem_type, ms.get(), fs.get(), H5P_DEFAULT, out), "H5Dread");
}

void read_column(const Id& d, hid_t mem_type, hsize_t n, void* out, const Ctx& ctx) {
  auto [fs, ms] = slab(d, {0}, {n}, ctx);
  ctx.check(H5Dread(d.get(), mem_type, ms.get(), fs.get(), H5P_DEFAULT, out), "H5Dread");
}

}  // namespace myxo::h5
