// Nearest-neighbour queries on a fixed set of 3D points: our own KD-tree,
// built for the registration loop (covariances from k-NN, one bounded 1-NN
// per source point and iteration), so coordinates sit in leaf order and a
// leaf is one contiguous run of memory.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace gtbench::registration {

class KdTree {
 public:
  // Copies the coordinates; `points` may change or go away afterwards.
  // `leaf_size` points at most per leaf (clamped to [1, kMaxLeaf]). 32 by
  // default: a leaf's scan is one vectorised loop, cheaper than the node
  // visits a smaller leaf adds (against 8: every method 10-22 % faster on
  // the LiDAR pairs, 1-10 % on the bunny; 48 was slower again,
  // services/registration/README.md).
  static constexpr size_t kMaxLeaf = 64;
  static constexpr size_t kDefaultLeaf = 32;
  explicit KdTree(const std::vector<Eigen::Vector3d>& points, size_t leaf_size = kDefaultLeaf);
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;

  // The nearest point closer than sqrt(max_sq_dist); false when there is
  // none. The bound prunes the search, so far queries are cheap, and a
  // tight bound (the distance to last iteration's match) cheaper still.
  bool NearestWithin(const Eigen::Vector3d& query, double max_sq_dist, uint32_t* index,
                     double* sq_dist) const;

  // The k nearest (fewer when the set is smaller), nearest first, ties in
  // the order met; returns how many were written.
  size_t Knn(const Eigen::Vector3d& query, size_t k, uint32_t* indices, double* sq_dists) const;

  // The k nearest closer than sqrt(max_sq_dist), as a set in no order (a
  // neighbourhood's covariance needs no order; keeping one cost the
  // search a sorted insertion per candidate). With the distance to any k
  // known points as the bound the set is Knn's, found faster: the search
  // never enters a branch beyond it.
  size_t KnnWithin(const Eigen::Vector3d& query, size_t k, double max_sq_dist, uint32_t* indices,
                   double* sq_dists) const;

  // KnnWithin, approximate: a branch is skipped when its cell distance
  // times (1 + eps)^2 exceeds the current k-th distance (Arya and Mount's
  // (1 + eps) search, nanoflann's `eps`), so, sorted, the i-th neighbour
  // returned is within (1 + eps) of the true i-th. eps = 0 is KnnWithin
  // exactly; eps must be >= 0. Distances returned are exact, for the
  // points returned.
  size_t ApproxKnnWithin(const Eigen::Vector3d& query, size_t k, double max_sq_dist, double eps,
                         uint32_t* indices, double* sq_dists) const;

  size_t size() const { return order_.size(); }

  // The points' indices in leaf order. Neighbours in space are neighbours
  // here, so a loop over the points in this order keeps the tree's nodes
  // and leaves in cache from one query to the next.
  const std::vector<uint32_t>& leaf_order() const { return order_; }

 private:
  struct Node {
    // Internal: children `low`, `high`; the low child's largest and the
    // high child's smallest coordinate along `dim` (the gap between them
    // is empty, which tightens the bound on the far side). Leaf (dim < 0):
    // slots [low, high).
    double low_max = 0, high_min = 0;
    uint32_t low = 0, high = 0;
    int dim = -1;
  };
  struct Slot {
    Eigen::Vector3d p;
    uint32_t index;
  };
  template <typename Result>
  void Search(uint32_t node, const double* q, double* offset, double min_sq, Result* r) const;
  uint32_t Build(Slot* slots, uint32_t begin, uint32_t end, const Eigen::Vector3d& lo,
                 const Eigen::Vector3d& hi, size_t leaf_size);
  template <typename Result>
  void Run(const Eigen::Vector3d& query, Result* r) const;
  std::vector<Node> nodes_;
  std::vector<double> x_, y_, z_;  // by slot, slots in leaf order
  std::vector<uint32_t> order_;  // slot -> index into the caller's points
  Eigen::Vector3d lo_ = Eigen::Vector3d::Zero(), hi_ = Eigen::Vector3d::Zero();
};

}  // namespace gtbench::registration
