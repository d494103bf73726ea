// libFuzzer target: fuzz bytes decide the shapes, extents, attributes and values of a
// structurally valid HDF5 trajectory (trajectory_builder.hpp, docs/MODEL.md D50), written to
// tmpfs; TrajectoryReader then reads it (reader_driver.hpp). Findings are in our code: HDF5
// only ever sees files it wrote itself.
#include <hdf5.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "reader_driver.hpp"
#include "trajectory_builder.hpp"

// No limits on libhdf5's free lists: with its defaults the ~0.6 MB metadata-cache blocks of every
// file open go back to the allocator, and under ASan each one is a fresh mmap whose page faults
// were two thirds of an execution. Kept on the lists, they are reused (docs/MODEL.md D58).
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  H5set_free_list_limits(-1, -1, -1, -1, -1, -1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/dev/shm/myxo_fuzz_traj_" + std::to_string(::getpid()) + ".h5";
  if (!myxo::fuzz::build_trajectory(path, data, size)) return 0;
  myxo::fuzz::read_all(path);
  return 0;
}
