// Cluster tracking by mutual best Jaccard similarity and cluster stability (thesis 4.2).
#include <stdexcept>
#include <unordered_map>

#include "myxo/analysis.hpp"

namespace myxo::analysis {

namespace {
// Candidate match: intersection n and union u; compares J = n/u exactly in integers.
struct Match {
  int other = -1;
  long long n = 0, u = 1;
  int key = 0;  // tie-break key, smaller wins
};
bool better(long long n, long long u, int key, const Match& m) {
  if (m.other < 0) return true;
  const long long lhs = n * m.u, rhs = m.n * u;  // n/u vs m.n/m.u
  if (lhs != rhs) return lhs > rhs;
  if (n != m.n) return n > m.n;
  return key < m.key;
}
}  // namespace

std::vector<int32_t> ClusterTracker::next(const Clusters& c) {
  const size_t M = c.label.size();
  const int K = c.count;
  std::vector<int32_t> cur_id(static_cast<size_t>(K), -1);
  if (prev_label_.size() == M && !prev_id_.empty() && K > 0) {
    const int P = static_cast<int>(prev_id_.size());
    std::unordered_map<long long, long long> inter;  // a * K + b -> n_i
    for (size_t i = 0; i < M; ++i) {
      const int a = prev_label_[i], b = c.label[i];
      if (a >= 0 && b >= 0) ++inter[static_cast<long long>(a) * K + b];
    }
    std::vector<Match> best_of_prev(static_cast<size_t>(P)), best_of_cur(static_cast<size_t>(K));
    for (const auto& [key, n] : inter) {
      const int a = static_cast<int>(key / K), b = static_cast<int>(key % K);
      const long long u = prev_size_[static_cast<size_t>(a)] + c.size[static_cast<size_t>(b)] - n;
      Match& mp = best_of_prev[static_cast<size_t>(a)];
      if (better(n, u, b, mp)) mp = {b, n, u, b};
      Match& mc = best_of_cur[static_cast<size_t>(b)];
      const int aid = prev_id_[static_cast<size_t>(a)];
      if (better(n, u, aid, mc)) mc = {a, n, u, aid};
    }
    for (int b = 0; b < K; ++b) {
      const int a = best_of_cur[static_cast<size_t>(b)].other;
      if (a >= 0 && best_of_prev[static_cast<size_t>(a)].other == b) cur_id[static_cast<size_t>(b)] = prev_id_[static_cast<size_t>(a)];
    }
  }
  for (int b = 0; b < K; ++b)
    if (cur_id[static_cast<size_t>(b)] < 0) cur_id[static_cast<size_t>(b)] = next_id_++;
  std::vector<int32_t> ids(M, -1);
  for (size_t i = 0; i < M; ++i)
    if (c.label[i] >= 0) ids[i] = cur_id[static_cast<size_t>(c.label[i])];
  prev_label_ = c.label;
  prev_id_ = cur_id;
  prev_size_ = c.size;
  return ids;
}

void StabilityAccumulator::add(const std::vector<int32_t>& ids) {
  if (frames_ == 0) {
    current_.assign(ids.size(), -1);
    total_.assign(ids.size(), 0);
    count_.assign(ids.size(), 0);
  } else if (ids.size() != current_.size()) {
    throw std::invalid_argument("cluster stability: frames hold different numbers of cells");
  }
  for (size_t c = 0; c < ids.size(); ++c) {
    const int32_t id = ids[c];
    if (id >= 0) {
      ++total_[c];
      if (id != current_[c]) ++count_[c];  // a new residence begins
    }
    current_[c] = id;
  }
  ++frames_;
}

Stability StabilityAccumulator::result() const {
  Stability s;
  double sum = 0;
  for (size_t c = 0; c < count_.size(); ++c) {
    if (count_[c] == 0) continue;
    ++s.cells_ever_clustered;
    s.residences += count_[c];
    sum += static_cast<double>(total_[c]) / static_cast<double>(count_[c]);
  }
  if (s.cells_ever_clustered > 0) {
    s.mean_residence_frames = sum / s.cells_ever_clustered;
    s.stability = s.mean_residence_frames / frames_;
  }
  return s;
}

Stability cluster_stability(const std::vector<std::vector<int32_t>>& ids) {
  StabilityAccumulator acc;
  for (const auto& f : ids) acc.add(f);
  return acc.result();
}

}  // namespace myxo::analysis
