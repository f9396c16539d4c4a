// The two entropy measures of the TVS paper on a point cloud, for
// `gtbench cloud-stats` and for comparing a cloud before and after filtering:
// Shannon entropy of how the points fill space, and Pincus' approximate
// entropy of the cloud's range profile in scan (file) order.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include <Eigen/Core>

#include "common/pointcloud/point_cloud.h"

namespace gtbench::registration {

// H = -sum_i p_i log2 p_i with p_i = counts[i] / sum(counts), empty bins
// skipped (0 log 0 = 0), in bits. All zero (or no bins): 0.
double HistogramEntropyBits(const std::vector<size_t>& counts);

// Occupancy-grid entropy: the histogram of the points over the voxels of
// edge voxel_m (> 0) aligned to the origin (floor(p / voxel_m), PCL's
// boundaries), so two clouds share the grid. N points in N voxels: log2 N;
// all in one voxel: 0.
absl::StatusOr<double> VoxelOccupancyEntropyBits(const PointCloud& cloud, double voxel_m);

// Per-axis histogram entropy: for axis a, `bins` equal-width bins over
// [min(a), max(a)] (values outside are counted in the end bins; a zero-width
// range puts every value in bin 0).
absl::StatusOr<Eigen::Vector3d> AxisHistogramEntropyBits(const PointCloud& cloud, int bins,
                                                         const Eigen::Vector3d& min,
                                                         const Eigen::Vector3d& max);

// Pincus (1991) ApEn(m, r), natural log: with x(i) = (u_i .. u_{i+m-1}),
// i = 1..N-m+1, C_i^m(r) = #{j : max_k |u_{i+k} - u_{j+k}| <= r} / (N-m+1)
// (self-match counted, so the log is defined), Phi^m = mean_i ln C_i^m, and
// ApEn = Phi^m - Phi^{m+1}. Needs m >= 1, r >= 0 finite, N >= m + 2. O(N^2).
absl::StatusOr<double> ApproximateEntropy(const std::vector<double>& series, int m, double r);

// The series ApEn is applied to: each point's range |p| (distance from the
// sensor origin, m) in file order, i.e. the scan's range profile. Every
// `stride`-th point from the first, so long scans stay O((N / stride)^2).
std::vector<double> RangeProfile(const PointCloud& cloud, size_t stride = 1);

struct CloudEntropyOptions {
  double voxel_m = 0;             // occupancy grid edge; 0: longest bounding-box edge / bins
  int bins = 64;                  // per-axis histogram bins (and the default grid resolution)
  int m = 2;                      // ApEn embedding dimension
  double r = 0;                   // ApEn tolerance in m; 0: 0.2 x the range profile's SD
  size_t apen_max_points = 5000;  // the profile is strided down to at most this
};

// The grid and tolerances actually used, fixed on one cloud so a second
// (e.g. filtered) cloud is measured on the same grid, bins and r.
struct EntropyFrame {
  double voxel_m = 1;
  int bins = 64;
  Eigen::Vector3d min = Eigen::Vector3d::Zero();  // per-axis histogram ranges
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  int m = 2;
  double r = 0;
  size_t apen_max_points = 5000;
};

struct CloudStats {
  size_t points = 0;
  Eigen::Vector3d min = Eigen::Vector3d::Zero();  // bounding box; zero when empty
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  double voxel_entropy_bits = 0;
  Eigen::Vector3d axis_entropy_bits = Eigen::Vector3d::Zero();
  std::optional<double> approximate_entropy;  // none when the profile is too short
  size_t apen_series_length = 0;
  size_t apen_stride = 1;
};

// Checks the options (voxel >= 0, 1 <= bins <= 1e6, 1 <= m <= 10, r >= 0,
// all finite) and fixes the frame on `cloud`.
absl::StatusOr<EntropyFrame> ResolveEntropyFrame(const PointCloud& cloud,
                                                 const CloudEntropyOptions& options);

absl::StatusOr<CloudStats> ComputeCloudStats(const PointCloud& cloud, const EntropyFrame& frame);

}  // namespace gtbench::registration
