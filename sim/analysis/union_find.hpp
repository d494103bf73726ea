#pragma once
// Union-find with path halving and union by size: the connected components of the analysis
// (thesis 4.2's clusters, D77's aggregates split by centres of rotation). Private to sim/analysis.
#include <numeric>
#include <utility>
#include <vector>

namespace myxo::analysis {

struct UnionFind {
  std::vector<int> parent, size;
  explicit UnionFind(int n) : parent(static_cast<size_t>(n)), size(static_cast<size_t>(n), 1) {
    std::iota(parent.begin(), parent.end(), 0);
  }
  int find(int x) {
    while (parent[static_cast<size_t>(x)] != x) {
      parent[static_cast<size_t>(x)] = parent[static_cast<size_t>(parent[static_cast<size_t>(x)])];
      x = parent[static_cast<size_t>(x)];
    }
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (size[static_cast<size_t>(a)] < size[static_cast<size_t>(b)]) std::swap(a, b);
    parent[static_cast<size_t>(b)] = a;
    size[static_cast<size_t>(a)] += size[static_cast<size_t>(b)];
  }
};

}  // namespace myxo::analysis
