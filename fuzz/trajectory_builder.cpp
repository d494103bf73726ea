// See trajectory_builder.hpp.
#include "trajectory_builder.hpp"

#include <fuzzer/FuzzedDataProvider.h>
#include <hdf5.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

namespace myxo::fuzz {
namespace {

struct Builder {
  FuzzedDataProvider& in;
  hid_t dxpl;  // a 64 KB conversion buffer: HDF5's default 1 MB is calloc'd for every string write
  bool ok = true;

  // Mostly the intended value; sometimes a hostile one.
  double real(double good) {
    switch (in.ConsumeIntegralInRange<int>(0, 9)) {
      case 0: return std::numeric_limits<double>::quiet_NaN();
      case 1: return std::numeric_limits<double>::infinity();
      case 2: return -good;
      case 3: return 0.0;
      case 4: return in.ConsumeFloatingPoint<double>();
      case 5: return good * 1e30;
      default: return good;
    }
  }
  long long integer(long long good) {
    switch (in.ConsumeIntegralInRange<int>(0, 11)) {
      case 0: return -good;
      case 1: return 0;
      case 2: return good + 1;
      case 3: return in.ConsumeIntegral<int32_t>();
      case 4: return std::numeric_limits<int32_t>::max();
      default: return good;
    }
  }
  hsize_t extent(hsize_t written) {  // rows a dataset claims (set_extent only, no data)
    switch (in.ConsumeIntegralInRange<int>(0, 15)) {
      case 0: return 100000000ULL;
      case 1: return 1ULL << 40;
      case 2: return written + 1;
      case 3: return written > 0 ? written - 1 : 0;
      case 4: return in.ConsumeIntegralInRange<hsize_t>(0, 1ULL << 50);
      default: return written;
    }
  }

