// See hdf5_inspect.hpp.
#include "hdf5_inspect.hpp"

#include <algorithm>
#include <vector>

namespace myxo::h5 {

hsize_t stored_rows(const Id& d, const Ctx& ctx) {
  const std::vector<hsize_t> dims = shape(d, ctx);
  if (dims.empty()) return 0;
  Id dcpl = make(H5Dget_create_plist(d.get()), H5Pclose, ctx, "H5Dget_create_plist");
  const H5D_layout_t layout = H5Pget_layout(dcpl.get());
  if (layout == H5D_COMPACT) return dims[0];
  hsize_t row_elems = 1;
  for (size_t i = 1; i < dims.size(); ++i) row_elems *= dims[i];
  if (row_elems == 0) return dims[0];  // rows of nothing need no storage
  if (layout == H5D_CONTIGUOUS) {
    Id type = make(H5Dget_type(d.get()), H5Tclose, ctx, "H5Dget_type");
    const hsize_t row_bytes = row_elems * H5Tget_size(type.get());
    return std::min(dims[0], H5Dget_storage_size(d.get()) / row_bytes);
  }
  if (layout != H5D_CHUNKED) ctx.fail("unsupported dataset layout (virtual datasets are not read)");
  std::vector<hsize_t> chunk(dims.size());
  if (H5Pget_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()) != static_cast<int>(chunk.size()))
    ctx.fail_h5("H5Pget_chunk");
  hsize_t per_block = 1;  // chunks that one block of chunk[0] rows spans
  for (size_t i = 1; i < dims.size(); ++i) per_block *= (dims[i] + chunk[i] - 1) / chunk[i];
  Id space = make(H5Dget_space(d.get()), H5Sclose, ctx, "H5Dget_space");
  hsize_t n = 0;
  if (H5Dget_num_chunks(d.get(), space.get(), &n) < 0) ctx.fail_h5("H5Dget_num_chunks");
  const hsize_t blocks = n / per_block;
  return blocks > dims[0] / chunk[0] + 1 ? dims[0] : std::min(dims[0], blocks * chunk[0]);
}

H5T_class_t type_class(const Id& d, const Ctx& ctx) {
  Id type = make(H5Dget_type(d.get()), H5Tclose, ctx, "H5Dget_type");
  return H5Tget_class(type.get());
}

}  // namespace myxo::h5
