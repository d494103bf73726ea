// The trajectory reader trusts a file no further than its storage (issue 15, item 6): malformed
// trajectories built with h5py (tests/data/bad_trajectories/make.py) are each refused with one
// line naming the file and the dataset, by TrajectoryReader and by `myxo analyze` (exit status
// of a refused input, not a crash or a signal), and without allocating for claimed frames.
#include <doctest/doctest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "myxo/h5md.hpp"
#include "support/test_support.hpp"

using namespace myxo;
using myxo::test::contains;
using myxo::test::error_of;

namespace {

struct Scratch : myxo::test::Scratch {
  Scratch() : myxo::test::Scratch("myxo_test_reader_") {}
};

// 3 cells of 4 particles, periodic 2D, 5 frames with every optional field and a checkpoint.
std::string write_valid(const Scratch& tmp) {
  const std::string p = tmp("valid.h5");
  TrajectoryMeta m;
  m.cells = 3;
  m.N = 4;
  m.periodic = true;
  m.box[0] = m.box[1] = 20e-6;
  m.scenario_text = "[cell]\nspeed = 4\n";
  TrajectoryWriter w(p, m);
  for (int i = 0; i < 5; ++i) {
    Frame f;
    f.time = 60.0 * i;
    f.N = 4;
    f.periodic = true;
    f.box[0] = f.box[1] = 20e-6;
    for (int c = 0; c < 3; ++c) myxo::test::add_cell(f, 2e-6 + 5e-6 * c + 1e-7 * i, 5e-6, 0.3 * c, c == 1 ? -1 : 1);
    f.velocity.assign(f.position.size(), 1e-8);
    f.cluster = {-1, 0, 0};
    f.segment_energy.assign(9, 1e-20);
    Checkpoint ck{f.time, 10 * i, 1.0, 7, {0, 0, 0}, {400, 400, 400}};
    w.write(f, 10 * i, &ck);
  }
  w.close();
  return p;
}

// 4 GB of address space for `myxo analyze`, so that allocating the claimed frames fails loudly;
// not under AddressSanitizer, which reserves terabytes of shadow address space.
#if defined(__SANITIZE_ADDRESS__)
const std::string kAddressLimit;
#else
const std::string kAddressLimit = "ulimit -v 4000000; ";
#endif

struct Case {
  std::string file, expect;
};

std::vector<Case> make_bad(const Scratch& tmp, const std::string& valid) {
  const std::string list = tmp("cases.txt");
  const std::string cmd = "/usr/bin/python3 " MYXO_SOURCE_DIR "/tests/data/bad_trajectories/make.py '" + valid + "' '" +
                          tmp("bad") + "' > '" + list + "'";
  REQUIRE(std::system(cmd.c_str()) == 0);
  std::ifstream in(list);
  std::vector<Case> cases;
  for (std::string line; std::getline(in, line);) {
    const size_t tab = line.find('\t');
    REQUIRE(tab != std::string::npos);
    cases.push_back({tmp("bad") + "/" + line.substr(0, tab), line.substr(tab + 1)});
  }
  return cases;
}

// Opens the file and reads everything a caller would: times, every frame, the checkpoint.
void read_everything(const std::string& p) {
  const TrajectoryReader r(p);
  for (int i = 0; i < r.frames(); ++i) r.read(i);
  if (r.has_checkpoint()) r.checkpoint();
}

std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string slurp_binary(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST_CASE("reader: the valid file every malformed one is made from reads completely") {
  Scratch tmp;
  const std::string p = write_valid(tmp);
  const TrajectoryReader r(p);
  CHECK(r.frames() == 5);
  CHECK(r.has_checkpoint());
  const Frame f = r.read(4);
  CHECK(f.direction == std::vector<int8_t>{1, -1, 1});
  CHECK(f.position[0] == doctest::Approx(2.4e-6));
  CHECK(f.segment_energy.size() == 9);
}

TEST_CASE("reader: every malformed trajectory is refused with one line naming the file and the dataset") {
  Scratch tmp;
  const std::vector<Case> cases = make_bad(tmp, write_valid(tmp));
  CHECK(cases.size() >= 40);
  for (const Case& c : cases) {
    CAPTURE(c.file);
    if (c.expect[0] == '=') {  // not malformed: reads as that many complete frames
      CHECK(TrajectoryReader(c.file).frames() == std::stoi(c.expect.substr(1)));
      CHECK_NOTHROW(read_everything(c.file));
      continue;
    }
    const std::string e = error_of([&] { read_everything(c.file); });
    CAPTURE(e);
    CHECK(contains(e, c.file + ": "));
    CHECK(contains(e, c.expect));
    CHECK(e.find('\n') == std::string::npos);
  }
}

TEST_CASE("reader: myxo analyze refuses each malformed trajectory with one line, no crash") {
  Scratch tmp;
  const std::vector<Case> cases = make_bad(tmp, write_valid(tmp));
  const std::string myxo = MYXO_BINARY_DIR "/cli/myxo";
  REQUIRE(std::ifstream(myxo).good());
  for (const Case& c : cases) {
    CAPTURE(c.file);
    const std::string err = tmp("err.txt");
    const std::string cmd = kAddressLimit + myxo + " analyze '" + c.file + "' --no-plots --out '" + tmp("an") +
                            "' > /dev/null 2> '" + err + "'";
    const int rc = std::system(cmd.c_str());
    REQUIRE(WIFEXITED(rc));
    const int code = WEXITSTATUS(rc);
    if (c.expect[0] == '=') {
      CHECK(code == 0);
      continue;
    }
    CHECK(code == 2);  // a refused input file (myxo::InputError), like a bad scenario; not 1, not a signal
    const std::string text = slurp(err);
    CAPTURE(code);
    CAPTURE(text);
    CHECK(contains(text, c.file + ": "));
    CHECK(contains(text, c.expect));
    CHECK(std::count(text.begin(), text.end(), '\n') == 1);
  }
}

TEST_CASE("reader: a truncated file keeps the frames whose storage is intact (D52)") {
  Scratch tmp;
  const std::string p = write_valid(tmp);
  const TrajectoryReader whole(p);
  const std::string bytes = slurp_binary(p);
  for (size_t lost : {size_t{1}, size_t{100}, size_t{200}}) {
    CAPTURE(lost);
    const std::string cut = tmp("cut.h5");
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() - lost);
    const TrajectoryReader r(cut);
    CHECK(r.frames() >= 1);
    CHECK(r.frames() < 5);  // the last frame's chunks are at the end of the file
    CHECK_FALSE(r.has_checkpoint());  // never resume from a truncated file
    for (int i = 0; i < r.frames(); ++i) {
      const Frame a = r.read(i), b = whole.read(i);
      CHECK(a.position == b.position);
      CHECK(a.velocity == b.velocity);
      CHECK(a.direction == b.direction);
      CHECK(a.time == b.time);
    }
  }
  // A small file whose superblock claims 512 MiB is no cut-off tail: refused, nothing allocated
  // (fuzz_trajectory_raw found a 75 KB file claiming 1 GiB that made the reader take 2 GiB).
  std::string claims = bytes;
  const uint64_t eoa = uint64_t{1} << 29;
  for (int i = 0; i < 8; ++i) claims[40 + static_cast<size_t>(i)] = static_cast<char>(eoa >> (8 * i) & 0xff);
  const std::string big = tmp("claims-512MiB.h5");
  std::ofstream(big, std::ios::binary) << claims;
  CHECK(contains(error_of([&] { read_everything(big); }),
                 big + ": truncated file (" + std::to_string(bytes.size()) + " of 536870912 bytes)"));
  const std::string half = tmp("half.h5");
  std::ofstream(half, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  const std::string e = error_of([&] { read_everything(half); });
  CHECK(contains(e, half + ": "));
}
