// Trajectory I/O: H5MD writer/reader round trips, append, interrupted runs, checkpoints, CSV input.
#include <doctest/doctest.h>
#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include "myxo/csv_cells.hpp"
#include "support/test_support.hpp"
#include "myxo/h5md.hpp"

using namespace myxo;
using myxo::test::contains;
using myxo::test::error_of;
namespace fs = std::filesystem;

namespace {

// Scratch directory for this file's test cases.
struct Scratch : myxo::test::Scratch {
  Scratch() : myxo::test::Scratch("myxo_test_io_") {}
};

// tests/data/h5md_format1.h5 was written from make_meta(true), make_frame and make_ck by the
// format-1 writer: changing them changes what that test expects.
TrajectoryMeta make_meta(bool periodic, int cells = 3, int N = 4) {
  TrajectoryMeta m;
  m.cells = cells;
  m.N = N;
  m.periodic = periodic;
  if (periodic) {
    m.box[0] = 50e-6;
    m.box[1] = 1.0 / 3.0 * 1e-4;
  }
  m.width = 0.5e-6;
  m.scenario_text = "# scénario µm\n[cells]\ncount = 3\n\"quoted\" = 'x'\n";
  m.parameters_json = R"({"v_b": 6.666666666666667e-08, "N": 4})";
  m.creator_version = "0.1.0-test";
  return m;
}

// Deterministic, awkward doubles (non-round, negative, tiny, huge) so that bit-exactness matters.
double value(int frame, int i, int salt) {
  double x = std::sin(1.0 + frame * 7.31 + i * 0.917 + salt * 3.3) * 1e-5 / 3.0;
  if (i % 7 == 3) x = -std::ldexp(1.0, -1060 + frame);  // subnormal
  if (i % 11 == 5) x = 1e300 / (frame + 3);
  return x;
}

Frame make_frame(const TrajectoryMeta& m, int k, double t, bool optional) {
  Frame f;
  f.time = t;
  f.N = m.N;
  f.dims = m.dims;
  f.periodic = m.periodic;
  for (int d = 0; d < 3; ++d) f.box[d] = m.box[d];
  f.width = m.width;
  const int p = m.cells * m.N;
  for (int i = 0; i < p * m.dims; ++i) f.position.push_back(value(k, i, 0));
  for (int c = 0; c < m.cells; ++c) f.direction.push_back(static_cast<int8_t>((c + k) % 2 ? 1 : -1));
  if (optional) {
    for (int i = 0; i < p * m.dims; ++i) f.velocity.push_back(value(k, i, 1) / 60);
    for (int c = 0; c < m.cells; ++c) f.cluster.push_back(c == 0 ? -1 : 1000 * k + c);
    for (int i = 0; i < m.cells * (m.N - 1); ++i) f.segment_energy.push_back(value(k, i, 2) * 1e-15);
  }
  return f;
}

Checkpoint make_ck(const TrajectoryMeta& m, double t, int64_t step) {
  Checkpoint ck;
  ck.time = t;
  ck.step = step;
  ck.next_step_size = 1.875 / 3.0 + t;
  ck.rng_state = 0xFEDCBA9876543210ULL + static_cast<uint64_t>(step);  // > 2^63: must stay unsigned
  for (int c = 0; c < m.cells; ++c) {
    ck.t_last_reversal.push_back(t - 0.1 * c - 1.0 / 7.0);
    ck.T_R.push_back(c == 1 ? std::numeric_limits<double>::infinity() : 480.0 / 7.0 + c);
  }
  return ck;
}

template <class T>
bool bit_equal(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void check_same(const Frame& a, const Frame& b) {
  CHECK(std::memcmp(&a.time, &b.time, sizeof(double)) == 0);
  CHECK(a.N == b.N);
  CHECK(a.dims == b.dims);
  CHECK(a.periodic == b.periodic);
  CHECK(std::memcmp(a.box, b.box, sizeof a.box) == 0);
  CHECK(a.width == b.width);
  CHECK(bit_equal(a.position, b.position));
  CHECK(bit_equal(a.direction, b.direction));
  CHECK(bit_equal(a.velocity, b.velocity));
  CHECK(bit_equal(a.cluster, b.cluster));
  CHECK(bit_equal(a.segment_energy, b.segment_energy));
}

void check_same(const Checkpoint& a, const Checkpoint& b) {
  CHECK(a.time == b.time);
  CHECK(a.step == b.step);
  CHECK(a.next_step_size == b.next_step_size);
  CHECK(a.rng_state == b.rng_state);
  CHECK(bit_equal(a.t_last_reversal, b.t_last_reversal));
  CHECK(bit_equal(a.T_R, b.T_R));
}


const double zero = 0.0;

int read_int_attr(hid_t f, const char* obj, const char* name) {
  int v = -1;
  hid_t a = H5Aopen_by_name(f, obj, name, H5P_DEFAULT, H5P_DEFAULT);
  if (a < 0) return -1;
  H5Aread(a, H5T_NATIVE_INT, &v);
  H5Aclose(a);
  return v;
}

std::vector<std::string> read_boundary(hid_t f) {
  hid_t a = H5Aopen_by_name(f, "particles/cells/box", "boundary", H5P_DEFAULT, H5P_DEFAULT);
  if (a < 0) return {};
  hid_t sp = H5Aget_space(a);
  std::vector<char*> buf(static_cast<size_t>(H5Sget_simple_extent_npoints(sp)));
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, H5T_VARIABLE);
  H5Aread(a, t, buf.data());
  std::vector<std::string> out;
  for (char* c : buf) {
    out.emplace_back(c ? c : "");
    H5free_memory(c);
  }
  H5Tclose(t);
  H5Sclose(sp);
  H5Aclose(a);
  return out;
}

void set_int_attr(const std::string& path, const char* obj, const char* name, int v) {
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  REQUIRE(f >= 0);
  hid_t o = H5Oopen(f, obj, H5P_DEFAULT);
  hid_t a = H5Aopen(o, name, H5P_DEFAULT);
  REQUIRE(a >= 0);
  CHECK(H5Awrite(a, H5T_NATIVE_INT, &v) >= 0);
  H5Aclose(a);
  H5Oclose(o);
  H5Fclose(f);
}

}  // namespace

