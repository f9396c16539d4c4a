#include "services/registration/neighbour_table.h"

#include <cmath>

namespace gtbench::registration {

bool NearestFromList(const NeighbourTable& table, const std::vector<Eigen::Vector3d>& points,
                     const Eigen::Vector3d& q, double previous_sq, uint32_t* j, double* sq) {
  if (table.k == 0) return false;
  const double radius_sq = table.radius_sq[*j];
  if (!(previous_sq < radius_sq)) return false;
  const uint32_t* list = &table.indices[size_t(*j) * table.k];
  double best = previous_sq;
  uint32_t best_j = *j;
  for (size_t c = 0; c < table.k; ++c) {
    const double d = (q - points[list[c]]).squaredNorm();
    if (d < best) best = d, best_j = list[c];
  }
  // (d + d_j)^2 < r^2, with a margin for the rounding of the three.
  const double reach = best + previous_sq + 2 * std::sqrt(best * previous_sq);
  if (!(reach * (1 + 1e-9) < radius_sq)) return false;
  *j = best_j;
  *sq = best;
  return true;
}

}  // namespace gtbench::registration
