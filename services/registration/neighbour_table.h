// Each point's k nearest neighbours, kept so that a nearest-neighbour
// search near a listed point can be answered, and proved exact, from the
// list alone: the registration loop's correspondences after its first
// iteration, when every source point is near its previous match.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace gtbench::registration {

// `indices` holds k per point, in no order (k = min(requested, points)), and
// `radius_sq` the farthest one's squared distance r_j^2: every point
// nearer than r_j is in the list. Empty (k 0): no lists; a radius of 0: a
// list that proves nothing.
struct NeighbourTable {
  size_t k = 0;
  std::vector<uint32_t> indices;
  std::vector<double> radius_sq;
};

// The nearest of `points` to q, from the list of point *j (q's previous
// match, `previous_sq` away), when the list provably holds it: if the best
// listed point is d away and j is d_j away, any point at most d from q is
// within d + d_j of j, so listed when d + d_j < r_j. Then writes it to *j
// and *sq and returns true; false leaves the search to the caller. (Lists
// found on demand for ICP's many iterations were measured: a list costs
// about seven searches, which point-to-plane's and GICP's 5-9 iterations
// and small clouds did not earn back; so lists come only from a
// covariance pass that finds them anyway.)
bool NearestFromList(const NeighbourTable& table, const std::vector<Eigen::Vector3d>& points,
                     const Eigen::Vector3d& q, double previous_sq, uint32_t* j, double* sq);

}  // namespace gtbench::registration