TEST_CASE("h5md: round trip of 3 frames without optional fields is bit-exact") {
  Scratch tmp;
  const auto path = tmp("plain.h5");
  const auto m = make_meta(true);
  const double times[3] = {0.0, 1.0 / 3.0, 2.0 / 3.0 + 1e-9};
  {
    TrajectoryWriter w(path, m);
    for (int k = 0; k < 3; ++k) w.write(make_frame(m, k, times[k], false), 100 * k + 7);
    CHECK(w.frames() == 3);
    w.close();
  }
  TrajectoryReader r(path);
  CHECK(r.frames() == 3);
  CHECK(r.meta().cells == m.cells);
  CHECK(r.meta().N == m.N);
  CHECK(r.meta().dims == 2);
  CHECK(r.dimension() == 2);
  CHECK(r.format() == 2);
  CHECK(r.meta().periodic);
  CHECK(std::memcmp(r.meta().box, m.box, sizeof m.box) == 0);
  CHECK(r.meta().width == m.width);
  CHECK(r.meta().scenario_text == m.scenario_text);
  CHECK(r.meta().parameters_json == m.parameters_json);
  CHECK(r.meta().creator == "myxo");
  CHECK(r.meta().creator_version == "0.1.0-test");
  CHECK(bit_equal(r.times(), std::vector<double>(times, times + 3)));
  CHECK(r.steps() == std::vector<int64_t>{7, 107, 207});
  for (int k = 0; k < 3; ++k) check_same(r.read(k), make_frame(m, k, times[k], false));
  check_same(r.read(-1), make_frame(m, 2, times[2], false));
  CHECK(r.read(0).velocity.empty());
  CHECK_THROWS_AS(r.read(3), std::out_of_range);
  CHECK_THROWS_AS(r.read(-4), std::out_of_range);
  CHECK_FALSE(r.has_checkpoint());
  CHECK_THROWS(r.checkpoint());
}

TEST_CASE("h5md: round trip of 3 frames with velocity, cluster and segment_energy") {
  Scratch tmp;
  const auto path = tmp("optional.h5");
  const auto m = make_meta(false, 5, 3);
  {
    TrajectoryWriter w(path, m);
    for (int k = 0; k < 3; ++k) w.write(make_frame(m, k, 10.0 * k, true), k);
  }  // destructor closes
  TrajectoryReader r(path);
  REQUIRE(r.frames() == 3);
  CHECK_FALSE(r.meta().periodic);
  for (int k = 0; k < 3; ++k) {
    Frame f = r.read(k);
    CHECK(f.velocity.size() == f.position.size());
    CHECK(f.segment_energy.size() == 5u * 2u);
    check_same(f, make_frame(m, k, 10.0 * k, true));
  }
}

