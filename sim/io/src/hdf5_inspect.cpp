// See hdf5_inspect.hpp.
#include "hdf5_inspect.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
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

std::optional<TruncatedImage> truncated_image(const std::string& path, uint64_t max_bytes, uint64_t max_lost,
                                              const Ctx& ctx) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;  // a FIFO would block
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return std::nullopt;
  const uint64_t size = static_cast<uint64_t>(in.tellg());
  unsigned char sb[64] = {};
  in.seekg(0);
  if (size < sizeof sb || !in.read(reinterpret_cast<char*>(sb), sizeof sb)) return std::nullopt;
  if (std::memcmp(sb, "\x89HDF\r\n\x1a\n", 8) != 0) return std::nullopt;  // no user block: myxo writes none
  // Superblock versions 0/1: sizes of offsets at byte 13, base address at 24 (28 for 1), then
  // the free-space and end-of-file addresses; versions 2/3: size at 9, base address at 12.
  const int version = sb[8];
  const int offsets = version <= 1 ? sb[13] : sb[9];
  const size_t base = version == 0 ? 24 : version == 1 ? 28 : 12;
  if (offsets != 8 || version > 3) return std::nullopt;
  uint64_t eoa = 0;
  for (int i = 7; i >= 0; --i) eoa = eoa << 8 | sb[base + 2 * 8 + static_cast<size_t>(i)];
  if (eoa <= size) return std::nullopt;
  // A cut-off tail is what a full disk or a short copy leaves; a small file whose superblock
  // claims far more (fuzzing found 75 KB claiming 1 GiB: 2 GiB allocated) is refused.
  if (eoa > max_bytes || eoa - size > max_lost)
    ctx.fail("truncated file (" + std::to_string(size) + " of " + std::to_string(eoa) +
             " bytes); reading its intact frames needs it in memory, allowed: at most " + std::to_string(max_bytes) +
             " bytes with at most " + std::to_string(max_lost) + " lost");
  TruncatedImage t;
  t.real_size = size;
  t.bytes.assign(eoa, 0);
  in.seekg(0);
  in.read(t.bytes.data(), static_cast<std::streamsize>(size));
  if (!in) ctx.fail("read error");
  return t;
}

Id open_image(const std::vector<char>& image, const Ctx& ctx) {
  Id fapl = make(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, ctx, "H5Pcreate");
  ctx.check(H5Pset_fapl_core(fapl.get(), 1 << 20, 0), "H5Pset_fapl_core");
  ctx.check(H5Pset_file_image(fapl.get(), const_cast<char*>(image.data()), image.size()), "H5Pset_file_image");
  // A name that is no file on disk: the core driver refuses an image named after an existing file.
  const std::string name = ctx.path + " (truncated, in memory)";
  return make(H5Fopen(name.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose, ctx, "cannot open truncated file");
}

hsize_t rows_before(const Id& d, uint64_t eof, const Ctx& ctx) {
  const std::vector<hsize_t> dims = shape(d, ctx);
  if (dims.empty()) return 0;
  Id dcpl = make(H5Dget_create_plist(d.get()), H5Pclose, ctx, "H5Dget_create_plist");
  const H5D_layout_t layout = H5Pget_layout(dcpl.get());
  if (layout == H5D_COMPACT) return dims[0];
  if (layout == H5D_CONTIGUOUS) {
    const haddr_t at = H5Dget_offset(d.get());
    const hsize_t bytes = H5Dget_storage_size(d.get());
    if (at == HADDR_UNDEF || at + bytes <= eof) return dims[0];
    const hsize_t row = bytes / std::max<hsize_t>(dims[0], 1);
    return at >= eof || row == 0 ? 0 : (eof - at) / row;
  }
  Id space = make(H5Dget_space(d.get()), H5Sclose, ctx, "H5Dget_space");
  hsize_t n = 0, rows = dims[0];
  if (H5Dget_num_chunks(d.get(), space.get(), &n) < 0) ctx.fail_h5("H5Dget_num_chunks");
  std::vector<hsize_t> offset(dims.size());
  for (hsize_t i = 0; i < n; ++i) {
    unsigned mask = 0;
    haddr_t addr = 0;
    hsize_t size = 0;
    if (H5Dget_chunk_info(d.get(), space.get(), i, offset.data(), &mask, &addr, &size) < 0) ctx.fail_h5("H5Dget_chunk_info");
    if (addr + size > eof) rows = std::min(rows, offset[0]);
  }
  return rows;
}

}  // namespace myxo::h5
