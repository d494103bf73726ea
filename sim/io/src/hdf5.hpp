#pragma once
// A thin wrapper over the HDF5 C API, private to myxo_io: RAII handles, errors that name the
// file, attributes, fixed-shape datasets and resizable (chunked, row-extensible) datasets.
// It knows nothing of H5MD: the layout lives in h5md_layout.hpp.
#include <hdf5.h>

#include <string>
#include <utility>
#include <vector>

namespace myxo::h5 {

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
  QuietErrors();
  ~QuietErrors();
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

// The innermost message of HDF5's error stack (then cleared), or "HDF5 error".
std::string message();

// Every failure is a std::runtime_error "<path>: <what>". bad_format() is for content that is
// readable HDF5 but not what the caller expects: "<path>: <bad_format_prefix>: <what>".
struct Ctx {
  std::string path;
  std::string bad_format_prefix = "unexpected content";
  [[noreturn]] void fail(const std::string& what) const;
  [[noreturn]] void fail_h5(const std::string& what) const;  // appends HDF5's message
  [[noreturn]] void bad_format(const std::string& what) const;
  hid_t valid(hid_t id, const std::string& what) const {
    if (id < 0) fail_h5(what);
    return id;
  }
  void check(herr_t rc, const char* what) const {
    if (rc < 0) fail_h5(what);
  }
};

inline Id make(hid_t id, Id::Closer c, const Ctx& ctx, const std::string& what) {
  return Id(ctx.valid(id, what), c);
}

// ---------------------------------------------------------------- files, groups, links

// Opens an existing HDF5 file (H5F_ACC_RDONLY or H5F_ACC_RDWR): "cannot open: no such file",
// bad_format("not an HDF5 file") or "cannot open: <HDF5 message>".
Id open_file(const std::string& path, unsigned flags, const Ctx& ctx);
// Creates a file (replacing an existing one when overwrite) with HDF5's default, earliest
// format bounds: newer superblocks carry a "file open for write" flag that makes the file of
// a killed process unreadable without h5clear.
Id create_file(const std::string& path, bool overwrite, const Ctx& ctx);
void flush(const Id& file, const Ctx& ctx);
// Disk space for the next writes of an open (sec2) file: the blocks of [size - bytes, size + bytes)
// are allocated now (fallocate FALLOC_FL_KEEP_SIZE: the file's length is unchanged), so that
// HDF5's writes there cannot fail for want of space (a failed H5Fflush leaves the file
// unreadable). size is H5Fget_filesize. Where fallocate is not supported, checks that the file
// system has `bytes` free instead. Returns 0, or the errno (ENOSPC: the space is not there).
int reserve(const Id& file, hsize_t bytes, const Ctx& ctx);
// Frees the blocks reserved past the end of the closed file `path` (fallocate PUNCH_HOLE from its
// length for `bytes`); best effort, errors ignored.
void release_reserve(const std::string& path, hsize_t bytes);

// Does `loc/path` exist? False (not an error) when an intermediate group is missing.
bool exists(hid_t loc, const std::string& path);
Id open_group(hid_t loc, const std::string& name, const Ctx& ctx);
Id create_group(hid_t loc, const std::string& name, const Ctx& ctx);  // creates missing parents
Id open_dataset(hid_t loc, const std::string& name, const Ctx& ctx);
void remove(hid_t loc, const std::string& name, const Ctx& ctx);  // unlinks a group or dataset

// ---------------------------------------------------------------- attributes

bool has_attr(hid_t loc, const char* name);
// Variable-length UTF-8 strings: one scalar string, or a 1-D array of them.
void write_attr(hid_t loc, const char* name, const std::string& s, const Ctx& ctx);
void write_attr(hid_t loc, const char* name, const std::vector<std::string>& v, const Ctx& ctx);
// Numeric: scalar (n == 0) or 1-D with n elements; overwritten in place when it exists with that size.
void write_attr(hid_t loc, const char* name, hid_t file_type, hid_t mem_type, const void* data, hsize_t n,
                const Ctx& ctx);
// Strings stored variable- or fixed-length; bad_format when missing or not strings.
std::vector<std::string> read_attr_strings(hid_t loc, const char* name, const Ctx& ctx);
std::string read_attr_string(hid_t loc, const char* name, const Ctx& ctx);  // exactly one string
// Numeric with exactly n elements (n == 1 covers scalars); bad_format when missing, of another
// size or not numeric.
void read_attr(hid_t loc, const char* name, hid_t mem_type, void* out, hssize_t n, const Ctx& ctx);

// ---------------------------------------------------------------- fixed-shape datasets

// `where` prefixes the dataset's name in messages, e.g. "parameters/".
void write_dataset(hid_t loc, const char* name, const std::string& s, const Ctx& ctx);  // scalar string
std::string read_dataset_string(hid_t loc, const char* name, const Ctx& ctx, const std::string& where);
// Numeric, scalar (n == 0) or 1-D; overwritten in place if it exists with that size, else replaced.
void write_dataset(hid_t loc, const char* name, hid_t file_type, hid_t mem_type, const void* data, hsize_t n,
                   const Ctx& ctx);
void read_dataset(hid_t loc, const char* name, hid_t mem_type, void* out, hssize_t n, const Ctx& ctx,
                  const std::string& where);

// ---------------------------------------------------------------- resizable datasets
// Shape (rows, frame...): rows start at 0 and are unlimited, the rest fixed. Chunks of
// `chunk_rows` rows, no compression.

Id create_rows(hid_t loc, const char* name, hid_t file_type, const std::vector<hsize_t>& frame,
               hsize_t chunk_rows, const Ctx& ctx);
std::vector<hsize_t> shape(const Id& d, const Ctx& ctx);  // current dims, rows first
hsize_t rows(const Id& d, const Ctx& ctx);
void set_rows(const Id& d, hsize_t n, const Ctx& ctx);  // grows or shrinks the row axis
// Sets the row count to index+1 and writes row `index` (shape `frame`) from `data`.
void write_row(const Id& d, hid_t mem_type, const std::vector<hsize_t>& frame, hsize_t index, const void* data,
               const Ctx& ctx);
// Reads the leading block `count` of row `index` (count may be smaller than the stored frame
// along any axis, e.g. 2 of 3 columns) into `out`, packed.
void read_row(const Id& d, hid_t mem_type, const std::vector<hsize_t>& count, hsize_t index, void* out,
              const Ctx& ctx);
// Rows 0..n-1 of a 1-D dataset.
void read_column(const Id& d, hid_t mem_type, hsize_t n, void* out, const Ctx& ctx);
template <class T>
std::vector<T> read_column(const Id& d, hid_t mem_type, hsize_t n, const Ctx& ctx) {
  std::vector<T> out(n);
  if (n > 0) read_column(d, mem_type, n, out.data(), ctx);
  return out;
}

}  // namespace myxo::h5
