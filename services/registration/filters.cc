#include "services/registration/filters.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <vector>

#include "common/strings/str_cat.h"
#include "services/registration/kdtree.h"
#include "services/registration/parallel.h"
#include "services/registration/smallest_eigenvector.h"

namespace gtbench::registration {
namespace {

struct VoxelSum {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double intensity = 0;
  size_t count = 0;
};

struct VoxelKeyHash {
  size_t operator()(const Eigen::Array3i& k) const {
    // The three primes of Teschner et al.'s spatial hash.
    return (size_t(uint32_t(k[0])) * 73856093u) ^ (size_t(uint32_t(k[1])) * 19349669u) ^
           (size_t(uint32_t(k[2])) * 83492791u);
  }
};
struct VoxelKeyEqual {
  bool operator()(const Eigen::Array3i& a, const Eigen::Array3i& b) const {
    return (a == b).all();
  }
};

}  // namespace

absl::StatusOr<PointCloud> VoxelGridDownsample(const PointCloud& cloud, double voxel_m) {
  if (!(voxel_m > 0) || !std::isfinite(voxel_m)) {
    return absl::InvalidArgumentError(StrCat("voxel size must be positive, got ", voxel_m));
  }
  const double inverse = 1.0 / voxel_m;
  std::unordered_map<Eigen::Array3i, size_t, VoxelKeyHash, VoxelKeyEqual> index;
  index.reserve(cloud.size());
  std::vector<VoxelSum> sums;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d scaled = cloud.points[i] * inverse;
    if (scaled.cwiseAbs().maxCoeff() > 2e9) {
      return absl::InvalidArgumentError(
          StrCat("point ", i, " is too far out for a ", voxel_m, " m voxel grid"));
    }
    const Eigen::Array3i key = scaled.array().floor().cast<int>();
    auto [it, added] = index.try_emplace(key, sums.size());
    if (added) sums.emplace_back();
    VoxelSum& s = sums[it->second];
    s.point += cloud.points[i];
    if (cloud.has_normals()) s.normal += cloud.normals[i];
    if (cloud.has_intensities()) s.intensity += cloud.intensities[i];
    ++s.count;
  }
  PointCloud out;
  out.points.reserve(sums.size());
  for (const VoxelSum& s : sums) out.points.push_back(s.point / double(s.count));
  if (cloud.has_normals()) {
    for (const VoxelSum& s : sums) {
      const double norm = s.normal.norm();
      out.normals.push_back(norm > 0 ? Eigen::Vector3d(s.normal / norm) : Eigen::Vector3d::UnitZ());
    }
  }
  if (cloud.has_intensities()) {
    for (const VoxelSum& s : sums) out.intensities.push_back(float(s.intensity / double(s.count)));
  }
  return out;
}

PointCloud CropRange(const PointCloud& cloud, double min_m, double max_m) {
  std::vector<size_t> keep;
  keep.reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    const double r = cloud.points[i].norm();
    if (r >= min_m && r <= max_m) keep.push_back(i);
  }
  return SelectPoints(cloud, keep);
}

absl::StatusOr<PointCloud> RemoveStatisticalOutliers(const PointCloud& cloud, int k,
                                                     double std_mul, int threads) {
  if (k < 1) return absl::InvalidArgumentError(StrCat("k must be at least 1, got ", k));
  if (cloud.size() < size_t(k) + 1) {
    return absl::InvalidArgumentError(
        StrCat("statistical outlier removal with k = ", k, " needs more than ", k,
               " points, got ", cloud.size()));
  }
  const KdTree tree(cloud.points);
  std::vector<double> mean_distance(cloud.size());
  ParallelForRanges(threads, cloud.size(), [&](size_t begin, size_t end) {
    std::vector<uint32_t> idx(k + 1);
    std::vector<double> sq(k + 1);
    for (size_t i = begin; i < end; ++i) {
      const size_t found = tree.Knn(cloud.points[i], k + 1, idx.data(), sq.data());
      double sum = 0;
      // The first hit is the point itself (distance 0), as in PCL.
      for (size_t j = 1; j < found; ++j) sum += std::sqrt(sq[j]);
      mean_distance[i] = sum / double(found - 1);
    }
  });
  double mean = 0;
  for (double d : mean_distance) mean += d;
  mean /= double(cloud.size());
  double var = 0;
  for (double d : mean_distance) var += (d - mean) * (d - mean);
  const double stddev = std::sqrt(var / double(cloud.size() - 1));
  const double threshold = mean + std_mul * stddev;
  std::vector<size_t> keep;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (mean_distance[i] <= threshold) keep.push_back(i);
  }
  return SelectPoints(cloud, keep);
}

