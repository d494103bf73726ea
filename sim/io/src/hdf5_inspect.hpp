#pragma once
// HDF5 queries the trajectory reader needs to trust a file no further than its storage:
// how many leading rows of a row-extensible dataset are backed by allocated storage, and the
// class of a dataset's element type. Private to myxo_io (hdf5.hpp is the general wrapper).
#include <hdf5.h>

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

}  // namespace myxo::h5
