// Geometric filters on a PointCloud: voxel-grid downsampling, range crop,
// statistical outlier removal (PCL's definitions), and k-nearest-neighbour
// normals and covariances for point-to-plane ICP and GICP.
#pragma once

#include <cstddef>
#include <vector>

#include "absl/status/statusor.h"

#include "common/pointcloud/point_cloud.h"
#include "services/registration/kdtree.h"
#include "services/registration/neighbour_table.h"

namespace gtbench::registration {

// One point per occupied voxel of edge `voxel_m` (> 0): the centroid of its
// points, with their mean intensity and mean (renormalised) normal. Voxels
// are aligned to the origin, as PCL's VoxelGrid (floor(p / voxel)).
// Covariances are dropped (recompute them on the result). Output order is
// the order in which voxels are first met, so results are reproducible.
absl::StatusOr<PointCloud> VoxelGridDownsample(const PointCloud& cloud, double voxel_m);

// The points whose distance from the sensor origin is in [min_m, max_m].
PointCloud CropRange(const PointCloud& cloud, double min_m, double max_m);

// PCL's StatisticalOutlierRemoval: a point stays when the mean distance to
// its k nearest neighbours (itself excluded) is at most mean + std_mul *
// stddev of those means over the cloud (stddev with n - 1).
absl::StatusOr<PointCloud> RemoveStatisticalOutliers(const PointCloud& cloud, int k,
                                                     double std_mul, int threads = 1);

struct NormalOptions {
  int k = 20;  // neighbours, the point itself included
  int threads = 1;
  // Normals point towards this viewpoint, as PCL's NormalEstimation.
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();
  // (1 + eps)-approximate neighbours (KdTree::ApproxKnnWithin), >= 0.
  // 0, exact, by default: normals feed surfaces and the PCL comparisons.
  double knn_eps = 0;
};

// Fills normals (the eigenvector of the smallest eigenvalue of the
// neighbourhood covariance) and covariances (that 3x3 sample covariance,
// divided by k, as small_gicp and fast_gicp estimate them). Needs >= 3 points.
absl::Status EstimateNormalsAndCovariances(PointCloud* cloud, const NormalOptions& options);

// Only the covariances (GICP needs no normals): one k-NN query per point.
absl::Status EstimateCovariances(PointCloud* cloud, const NormalOptions& options);

// The covariances EstimateCovariances computes, through a `tree` built on
// `points` (so a caller that needs the tree anyway builds it once); k >= 1,
// knn_eps >= 0 as NormalOptions::knn_eps. With `table` and exact
// neighbours (knn_eps 0), also fills it; with knn_eps > 0 it is cleared,
// as approximate lists prove nothing.
std::vector<Eigen::Matrix3d> NeighbourhoodCovariances(const std::vector<Eigen::Vector3d>& points,
                                                      const KdTree& tree, int k, int threads,
                                                      double knn_eps = 0,
                                                      NeighbourTable* table = nullptr);

}  // namespace gtbench::registration
