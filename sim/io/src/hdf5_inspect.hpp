#pragma once
// HDF5 queries the trajectory reader needs to trust a file no further than its storage:
// how many leading rows of a row-extensible dataset are backed by allocated storage, and the
// class of a dataset's element type. Private to myxo_io (hdf5.hpp is the general wrapper).
#include <hdf5.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hdf5.hpp"

namespace myxo::h5 {

// An upper bound on the rows (axis 0) of dataset `d` that have storage in the file, from the
// allocated chunks (chunked layout: whole blocks of chunk rows), the allocated bytes
// (contiguous) or the extent (compact: the data lives in the header). A dataset resized to
// 10^8 rows in a 1 MB file gives the rows actually written, so no caller allocates for rows
// that hold nothing but fill values.
hsize_t stored_rows(const Id& d, const Ctx& ctx);

// H5T_INTEGER, H5T_FLOAT, H5T_STRING, ... of the dataset's stored element type.
H5T_class_t type_class(const Id& d, const Ctx& ctx);

// A truncated file: shorter than the end-of-file address its superblock stores (libhdf5 refuses
// to open it). The file's bytes padded with zeros to that address, if at most `max_bytes` in
// all and at most `max_lost` missing (else an error); nullopt when not truncated (or not HDF5).
struct TruncatedImage {
  std::vector<char> bytes;  // the padded image
  uint64_t real_size = 0;   // bytes actually in the file: storage at or beyond is lost
};
std::optional<TruncatedImage> truncated_image(const std::string& path, uint64_t max_bytes, uint64_t max_lost,
                                              const Ctx& ctx);
// Opens an image read-only in memory (core driver, no backing store).
Id open_image(const std::vector<char>& image, const Ctx& ctx);
// The leading rows of `d` whose storage lies wholly before byte `eof` of the file.
hsize_t rows_before(const Id& d, uint64_t eof, const Ctx& ctx);

}  // namespace myxo::h5