TEST_CASE("h5md: the H5MD layout is where docs/FORMAT.md says") {
  Scratch tmp;
  const auto path = tmp("layout.h5");
  const auto m = make_meta(true);
  {
    TrajectoryWriter w(path, m);
    for (int k = 0; k < 2; ++k) w.write(make_frame(m, k, k, true), k);
  }
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(f >= 0);
  for (const char* p : {"h5md", "h5md/author", "h5md/creator", "particles/cells/box", "particles/cells/box/edges/value",
                        "particles/cells/box/edges/step", "particles/cells/box/edges/time", "parameters/dimension",
                        "particles/cells/position/value", "particles/cells/position/step",
                        "particles/cells/position/time", "particles/cells/velocity/value",
                        "observables/direction/value", "observables/cluster/value",
                        "observables/segment_energy/value", "parameters/N", "parameters/cells", "parameters/width",
                        "parameters/scenario", "parameters/parameters_json"}) {
    INFO(p);
    CHECK(H5Oexists_by_name(f, p, H5P_DEFAULT) > 0);
  }
  int version[2] = {0, 0};
  hid_t a = H5Aopen_by_name(f, "h5md", "version", H5P_DEFAULT, H5P_DEFAULT);
  REQUIRE(a >= 0);
  H5Aread(a, H5T_NATIVE_INT, version);
  H5Aclose(a);
  CHECK(version[0] == 1);
  CHECK(version[1] == 1);
  CHECK(read_int_attr(f, "parameters", "myxo_format") == 2);
  CHECK(read_int_attr(f, "particles/cells/box", "dimension") == 3);
  CHECK(read_boundary(f) == std::vector<std::string>{"periodic", "periodic", "none"});
  int dimension = 0;
  hid_t dd = H5Dopen2(f, "parameters/dimension", H5P_DEFAULT);
  REQUIRE(dd >= 0);
  H5Dread(dd, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, &dimension);
  H5Dclose(dd);
  CHECK(dimension == 2);
  hid_t d = H5Dopen2(f, "particles/cells/position/value", H5P_DEFAULT);
  CHECK(H5Aexists(d, "unit") == 0);  // MDAnalysis refuses "m": see docs/FORMAT.md
  hid_t s = H5Dget_space(d);
  hsize_t dims[3], maxdims[3];
  REQUIRE(H5Sget_simple_extent_ndims(s) == 3);
  H5Sget_simple_extent_dims(s, dims, maxdims);
  CHECK(dims[0] == 2);
  CHECK(dims[1] == 12);
  CHECK(dims[2] == 3);
  CHECK(maxdims[0] == H5S_UNLIMITED);
  hid_t pl = H5Dget_create_plist(d);
  hsize_t chunk[3];
  REQUIRE(H5Pget_chunk(pl, 3, chunk) == 3);
  CHECK(chunk[0] == 1);
  hid_t t = H5Dget_type(d);
  CHECK(H5Tequal(t, H5T_IEEE_F64LE) > 0);
  // x, y as written, z = 0
  std::vector<double> xyz(2 * 12 * 3);
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, xyz.data());
  for (int k = 0; k < 2; ++k) {
    const Frame fr = make_frame(m, k, k, true);
    for (int i = 0; i < 12; ++i) {
      const size_t r = static_cast<size_t>((k * 12 + i) * 3);
      CHECK(std::memcmp(&xyz[r], &fr.position[static_cast<size_t>(2 * i)], 2 * sizeof(double)) == 0);
      CHECK(std::memcmp(&xyz[r + 2], &zero, sizeof(double)) == 0);
    }
  }
  H5Tclose(t);
  H5Pclose(pl);
  H5Sclose(s);
  H5Dclose(d);
  d = H5Dopen2(f, "particles/cells/velocity/value", H5P_DEFAULT);
  s = H5Dget_space(d);
  H5Sget_simple_extent_dims(s, dims, nullptr);
  CHECK(dims[2] == 3);
  H5Sclose(s);
  H5Dclose(d);
  d = H5Dopen2(f, "observables/direction/value", H5P_DEFAULT);
  t = H5Dget_type(d);
  CHECK(H5Tequal(t, H5T_STD_I8LE) > 0);
  H5Tclose(t);
  H5Dclose(d);
  // time-dependent box edges, one diagonal 3x3 matrix per frame; z edge = cell width
  d = H5Dopen2(f, "particles/cells/box/edges/value", H5P_DEFAULT);
  REQUIRE(d >= 0);
  s = H5Dget_space(d);
  REQUIRE(H5Sget_simple_extent_ndims(s) == 3);
  H5Sget_simple_extent_dims(s, dims, nullptr);
  CHECK(dims[0] == 2);
  CHECK(dims[1] == 3);
  CHECK(dims[2] == 3);
  double edges[2][9];
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, edges);
  for (auto& e : edges)
    CHECK(std::vector<double>(e, e + 9) == std::vector<double>{m.box[0], 0, 0, 0, m.box[1], 0, 0, 0, m.width});
  H5Sclose(s);
  H5Dclose(d);
  H5Fclose(f);
}

