// Splits on the widest side at the points' mean, and Arya and Mount's
// incremental distance to a cell: descending into the far child replaces
// one axis' share of the query-to-cell distance instead of recomputing it,
// as nanoflann does.
#include "services/registration/kdtree.h"

#include <algorithm>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace gtbench::registration {
namespace {

class NearestResult {
 public:
  explicit NearestResult(double max_sq) : worst_(max_sq) {}
  double worst() const { return worst_; }
  double prune_worst() const { return worst_; }
  void Add(double sq, uint32_t index) {
    worst_ = sq;
    index_ = index;
    found_ = true;
  }
  bool found() const { return found_; }
  uint32_t index() const { return index_; }

 private:
  double worst_;
  uint32_t index_ = 0;
  bool found_ = false;
};

// The k nearest, sorted (Knn): insertion from the back, since k is small
// and most candidates beat only the last few.
class KnnResult {
 public:
  KnnResult(size_t k, uint32_t* indices, double* sq) : k_(k), indices_(indices), sq_(sq) {}
  double worst() const {
    return count_ < k_ ? std::numeric_limits<double>::infinity() : sq_[k_ - 1];
  }
  double prune_worst() const { return worst(); }
  void Add(double sq, uint32_t index) {
    size_t j = count_ < k_ ? count_++ : k_ - 1;
    while (j > 0 && sq_[j - 1] > sq) {
      sq_[j] = sq_[j - 1];
      indices_[j] = indices_[j - 1];
      --j;
    }
    sq_[j] = sq;
    indices_[j] = index;
  }
  size_t count() const { return count_; }

 private:
  size_t k_;
  size_t count_ = 0;
  uint32_t* indices_;
  double* sq_;
};

// The k nearest as a set: appended until full, then each newcomer takes
// the farthest's slot and the farthest is found again, by a vector scan
// without branches. A sorted insertion's shifts and mispredicted loop
// exit, once per candidate, were a fifth of the covariance pass.
class KnnSetResult {
 public:
  KnnSetResult(size_t k, double max_sq, uint32_t* indices, double* sq, double prune_scale = 1.0)
      : k_(k), worst_(max_sq), prune_scale_(prune_scale), indices_(indices), sq_(sq) {}
  double worst() const { return worst_; }
  double prune_worst() const { return worst_ * prune_scale_; }
  void Add(double sq, uint32_t index) {
    if (count_ + 1 < k_) {
      sq_[count_] = sq;
      indices_[count_++] = index;
      return;
    }
    if (count_ < k_) {
      Put(count_++, sq, index);
      return;
    }
    Put(worst_at_, sq, index);
  }
  size_t count() const { return count_; }