  void scalar(hid_t loc, const char* name, hid_t type, const void* v) {
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t d = H5Dcreate2(loc, name, type, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (d < 0 || H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) < 0) ok = false;
    if (d >= 0) H5Dclose(d);
    H5Sclose(sp);
  }
  void array(hid_t loc, const char* name, hid_t type, const void* v, hsize_t n, bool is_attr) {
    hid_t sp = n ? H5Screate_simple(1, &n, nullptr) : H5Screate(H5S_SCALAR);
    hid_t d = is_attr ? H5Acreate2(loc, name, type, sp, H5P_DEFAULT, H5P_DEFAULT)
                      : H5Dcreate2(loc, name, type, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (d < 0 || (is_attr ? H5Awrite(d, type, v) : H5Dwrite(d, type, H5S_ALL, H5S_ALL, dxpl, v)) < 0) ok = false;
    if (d >= 0) is_attr ? H5Aclose(d) : H5Dclose(d);
    H5Sclose(sp);
  }
  void strings(hid_t loc, const char* name, const std::vector<std::string>& v, bool is_attr, bool as_array) {
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, H5T_VARIABLE);
    H5Tset_cset(t, H5T_CSET_UTF8);
    std::vector<const char*> p;
    for (const auto& s : v) p.push_back(s.c_str());
    array(loc, name, t, p.data(), as_array ? p.size() : 0, is_attr);
    H5Tclose(t);
  }
  hid_t group(hid_t loc, const char* name) {
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    hid_t g = H5Gcreate2(loc, name, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    H5Pclose(lcpl);
    if (g < 0) ok = false;
    return g;
  }
  // value/step/time of one element: `frame` is the shape of one frame of value, `rows` frames
  // written from fuzz bytes (as `type`), then each dataset's extent possibly changed.
  void series(hid_t file, const char* name, hid_t type, std::vector<hsize_t> frame, hsize_t rows, double dt) {
    if (in.ConsumeIntegralInRange<int>(0, 30) == 0) return;  // element missing
    hid_t g = group(file, name);
    if (g < 0) return;
    for (int part = 0; part < 3; ++part) {
      std::vector<hsize_t> shape{rows}, max{H5S_UNLIMITED}, chunk{part == 0 ? hsize_t{1} : hsize_t{256}};
      if (part == 0)
        for (hsize_t f : frame) shape.push_back(f), max.push_back(f), chunk.push_back(f ? f : 1);
      const hid_t t = part == 0 ? type : part == 1 ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE;
      hid_t sp = H5Screate_simple(static_cast<int>(shape.size()), shape.data(), max.data());
      hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
      H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data());
      const char* pn = part == 0 ? "value" : part == 1 ? "step" : "time";
      hid_t d = H5Dcreate2(g, pn, t, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
      H5Pclose(dcpl);
      H5Sclose(sp);
      if (d < 0) { ok = false; continue; }
      size_t n = H5Tget_size(t);
      for (size_t i = 1; i < shape.size(); ++i) n *= shape[i];
      n *= rows;
      if (n > 0 && n < (1u << 20)) {
        std::vector<uint8_t> buf(n);
        const bool raw = in.ConsumeBool();
        for (size_t i = 0; i < rows && !raw && part > 0; ++i) {  // increasing steps and times
          if (part == 1) reinterpret_cast<int64_t*>(buf.data())[i] = static_cast<int64_t>(i) * 10;
          else reinterpret_cast<double*>(buf.data())[i] = static_cast<double>(i) * dt;
        }
        if (raw || part == 0) {
          auto bytes = in.ConsumeBytes<uint8_t>(n);
          for (size_t i = 0; i < n; ++i) buf[i] = bytes.empty() ? 0 : bytes[i % bytes.size()];
        }
        if (part == 0 && type == H5T_NATIVE_DOUBLE && !raw)  // plausible positions
          for (size_t i = 0; i < n / 8; ++i) reinterpret_cast<double*>(buf.data())[i] = 1e-6 * static_cast<double>(buf[i * 8] % 50);
        if (part == 0 && type == H5T_NATIVE_INT8 && !raw)
          for (size_t i = 0; i < n; ++i) buf[i] = buf[i] & 1 ? 1 : 0xff;
        H5Dwrite(d, t, H5S_ALL, H5S_ALL, dxpl, buf.data());
      }
      std::vector<hsize_t> e = shape;
      e[0] = extent(rows);
      if (e[0] != rows && H5Dset_extent(d, e.data()) < 0) H5Eclear2(H5E_DEFAULT);
      H5Dclose(d);
    }
    H5Gclose(g);
  }
};

}  // namespace

bool build_trajectory(const std::string& path, const uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  hid_t dxpl = H5Pcreate(H5P_DATASET_XFER);
  H5Pset_buffer(dxpl, 1 << 16, nullptr, nullptr);
  Builder b{in, dxpl};
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  // Built in memory (core driver, no backing store) and written with one fwrite: on this
  // loaded machine file creation through the sec2 driver cost ~13 ms of system time per input.
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_fapl_core(fapl, 1 << 16, 0);
  hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Pclose(fapl);
  if (file < 0) return false;
  const int format = static_cast<int>(b.integer(in.ConsumeBool() ? 2 : 1));
  const int cells = static_cast<int>(b.integer(in.ConsumeIntegralInRange<int>(1, 6)));
  const int N = static_cast<int>(b.integer(in.ConsumeIntegralInRange<int>(1, 5)));
  const int dims = static_cast<int>(b.integer(in.ConsumeIntegralInRange<int>(2, 3)));
  const bool periodic = in.ConsumeBool();
  const int box_dim = static_cast<int>(b.integer(format == 1 ? dims : 3));
  {
    hid_t h = b.group(file, "h5md");
    const int version[2] = {static_cast<int>(b.integer(1)), 1};
    b.array(h, "version", H5T_NATIVE_INT, version, 2, true);
    hid_t c = b.group(h, "creator");
    b.strings(c, "name", {"myxo"}, true, false);
    b.strings(c, "version", {in.ConsumeRandomLengthString(16)}, true, false);
    H5Gclose(c);
    H5Gclose(h);
  }
  {
    hid_t box = b.group(file, "particles/cells/box");
    b.array(box, "dimension", H5T_NATIVE_INT, &box_dim, 0, true);
    const std::string kind = in.ConsumeIntegralInRange<int>(0, 8) == 0 ? in.ConsumeRandomLengthString(9)
                             : periodic                                ? "periodic" : "none";
    std::vector<std::string> bound(static_cast<size_t>(in.ConsumeIntegralInRange<int>(0, 8) ? 3 : in.ConsumeIntegralInRange<int>(1, 4)), kind);
    // Format 2: z is "none" (D59); a 3D file may also carry the pre-D59 z = x, y.
    if (format != 1 && bound.size() == 3 && (dims == 2 || in.ConsumeBool())) bound[2] = "none";
    b.strings(box, "boundary", bound, true, true);
    H5Gclose(box);
  }
  hid_t par = b.group(file, "parameters");
  b.array(par, "myxo_format", H5T_NATIVE_INT, &format, 0, true);
  b.scalar(par, "cells", H5T_NATIVE_INT, &cells);
  b.scalar(par, "N", H5T_NATIVE_INT, &N);
  b.scalar(par, "dimension", H5T_NATIVE_INT, &dims);
  const double width = b.real(0.5e-6);
  b.scalar(par, "width", H5T_NATIVE_DOUBLE, &width);
  const double box[3] = {b.real(50e-6), b.real(50e-6), b.real(periodic && dims == 3 ? 50e-6 : 0.0)};
  b.array(par, "box", H5T_NATIVE_DOUBLE, box, 3, false);
  b.strings(par, "scenario", {in.ConsumeRandomLengthString(64)}, false, false);
  b.strings(par, "parameters_json", {"{}"}, false, false);
  H5Gclose(par);

  // Shapes of the stored frames: mostly those the parameters imply (when small), else small.
  const auto small = [](long long v) { return v >= 1 && v <= 8 ? static_cast<hsize_t>(v) : hsize_t{2}; };
  const hsize_t sc = in.ConsumeIntegralInRange<int>(0, 10) ? small(cells) : in.ConsumeIntegralInRange<hsize_t>(0, 9);
  const hsize_t sn = in.ConsumeIntegralInRange<int>(0, 10) ? small(N) : in.ConsumeIntegralInRange<hsize_t>(0, 9);
  const hsize_t cols = in.ConsumeIntegralInRange<int>(0, 10) ? (format == 1 ? small(dims) : 3) : in.ConsumeIntegralInRange<hsize_t>(0, 4);
  const hsize_t rows = in.ConsumeIntegralInRange<hsize_t>(0, 4);
  const double dt = b.real(60.0);
  b.series(file, "particles/cells/position", H5T_NATIVE_DOUBLE, {sc * sn, cols}, rows, dt);
  b.series(file, "observables/direction", H5T_NATIVE_INT8, {sc}, rows, dt);
  if (in.ConsumeBool()) b.series(file, "particles/cells/velocity", H5T_NATIVE_DOUBLE, {sc * sn, cols}, rows, dt);
  if (in.ConsumeBool()) b.series(file, "observables/cluster", H5T_NATIVE_INT32, {sc}, rows, dt);
  if (in.ConsumeBool()) b.series(file, "observables/segment_energy", H5T_NATIVE_DOUBLE, {sc * (sn ? sn - 1 : 0)}, rows, dt);
  if (periodic && format != 1) b.series(file, "particles/cells/box/edges", H5T_NATIVE_DOUBLE, {3, 3}, rows, dt);
  if (in.ConsumeBool()) {
    hid_t g = b.group(file, "checkpoint");
    const double t = rows ? static_cast<double>(rows - 1) * dt : 0.0;
    const int64_t step = rows ? static_cast<int64_t>(rows - 1) * 10 : 0;
    const double h = b.real(1.0);
    const uint64_t rng = in.ConsumeIntegral<uint64_t>();
    b.array(g, "time", H5T_NATIVE_DOUBLE, &t, 0, true);
    b.array(g, "step", H5T_NATIVE_INT64, &step, 0, true);
    b.array(g, "next_step_size", H5T_NATIVE_DOUBLE, &h, 0, true);
    b.array(g, "rng_state", H5T_NATIVE_UINT64, &rng, 0, true);
    const hsize_t n = in.ConsumeIntegralInRange<int>(0, 5) ? sc : sc + 1;
    std::vector<double> v(n ? n : 1, b.real(30.0));
    b.array(g, "t_last_reversal", H5T_NATIVE_DOUBLE, v.data(), n, false);
    b.array(g, "T_R", H5T_NATIVE_DOUBLE, v.data(), n, false);
    H5Gclose(g);
  }
  H5Fflush(file, H5F_SCOPE_GLOBAL);
  const ssize_t n = H5Fget_file_image(file, nullptr, 0);
  std::vector<char> image(n > 0 ? static_cast<size_t>(n) : 0);
  if (n > 0 && H5Fget_file_image(file, image.data(), image.size()) != n) b.ok = false;
  H5Fclose(file);
  H5Pclose(dxpl);
  H5Eclear2(H5E_DEFAULT);
  if (!b.ok || image.empty()) return false;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return false;
  const bool written = std::fwrite(image.data(), 1, image.size(), f) == image.size();
  return std::fclose(f) == 0 && written;
}

}  // namespace myxo::fuzz