TEST_CASE("h5md: writer rejects frames that do not match the file") {
  Scratch tmp;
  const auto m = make_meta(true);
  TrajectoryWriter w(tmp("bad.h5"), m);
  Frame wrongN = make_frame(m, 0, 0, false);
  wrongN.N = 5;
  CHECK(contains(error_of([&] { w.write(wrongN, 0); }), "N=5"));
  Frame short_dir = make_frame(m, 0, 0, false);
  short_dir.direction.pop_back();
  CHECK(contains(error_of([&] { w.write(short_dir, 0); }), "direction"));
  Frame other_box = make_frame(m, 0, 0, false);
  other_box.box[0] *= 2;
  CHECK(contains(error_of([&] { w.write(other_box, 0); }), "box"));
  w.write(make_frame(m, 0, 1.0, true), 0);
  CHECK(contains(error_of([&] { w.write(make_frame(m, 1, 1.0, true), 1); }), "time must increase"));
  CHECK(contains(error_of([&] { w.write(make_frame(m, 1, 2.0, false), 1); }), "lacks velocity"));
  Checkpoint ck = make_ck(m, 3.0, 2);
  CHECK(contains(error_of([&] { w.write(make_frame(m, 1, 2.0, true), 2, &ck); }), "checkpoint"));
  w.write(make_frame(m, 1, 2.0, true), 1);
  CHECK(w.frames() == 2);
  w.close();
  CHECK(contains(error_of([&] { w.write(make_frame(m, 2, 3.0, true), 2); }), "after close"));
  CHECK(TrajectoryReader(tmp("bad.h5")).frames() == 2);
}

TEST_CASE("h5md: create refuses an existing file unless overwrite") {
  Scratch tmp;
  const auto path = tmp("exists.h5");
  const auto m = make_meta(false);
  { TrajectoryWriter w(path, m); w.write(make_frame(m, 0, 0, false), 0); }
  CHECK(contains(error_of([&] { TrajectoryWriter w(path, m, false); }), "exists"));
  CHECK(TrajectoryReader(path).frames() == 1);  // untouched
  { TrajectoryWriter w(path, m, true); }
  CHECK(TrajectoryReader(path).frames() == 0);  // replaced
}

TEST_CASE("h5md: checkpoint round trip, overwritten at each frame") {
  Scratch tmp;
  const auto path = tmp("ck.h5");
  const auto m = make_meta(true);
  {
    TrajectoryWriter w(path, m);
    for (int k = 0; k < 3; ++k) {
      Checkpoint ck = make_ck(m, 2.0 * k, 40 * k);
      w.write(make_frame(m, k, 2.0 * k, false), 40 * k, &ck);
    }
  }
  {
    TrajectoryReader r(path);
    REQUIRE(r.has_checkpoint());
    CHECK(r.checkpoint_frame() == 2);
    check_same(r.checkpoint(), make_ck(m, 4.0, 80));
    CHECK(std::isinf(r.checkpoint().T_R[1]));
  }
  // A frame written without a checkpoint leaves the previous one, still tied to its frame.
  {
    auto w = TrajectoryWriter::append(path, 1e9);
    w.write(make_frame(m, 3, 6.0, false), 120);
  }
  TrajectoryReader r(path);
  CHECK(r.frames() == 4);
  REQUIRE(r.has_checkpoint());
  CHECK(r.checkpoint_frame() == 2);
  check_same(r.checkpoint(), make_ck(m, 4.0, 80));
  // checkpoint vectors must have one value per cell
  TrajectoryWriter w(tmp("ck2.h5"), m);
  Checkpoint bad = make_ck(m, 0, 0);
  bad.T_R.pop_back();
  CHECK(contains(error_of([&] { w.write(make_frame(m, 0, 0, false), 0, &bad); }), "T_R"));
}