namespace {

// k-NN sample covariance (divided by the neighbours found) of each point,
// visited in the tree's leaf order so consecutive queries share cached
// nodes; `then(i, cov, indices, kth_sq, found)` runs on the same thread
// right after.
template <typename Then>
void ForEachNeighbourhood(const std::vector<Eigen::Vector3d>& points, const KdTree& tree, int k,
                          int threads, double eps, const Then& then) {
  const std::vector<uint32_t>& order = tree.leaf_order();
  const size_t want = std::min(size_t(std::max(1, k)), points.size());
  ParallelForRanges(threads, order.size(), [&](size_t begin, size_t end) {
    // Two lists in turn: the previous query's neighbours bound this one's.
    std::vector<uint32_t> lists[2] = {std::vector<uint32_t>(want), std::vector<uint32_t>(want)};
    std::vector<double> sq(want);
    size_t found = 0;
    double previous_kth = 0;
    for (size_t s = begin; s < end; ++s) {
      const uint32_t i = order[s];
      const std::vector<uint32_t>& previous = lists[(s - begin + 1) % 2];
      std::vector<uint32_t>& current = lists[(s - begin) % 2];
      const auto search = [&](double bound) {
        uint32_t* out = current.data();
        return eps > 0 ? tree.ApproxKnnWithin(points[i], want, bound, eps, out, sq.data())
                       : tree.KnnWithin(points[i], want, bound, out, sq.data());
      };
      const bool seeded = found == want;
      // A guess first, 1.5 times the previous query's k-th squared
      // distance: when k points lie within it they are the k nearest,
      // found with few replacements in the set. 1.5 was the fastest of
      // 1.0-2.5 on all four pairs.
      found = seeded ? search(1.5 * previous_kth) : 0;
      if (found < want) {
        // The guess fell short (8-15 % of the queries on the LiDAR pairs):
        // the previous query is a neighbour in leaf order, so the farthest
        // of its k neighbours from this point bounds the k-th distance,
        // which still prunes. The margin keeps ties at the bound inside.
        double bound = std::numeric_limits<double>::infinity();
        if (seeded) {
          bound = 0;
          for (uint32_t j : previous) {
            bound = std::max(bound, (points[j] - points[i]).squaredNorm());
          }
          bound = bound * (1 + 1e-9) + 1e-300;
        }
        found = search(bound);
      }
      // The farthest found: the next query's guess and the list's radius.
      previous_kth = found > 0 ? *std::max_element(sq.begin(), sq.begin() + found) : 0;
      // One pass: sum and sum of outer products, centred on the query
      // point so the subtraction loses nothing for far-off coordinates.
      const Eigen::Vector3d& origin = points[i];
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
      for (size_t j = 0; j < found; ++j) {
        const Eigen::Vector3d d = points[current[j]] - origin;
        sum += d;
        outer.noalias() += d * d.transpose();
      }
      const double inv = 1.0 / double(found);
      const Eigen::Vector3d mean = sum * inv;
      then(i, Eigen::Matrix3d(outer * inv - mean * mean.transpose()), current.data(), previous_kth,
           found);
    }
  });
}

absl::Status EstimateNeighbourhoods(PointCloud* cloud, const NormalOptions& options,
                                    bool normals) {
  if (options.k < 3) return absl::InvalidArgumentError("normals need k >= 3 neighbours");
  if (!(options.knn_eps >= 0) || !std::isfinite(options.knn_eps)) {
    return absl::InvalidArgumentError(
        StrCat("normals: k-NN eps must be finite and >= 0, got ", options.knn_eps));
  }
  if (cloud->size() < 3) {
    return absl::InvalidArgumentError(
        StrCat("normals need at least 3 points, got ", cloud->size()));
  }
  const KdTree tree(cloud->points);
  if (normals) cloud->normals.resize(cloud->size());
  cloud->covariances.resize(cloud->size());
  ForEachNeighbourhood(cloud->points, tree, options.k, options.threads, options.knn_eps,
                       [&](uint32_t i, const Eigen::Matrix3d& cov, const uint32_t*, double,
                           size_t) {
                         cloud->covariances[i] = cov;
                         if (!normals) return;
                         Eigen::Vector3d n = SmallestEigenvector(cov);
                         if (n.dot(options.viewpoint - cloud->points[i]) < 0) n = -n;
                         cloud->normals[i] = n;
                       });
  return absl::OkStatus();
}

}  // namespace

absl::Status EstimateNormalsAndCovariances(PointCloud* cloud, const NormalOptions& options) {
  return EstimateNeighbourhoods(cloud, options, true);
}

absl::Status EstimateCovariances(PointCloud* cloud, const NormalOptions& options) {
  return EstimateNeighbourhoods(cloud, options, false);
}

std::vector<Eigen::Matrix3d> NeighbourhoodCovariances(const std::vector<Eigen::Vector3d>& points,
                                                      const KdTree& tree, int k, int threads,
                                                      double knn_eps, NeighbourTable* table) {
  std::vector<Eigen::Matrix3d> out(points.size());
  const size_t want = std::min(size_t(std::max(1, k)), points.size());
  const bool fill = table != nullptr && knn_eps == 0;
  if (table != nullptr) {
    table->k = fill ? want : 0;
    table->indices.assign(fill ? want * points.size() : 0, 0);
    table->radius_sq.assign(fill ? points.size() : 0, 0);
  }
  ForEachNeighbourhood(points, tree, std::max(1, k), threads, knn_eps,
                       [&](uint32_t i, const Eigen::Matrix3d& cov, const uint32_t* idx,
                           double kth_sq, size_t found) {
                         out[i] = cov;
                         if (!fill) return;
                         std::copy(idx, idx + found, &table->indices[i * want]);
                         // A short list (never, with the bound ForEachNeighbourhood
                         // sets) proves nothing: radius 0. The list is in no order.
                         table->radius_sq[i] = found == want ? kth_sq : 0;
                       });
  return out;
}

}  // namespace gtbench::registration
