#pragma once
// Builds a structurally valid HDF5 file in myxo's trajectory layout (docs/FORMAT.md) whose
// shapes, extents, attributes and values are decided by fuzz bytes (docs/MODEL.md D50). The
// file is written with the HDF5 C API (not myxo's writer, which refuses bad meta), so the
// reader meets what a hand-edited or h5py-built file can hold: negative/NaN widths, extents far
// beyond the stored chunks, NaN positions, directions of 0 or 99, wrong shapes, missing parts.
#include <cstddef>
#include <cstdint>
#include <string>

namespace myxo::fuzz {

// Writes the file at `path` (replaced). Returns false if HDF5 refused to build it (not a finding).
bool build_trajectory(const std::string& path, const uint8_t* data, size_t size);

}  // namespace myxo::fuzz