TEST_CASE("h5md: append after a time drops later frames and continues") {
  Scratch tmp;
  const auto path = tmp("append.h5");
  const auto m = make_meta(false, 2, 3);
  {
    TrajectoryWriter w(path, m);
    for (int k = 0; k < 5; ++k) {
      Checkpoint ck = make_ck(m, k, k);
      w.write(make_frame(m, k, k, true), k, &ck);
    }
  }
  {
    auto w = TrajectoryWriter::append(path, 2.0);
    CHECK(w.frames() == 3);
    TrajectoryReader mid(path);  // the drop is already on disk
    CHECK(mid.frames() == 3);
    CHECK_FALSE(mid.has_checkpoint());  // its frame (t=4) was dropped
    CHECK(contains(error_of([&] { w.write(make_frame(m, 9, 2.0, true), 9); }), "time must increase"));
    w.write(make_frame(m, 10, 2.5, true), 25);
    Checkpoint ck = make_ck(m, 3.5, 35);
    w.write(make_frame(m, 11, 3.5, true), 35, &ck);
  }
  {
    TrajectoryReader r(path);  // scoped: HDF5 cannot reopen a file read-write while it is open read-only
    REQUIRE(r.frames() == 5);
    CHECK(r.times() == std::vector<double>{0, 1, 2, 2.5, 3.5});
    CHECK(r.steps() == std::vector<int64_t>{0, 1, 2, 25, 35});
    for (int k = 0; k < 3; ++k) check_same(r.read(k), make_frame(m, k, k, true));
    check_same(r.read(3), make_frame(m, 10, 2.5, true));
    check_same(r.read(4), make_frame(m, 11, 3.5, true));
    REQUIRE(r.has_checkpoint());
    check_same(r.checkpoint(), make_ck(m, 3.5, 35));
  }

  SUBCASE("after the last frame keeps everything, including the checkpoint") {
    { auto w = TrajectoryWriter::append(path, 3.5); CHECK(w.frames() == 5); }
    TrajectoryReader again(path);
    CHECK(again.frames() == 5);
    CHECK(again.has_checkpoint());
  }
  SUBCASE("before the first frame empties the file; the next frame decides the optional fields") {
    {
      auto w = TrajectoryWriter::append(path, -1.0);
      CHECK(w.frames() == 0);
      w.write(make_frame(m, 20, 0.0, false), 0);
    }
    TrajectoryReader again(path);
    CHECK(again.frames() == 1);
    check_same(again.read(0), make_frame(m, 20, 0.0, false));
  }
  SUBCASE("checks the run's meta when given") {
    auto other = m;
    other.N = 4;
    CHECK(contains(error_of([&] { TrajectoryWriter::append(path, 10, other); }), "N=3"));
    CHECK_NOTHROW(TrajectoryWriter::append(path, 10, m));
  }
}

TEST_CASE("h5md: a file whose writer was killed (never closed) reads up to its last frame") {
  Scratch tmp;
  const auto path = tmp("killed.h5");
  const auto m = make_meta(true);
  std::fflush(nullptr);
  pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {  // child: write 3 frames, then die without closing anything
    int rc = 0;
    try {
      auto* w = new TrajectoryWriter(path, m);  // leaked on purpose: no destructor, no H5Fclose
      for (int k = 0; k < 3; ++k) {
        Checkpoint ck = make_ck(m, k, k);
        w->write(make_frame(m, k, k, true), k, &ck);
      }
    } catch (...) {
      rc = 3;
    }
    std::_Exit(rc);
  }
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
  {
    TrajectoryReader r(path);
    REQUIRE(r.frames() == 3);
    for (int k = 0; k < 3; ++k) check_same(r.read(k), make_frame(m, k, k, true));
    REQUIRE(r.has_checkpoint());
    check_same(r.checkpoint(), make_ck(m, 2, 2));
  }
  // and the run can be resumed
  {
    auto w = TrajectoryWriter::append(path, 2.0);
    w.write(make_frame(m, 3, 3.0, true), 3);
  }
  CHECK(TrajectoryReader(path).frames() == 4);
}

TEST_CASE("h5md: a frame cut off between value and step/time is not counted") {
  Scratch tmp;
  const auto path = tmp("partial.h5");
  const auto m = make_meta(false);
  {
    TrajectoryWriter w(path, m);
    for (int k = 0; k < 2; ++k) w.write(make_frame(m, k, k, false), k);
  }
  {  // simulate a kill inside write(): the third frame's values exist, step only for position, no time
    hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    REQUIRE(f >= 0);
    for (const char* p : {"particles/cells/position/value", "observables/direction/value",
                          "particles/cells/position/step"}) {
      hid_t d = H5Dopen2(f, p, H5P_DEFAULT);
      hid_t s = H5Dget_space(d);
      hsize_t dims[3];
      int rank = H5Sget_simple_extent_dims(s, dims, nullptr);
      REQUIRE(rank >= 1);
      dims[0] = 3;
      REQUIRE(H5Dset_extent(d, dims) >= 0);
      H5Sclose(s);
      H5Dclose(d);
    }
    H5Fclose(f);
  }
  {
    TrajectoryReader r(path);
    CHECK(r.frames() == 2);
    CHECK(r.times().size() == 2u);
    check_same(r.read(-1), make_frame(m, 1, 1, false));
  }
  {
    auto w = TrajectoryWriter::append(path, 1e9);
    CHECK(w.frames() == 2);
    w.write(make_frame(m, 2, 2, false), 2);
  }
  TrajectoryReader r(path);
  REQUIRE(r.frames() == 3);
  check_same(r.read(2), make_frame(m, 2, 2, false));
}

