// libFuzzer target: fuzz bytes decide the shapes, extents, attributes and values of a
// structurally valid HDF5 trajectory (trajectory_builder.hpp, docs/MODEL.md D50), written to
// tmpfs; TrajectoryReader then reads it (reader_driver.hpp). Findings are in our code: HDF5
// only ever sees files it wrote itself.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "reader_driver.hpp"
#include "trajectory_builder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/dev/shm/myxo_fuzz_traj_" + std::to_string(::getpid()) + ".h5";
  if (!myxo::fuzz::build_trajectory(path, data, size)) return 0;
  myxo::fuzz::read_all(path);
  return 0;
}