 private:
  // Writes slot `at` and finds the farthest again (the first of equals,
  // as the scalar loop). The scan reads the slots as they were, takes the
  // newcomer from a register and stores it last: a 16-byte load over 8
  // bytes just stored cannot be forwarded and waits for the store, which
  // cost the covariance pass 17 %.
  void Put(size_t at, double sq, uint32_t index) {
    indices_[at] = index;
#if defined(__SSE2__)
    if (k_ <= 64) {
      const __m128d fresh = _mm_set1_pd(sq), target = _mm_set1_pd(double(at));
      const __m128d two = _mm_set1_pd(2.0);
      const auto pair = [&](size_t j, __m128d lane) {
        const __m128d m = _mm_cmpeq_pd(lane, target);
        return _mm_or_pd(_mm_andnot_pd(m, _mm_loadu_pd(sq_ + j)), _mm_and_pd(m, fresh));
      };
      const size_t even = k_ & ~size_t{1};
      const double tail = even < k_ ? (even == at ? sq : sq_[even]) : sq;
      __m128d m0 = _mm_set1_pd(tail), m1 = m0;
      __m128d lane = _mm_set_pd(1.0, 0.0);
      size_t j = 0;
      for (; j + 4 <= even; j += 4) {
        m0 = _mm_max_pd(m0, pair(j, lane));
        lane = _mm_add_pd(lane, two);
        m1 = _mm_max_pd(m1, pair(j + 2, lane));
        lane = _mm_add_pd(lane, two);
      }
      if (j < even) m0 = _mm_max_pd(m0, pair(j, lane));
      m0 = _mm_max_pd(m0, m1);
      m0 = _mm_max_pd(m0, _mm_unpackhi_pd(m0, m0));
      worst_ = _mm_cvtsd_f64(m0);
      const __m128d w = _mm_unpacklo_pd(m0, m0);
      uint64_t eq = even < k_ ? uint64_t(tail == worst_) << even : 0;
      lane = _mm_set_pd(1.0, 0.0);
      for (j = 0; j < even; j += 2) {
        eq |= uint64_t(_mm_movemask_pd(_mm_cmpeq_pd(pair(j, lane), w))) << j;
        lane = _mm_add_pd(lane, two);
      }
      worst_at_ = eq != 0 ? size_t(__builtin_ctzll(eq)) : 0;
      sq_[at] = sq;
      return;
    }
#endif
    sq_[at] = sq;
    // Four running maxima, so the compares do not wait on each other.
    double m[4] = {sq_[0], sq_[0], sq_[0], sq_[0]};
    size_t j = 0;
    for (; j + 4 <= k_; j += 4) {
      for (size_t l = 0; l < 4; ++l) m[l] = std::max(m[l], sq_[j + l]);
    }
    for (; j < k_; ++j) m[0] = std::max(m[0], sq_[j]);
    worst_ = std::max(std::max(m[0], m[1]), std::max(m[2], m[3]));
    size_t found = 0;
    for (size_t i = k_; i-- > 0;) found = sq_[i] == worst_ ? i : found;
    worst_at_ = found;
  }
  size_t k_;
  double worst_;  // the bound until full, then the farthest member
  double prune_scale_;
  size_t count_ = 0;
  size_t worst_at_ = 0;
  uint32_t* indices_;
  double* sq_;
};

// Squared distances from q to a leaf's n <= 64 points, and the mask of
// those below `worst`, two at a time where SSE2 is there (the same sums
// in the same order: the scalar loop's answers, bit for bit).
inline uint64_t LeafScan(const double* x, const double* y, const double* z, uint32_t n,
                         const double* q, double worst, double* sq) {
  uint64_t mask = 0;
  uint32_t s = 0;
#if defined(__SSE2__)
  const __m128d qx = _mm_set1_pd(q[0]), qy = _mm_set1_pd(q[1]), qz = _mm_set1_pd(q[2]);
  const __m128d w = _mm_set1_pd(worst);
  for (; s + 2 <= n; s += 2) {
    const __m128d dx = _mm_sub_pd(qx, _mm_loadu_pd(x + s));
    const __m128d dy = _mm_sub_pd(qy, _mm_loadu_pd(y + s));
    const __m128d dz = _mm_sub_pd(qz, _mm_loadu_pd(z + s));
    const __m128d d =
        _mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), _mm_mul_pd(dz, dz));
    _mm_storeu_pd(sq + s, d);
    mask |= uint64_t(_mm_movemask_pd(_mm_cmplt_pd(d, w))) << s;
  }
#endif
  for (; s < n; ++s) {
    const double dx = q[0] - x[s], dy = q[1] - y[s], dz = q[2] - z[s];
    sq[s] = dx * dx + dy * dy + dz * dz;
    mask |= uint64_t(sq[s] < worst) << s;
  }
  return mask;
}

}  // namespace

KdTree::KdTree(const std::vector<Eigen::Vector3d>& points, size_t leaf_size) {
  const size_t n = points.size();
  if (n == 0) return;
  // The build partitions copies of the points, not indices into them: the
  // partitions then read memory in order.
  std::vector<Slot> slots(n);
  for (size_t i = 0; i < n; ++i) slots[i] = Slot{points[i], uint32_t(i)};
  nodes_.reserve(2 * (n / std::max<size_t>(1, leaf_size)) + 2);
  lo_ = hi_ = points[0];
  for (const Eigen::Vector3d& p : points) lo_ = lo_.cwiseMin(p), hi_ = hi_.cwiseMax(p);
  Build(slots.data(), 0, uint32_t(n), lo_, hi_, std::clamp<size_t>(leaf_size, 1, kMaxLeaf));
  order_.resize(n);
  x_.resize(n), y_.resize(n), z_.resize(n);
  for (size_t s = 0; s < n; ++s) {
    x_[s] = slots[s].p.x(), y_[s] = slots[s].p.y(), z_[s] = slots[s].p.z();
    order_[s] = slots[s].index;
  }
}