TEST_CASE("h5md: reader rejects missing, non-HDF5 and non-myxo files with a clear message") {
  Scratch tmp;
  const auto missing = tmp("nope.h5");
  std::string e = error_of([&] { TrajectoryReader r(missing); });
  CHECK(contains(e, missing + ": cannot open"));
  CHECK(contains(e, "no such file"));
  CHECK(contains(error_of([&] { TrajectoryWriter::append(missing, 0); }), missing + ": cannot open"));

  const auto text = tmp("text.h5");
  std::ofstream(text) << "hello\n";
  e = error_of([&] { TrajectoryReader r(text); });
  CHECK(contains(e, text + ": not an H5MD myxo trajectory: not an HDF5 file"));

  const auto other = tmp("other.h5");
  {
    hid_t f = H5Fcreate(other.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(f >= 0);
    hid_t g = H5Gcreate2(f, "data", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(g);
    H5Fclose(f);
  }
  e = error_of([&] { TrajectoryReader r(other); });
  CHECK(contains(e, other + ": not an H5MD myxo trajectory: missing group /h5md"));
  CHECK(contains(error_of([&] { TrajectoryWriter::append(other, 0); }), "not an H5MD myxo trajectory"));

  // An H5MD file from another program (h5md group but no myxo parameters).
  const auto foreign = tmp("foreign.h5");
  {
    hid_t f = H5Fcreate(foreign.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    hid_t g = H5Gcreate2(f, "h5md", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    hsize_t two = 2;
    hid_t sp = H5Screate_simple(1, &two, nullptr);
    hid_t a = H5Acreate2(g, "version", H5T_STD_I32LE, sp, H5P_DEFAULT, H5P_DEFAULT);
    const int v[2] = {1, 1};
    H5Awrite(a, H5T_NATIVE_INT, v);
    H5Aclose(a);
    H5Sclose(sp);
    hid_t c = H5Gcreate2(g, "creator", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(c);
    H5Gclose(g);
    H5Fclose(f);
  }
  e = error_of([&] { TrajectoryReader r(foreign); });
  CHECK(contains(e, foreign + ": not an H5MD myxo trajectory: missing attribute name"));
}

TEST_CASE("h5md: a format-1 file (2 columns, written by the previous writer) reads and appends bit-exact") {
  // tests/data/h5md_format1.h5: make_meta(true), frames k = 0, 1, 2 of make_frame(.., true) at
  // `times`, step 100k+7, each with make_ck; written by myxo f172de6 (myxo_format 1).
  Scratch tmp;
  const auto path = tmp("format1.h5");
  fs::copy_file(std::string(MYXO_SOURCE_DIR) + "/tests/data/h5md_format1.h5", path);
  const auto m = make_meta(true);
  const double times[3] = {0.0, 1.0 / 3.0, 2.0 / 3.0 + 1e-9};
  {
    TrajectoryReader r(path);
    CHECK(r.format() == 1);
    CHECK(r.dimension() == 2);
    CHECK(r.meta().periodic);
    CHECK(std::memcmp(r.meta().box, m.box, sizeof m.box) == 0);
    CHECK(r.meta().scenario_text == m.scenario_text);
    REQUIRE(r.frames() == 3);
    CHECK(bit_equal(r.times(), std::vector<double>(times, times + 3)));
    CHECK(r.steps() == std::vector<int64_t>{7, 107, 207});
    for (int k = 0; k < 3; ++k) check_same(r.read(k), make_frame(m, k, times[k], true));
    REQUIRE(r.has_checkpoint());
    CHECK(r.checkpoint_frame() == 2);
    check_same(r.checkpoint(), make_ck(m, times[2], 207));
  }
  {  // --resume of an old run continues in the file's own layout
    auto w = TrajectoryWriter::append(path, times[1], m);
    CHECK(w.format() == 1);
    CHECK(w.frames() == 2);
    w.write(make_frame(m, 5, 0.5, true), 150);
  }
  TrajectoryReader r(path);
  CHECK(r.format() == 1);
  REQUIRE(r.frames() == 3);
  check_same(r.read(1), make_frame(m, 1, times[1], true));
  check_same(r.read(2), make_frame(m, 5, 0.5, true));
  CHECK_FALSE(r.has_checkpoint());  // its frame was dropped
}

TEST_CASE("h5md: a 3D state round-trips its z column and reports dimension 3") {
  Scratch tmp;
  const auto path = tmp("3d.h5");
  auto m = make_meta(true, 2, 3);
  m.dims = 3;
  m.box[2] = 7e-6;
  {
    TrajectoryWriter w(path, m);
    for (int k = 0; k < 2; ++k) w.write(make_frame(m, k, k, true), k);
  }
  {
    TrajectoryReader r(path);
    CHECK(r.dimension() == 3);
    CHECK(r.meta().dims == 3);
    REQUIRE(r.frames() == 2);
    for (int k = 0; k < 2; ++k) {
      Frame f = r.read(k);
      CHECK(f.position.size() == 2u * 3u * 3u);
      check_same(f, make_frame(m, k, k, true));
    }
  }
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(f >= 0);
  CHECK(read_boundary(f) == std::vector<std::string>{"periodic", "periodic", "none"});  // z never wraps (D59)
  double edges[9];
  hid_t d = H5Dopen2(f, "particles/cells/box/edges/value", H5P_DEFAULT);
  hid_t fsp = H5Dget_space(d);
  const hsize_t start[3] = {1, 0, 0}, count[3] = {1, 3, 3};
  H5Sselect_hyperslab(fsp, H5S_SELECT_SET, start, nullptr, count, nullptr);
  hid_t msp = H5Screate_simple(3, count, nullptr);
  H5Dread(d, H5T_NATIVE_DOUBLE, msp, fsp, H5P_DEFAULT, edges);
  CHECK(std::vector<double>(edges, edges + 9) == std::vector<double>{m.box[0], 0, 0, 0, m.box[1], 0, 0, 0, 7e-6});
  H5Sclose(msp);
  H5Sclose(fsp);
  H5Dclose(d);
  H5Fclose(f);
  // A 3D file written before D59 (z "periodic" like x and y) still reads; a 2D one may not.
  auto set_boundary = [&](const char* z) {  // rewritten as delete + create: HDF5 1.10's H5Awrite
    hid_t g = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);  // fails on this attribute in place
    REQUIRE(g >= 0);
    hid_t box = H5Gopen2(g, "particles/cells/box", H5P_DEFAULT);
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, H5T_VARIABLE);
    const hsize_t three = 3;
    hid_t sp = H5Screate_simple(1, &three, nullptr);
    REQUIRE(H5Adelete(box, "boundary") >= 0);
    hid_t a = H5Acreate2(box, "boundary", t, sp, H5P_DEFAULT, H5P_DEFAULT);
    const char* v[3] = {"periodic", "periodic", z};
    REQUIRE(H5Awrite(a, t, v) >= 0);
    H5Aclose(a);
    H5Sclose(sp);
    H5Tclose(t);
    H5Gclose(box);
    H5Fclose(g);
  };
  set_boundary("periodic");
  CHECK(TrajectoryReader(path).frames() == 2);
  set_boundary("x");
  CHECK_THROWS_WITH_AS(TrajectoryReader{path}, doctest::Contains("z \"none\""), std::runtime_error);
}

TEST_CASE("h5md: an unknown myxo_format is refused with the supported range") {
  Scratch tmp;
  const auto path = tmp("future.h5");
  const auto m = make_meta(false);
  { TrajectoryWriter w(path, m); w.write(make_frame(m, 0, 0, false), 0); }
  set_int_attr(path, "parameters", "myxo_format", 3);
  const std::string e = error_of([&] { TrajectoryReader r(path); });
  CHECK(contains(e, path + ": not an H5MD myxo trajectory: myxo_format 3 is not supported (this myxo reads 1 to 2)"));
}

// ---------------------------------------------------------------- CSV

namespace {
std::string write_text(const Scratch& tmp, const std::string& name, const std::string& text) {
  const auto p = tmp(name);
  std::ofstream(p, std::ios::binary) << text;
  return p;
}
std::string csv_error(const Scratch& tmp, const std::string& text) {
  const auto p = write_text(tmp, "bad.csv", text);
  return error_of([&] { read_cells_csv(p); });
}
}  // namespace

TEST_CASE("csv: happy path, micrometres become metres") {
  Scratch tmp;
  const auto p = write_text(tmp, "cells.csv",
                            "# two cells heading into each other\r\n"
                            "cell,particle,x_um,y_um,direction\r\n"
                            "0,0,-2.5,0,+1\r\n"
                            "0,1,-3.0,0.0,+1\r\n"
                            "0,2,-3.5,1e-1,1\r\n"
                            "\r\n"
                            " 1 , 0 , 2.5 , 0 , -1 \r\n"
                            "1,1,3.0,0,-1\r\n"
                            "1,2,3.5,-0.25,-1\r\n");
  CsvCells c = read_cells_csv(p);
  CHECK(c.cells == 2);
  CHECK(c.N == 3);
  REQUIRE(c.xy_m.size() == 12u);
  const double expect_um[12] = {-2.5, 0, -3.0, 0, -3.5, 0.1, 2.5, 0, 3.0, 0, 3.5, -0.25};
  for (int i = 0; i < 12; ++i) CHECK(c.xy_m[static_cast<size_t>(i)] == doctest::Approx(expect_um[i] * 1e-6).epsilon(1e-15));
  CHECK(c.xy_m[0] == doctest::Approx(-2.5e-6).epsilon(1e-15));
  CHECK(c.direction == std::vector<int>{1, -1});
}

TEST_CASE("csv: each error names the file, the line and the problem") {
  Scratch tmp;
  const std::string h = "cell,particle,x_um,y_um,direction\n";
  const auto where = [&](int line) { return tmp("bad.csv") + ":" + std::to_string(line) + ": "; };
  std::string e;

  e = error_of([&] { read_cells_csv(tmp("missing.csv")); });
  CHECK(contains(e, tmp("missing.csv") + ": cannot open"));

  e = csv_error(tmp, "cell,particle,x,y\n0,0,1,1,1\n");
  CHECK(contains(e, where(1) + "expected header"));

  e = csv_error(tmp, "");
  CHECK(contains(e, "empty file"));

  e = csv_error(tmp, h);
  CHECK(contains(e, where(1) + "no particle rows"));

  e = csv_error(tmp, h + "0,0,1,1,1\n0,2,1,1,1\n");  // missing particle 1
  CHECK(contains(e, where(3) + "cell 0: missing particle 1"));

  e = csv_error(tmp, h + "0,0,1,1,1\n0,1,1,1,1\n0,1,2,2,1\n");  // repeated particle
  CHECK(contains(e, where(4) + "cell 0: particle 1 repeated"));

  e = csv_error(tmp, h + "0,0,1,1,1\n0,1,1,1,1\n1,0,1,1,1\n2,0,1,1,1\n2,1,1,1,1\n");  // cell 1 short
  CHECK(contains(e, where(4) + "cell 1 has 1 particles but cell 0 has 2"));

  e = csv_error(tmp, h + "0,0,1,1,1\n0,1,1,1,1\n1,0,1,1,1\n");  // last cell short
  CHECK(contains(e, where(4) + "cell 1 has 1 particles but cell 0 has 2"));

  e = csv_error(tmp, h + "0,0,1,1,1\n1,0,1,1,1\n1,1,1,1,1\n");  // cell 1 long
  CHECK(contains(e, where(4) + "cell 1 has more particles than cell 0"));

  e = csv_error(tmp, h + "0,0,1,1,1\n2,0,1,1,1\n");  // cell skipped
  CHECK(contains(e, where(3) + "expected cell 1"));

  e = csv_error(tmp, h + "0,0,1.5x,1,1\n");
  CHECK(contains(e, where(2) + "x_um must be a finite number, got '1.5x'"));

  e = csv_error(tmp, h + "0,0,1,,1\n");
  CHECK(contains(e, where(2) + "y_um must be a finite number"));

  e = csv_error(tmp, h + "0,0,1,nan,1\n");
  CHECK(contains(e, where(2) + "y_um must be a finite number"));

  e = csv_error(tmp, h + "0,0.5,1,1,1\n");
  CHECK(contains(e, where(2) + "particle must be a non-negative integer"));

  e = csv_error(tmp, h + "0,0,1,1,0\n");
  CHECK(contains(e, where(2) + "direction must be +1 or -1, got '0'"));

  e = csv_error(tmp, h + "0,0,1,1,2\n");
  CHECK(contains(e, where(2) + "direction must be +1 or -1"));

  e = csv_error(tmp, h + "0,0,1,1,1\n0,1,1,1,-1\n");
  CHECK(contains(e, where(3) + "cell 0: direction -1 differs from +1 given on line 2"));

  e = csv_error(tmp, h + "0,0,1,1\n");
  CHECK(contains(e, where(2) + "expected 5 columns"));
}
