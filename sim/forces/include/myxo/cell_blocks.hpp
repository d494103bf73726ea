#pragma once
// Work split into blocks of cells, the unit of the Model's parallel loops; and searches over
// segments run in parallel by such blocks, each block filling a list of its own (NeighbourList's
// pairs, Biofilm's contacts). The lists are in block order, and each holds what one thread finds
// in that block, so whatever merges them in order sees the same sequence for any thread count.
#include <algorithm>
#include <vector>

namespace myxo {

inline constexpr int kCellsPerBlock = 32;  // cells per work item
inline constexpr int kMinParallelBlocks = 8;  // fewer blocks: one thread (a region costs more)

// How many blocks of per_block cells hold `cells` cells (the last one may be short).
inline constexpr int block_count(int cells, int per_block = kCellsPerBlock) {
  return (cells + per_block - 1) / per_block;
}

// fn(s, list) for every segment s of `cells` cells of `spc` segments each; `lists` gets one
// cleared list per block, and fn appends to the list of s's block.
template <class T, class Fn>
void search_cell_blocks(int cells, int spc, std::vector<std::vector<T>>& lists, Fn&& fn) {
  const int blocks = block_count(cells);
  lists.resize(static_cast<size_t>(blocks));
#pragma omp parallel for schedule(static) if (blocks >= kMinParallelBlocks)
  for (int b = 0; b < blocks; ++b) {
    std::vector<T>& list = lists[static_cast<size_t>(b)];
    list.clear();
    const int last = std::min(cells, (b + 1) * kCellsPerBlock) * spc;
    for (int s = b * kCellsPerBlock * spc; s < last; ++s) fn(s, list);
  }
}

}  // namespace myxo