uint32_t KdTree::Build(Slot* slots, uint32_t begin, uint32_t end, const Eigen::Vector3d& lo,
                       const Eigen::Vector3d& hi, size_t leaf_size) {
  const uint32_t id = uint32_t(nodes_.size());
  nodes_.emplace_back();
  if (end - begin <= leaf_size) {
    nodes_[id].low = begin;
    nodes_[id].high = end;
    return id;
  }
  // The widest side of this range's box; `lo`/`hi` are its bounds.
  int dim;
  (hi - lo).maxCoeff(&dim);
  // At the mean: one partition pass where a median costs nth_element's
  // several, and cells that follow the density. Against the median: the
  // build 40-50 % faster, the searches as fast or faster, GICP 3-7 % off
  // on the four pairs. Where the mean would leave fewer than a quarter on
  // one side (a far outlier, duplicates), the median keeps the depth
  // logarithmic.
  const uint32_t n = end - begin;
  double cut = 0;
  for (uint32_t s = begin; s < end; ++s) cut += slots[s].p[dim];
  cut /= double(n);
  uint32_t mid = uint32_t(std::partition(slots + begin, slots + end,
                                         [dim, cut](const Slot& a) { return a.p[dim] < cut; }) -
                          slots);
  const uint32_t quarter = std::max<uint32_t>(1, n / 4);
  if (mid - begin < quarter || end - mid < quarter) {
    mid = begin + n / 2;
    std::nth_element(slots + begin, slots + mid, slots + end,
                     [dim](const Slot& a, const Slot& b) { return a.p[dim] < b.p[dim]; });
  }
  Eigen::Vector3d low_lo = slots[begin].p, low_hi = low_lo;
  for (uint32_t s = begin; s < mid; ++s) {
    low_lo = low_lo.cwiseMin(slots[s].p), low_hi = low_hi.cwiseMax(slots[s].p);
  }
  Eigen::Vector3d high_lo = slots[mid].p, high_hi = high_lo;
  for (uint32_t s = mid; s < end; ++s) {
    high_lo = high_lo.cwiseMin(slots[s].p), high_hi = high_hi.cwiseMax(slots[s].p);
  }
  const uint32_t low = Build(slots, begin, mid, low_lo, low_hi, leaf_size);
  const uint32_t high = Build(slots, mid, end, high_lo, high_hi, leaf_size);
  Node& node = nodes_[id];
  node.dim = dim;
  node.low_max = low_hi[dim];
  node.high_min = high_lo[dim];
  node.low = low;
  node.high = high;
  return id;
}

template <typename Result>
void KdTree::Search(uint32_t id, const double* q, double* offset, double min_sq,
                    Result* r) const {
  const Node& node = nodes_[id];
  if (node.dim < 0) {
    // Distances and the mask of those below the worst on entry first; then
    // a branch for each point that may enter, not for each point scanned.
    double sq[kMaxLeaf];
    const uint32_t n = node.high - node.low;
    uint64_t mask = LeafScan(&x_[node.low], &y_[node.low], &z_[node.low], n, q, r->worst(), sq);
    const uint32_t* order = &order_[node.low];
    while (mask != 0) {
      const int s = __builtin_ctzll(mask);
      mask &= mask - 1;
      if (sq[s] < r->worst()) r->Add(sq[s], order[s]);
    }
    return;
  }
  const int dim = node.dim;
  const double to_low = q[dim] - node.low_max;    // > 0: the query is above the low child
  const double to_high = q[dim] - node.high_min;  // < 0: the query is below the high child
  uint32_t near, far;
  double cut;
  if (to_low + to_high < 0) {
    near = node.low, far = node.high, cut = to_high;
  } else {
    near = node.high, far = node.low, cut = to_low;
  }
  Search(near, q, offset, min_sq, r);
  const double old = offset[dim];
  const double far_sq = min_sq - old * old + cut * cut;
  if (far_sq < r->prune_worst()) {
    offset[dim] = cut;
    Search(far, q, offset, far_sq, r);
    offset[dim] = old;
  }
}

template <typename Result>
void KdTree::Run(const Eigen::Vector3d& query, Result* r) const {
  double offset[3];
  double min_sq = 0;
  for (int d = 0; d < 3; ++d) {
    offset[d] = query[d] < lo_[d] ? lo_[d] - query[d] : (query[d] > hi_[d] ? query[d] - hi_[d] : 0);
    min_sq += offset[d] * offset[d];
  }
  if (min_sq < r->worst()) Search(0, query.data(), offset, min_sq, r);
}

bool KdTree::NearestWithin(const Eigen::Vector3d& query, double max_sq_dist, uint32_t* index,
                           double* sq_dist) const {
  if (size() == 0) return false;
  NearestResult result(max_sq_dist);
  Run(query, &result);
  if (!result.found()) return false;
  *index = result.index();
  *sq_dist = result.worst();
  return true;
}

size_t KdTree::Knn(const Eigen::Vector3d& query, size_t k, uint32_t* indices,
                   double* sq_dists) const {
  if (size() == 0 || k == 0) return 0;
  KnnResult result(std::min(k, size()), indices, sq_dists);
  Run(query, &result);
  return result.count();
}

size_t KdTree::KnnWithin(const Eigen::Vector3d& query, size_t k, double max_sq_dist,
                         uint32_t* indices, double* sq_dists) const {
  if (size() == 0 || k == 0) return 0;
  KnnSetResult result(std::min(k, size()), max_sq_dist, indices, sq_dists);
  Run(query, &result);
  return result.count();
}

size_t KdTree::ApproxKnnWithin(const Eigen::Vector3d& query, size_t k, double max_sq_dist,
                               double eps, uint32_t* indices, double* sq_dists) const {
  if (size() == 0 || k == 0) return 0;
  const double scale = 1.0 / ((1.0 + std::max(0.0, eps)) * (1.0 + std::max(0.0, eps)));
  KnnSetResult result(std::min(k, size()), max_sq_dist, indices, sq_dists, scale);
  Run(query, &result);
  return result.count();
}

}  // namespace gtbench::registration
