#include "services/registration/cloud_entropy.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"

namespace gtbench::registration {
namespace {

// Voxel indices beyond this lose integer precision in a double; a grid that
// fine is a wrong flag, not a measurement.
constexpr double kMaxVoxelIndex = 1e15;

struct VoxelKeyHash {
  size_t operator()(const std::array<int64_t, 3>& key) const {
    uint64_t h = 1469598103934665603ull;
    for (int64_t k : key) {
      h ^= static_cast<uint64_t>(k);
      h *= 1099511628211ull;
    }
    return static_cast<size_t>(h);
  }
};

double StandardDeviation(const std::vector<double>& values) {
  if (values.size() < 2) return 0;
  double mean = 0;
  for (double v : values) mean += v;
  mean /= static_cast<double>(values.size());
  double sum_sq = 0;
  for (double v : values) sum_sq += (v - mean) * (v - mean);
  return std::sqrt(sum_sq / static_cast<double>(values.size() - 1));
}

// Phi^m(r) of Pincus: mean over the N-m+1 templates of ln(matches / (N-m+1)).
double Phi(const std::vector<double>& u, int m, double r) {
  const size_t count = u.size() - static_cast<size_t>(m) + 1;
  double sum = 0;
  for (size_t i = 0; i < count; ++i) {
    size_t matches = 0;
    for (size_t j = 0; j < count; ++j) {
      bool close = true;
      for (int k = 0; k < m && close; ++k) close = std::abs(u[i + k] - u[j + k]) <= r;
      matches += close ? 1 : 0;
    }
    sum += std::log(static_cast<double>(matches) / static_cast<double>(count));
  }
  return sum / static_cast<double>(count);
}

size_t ApenStride(size_t points, size_t max_points) {
  if (max_points == 0 || points <= max_points) return 1;
  return (points + max_points - 1) / max_points;
}

}  // namespace

double HistogramEntropyBits(const std::vector<size_t>& counts) {
  double total = 0;
  for (size_t c : counts) total += static_cast<double>(c);
  if (total == 0) return 0;
  double h = 0;
  for (size_t c : counts) {
    if (c == 0) continue;
    const double p = static_cast<double>(c) / total;
    h -= p * std::log2(p);
  }
  // Rounding can leave -0 or -1e-17 for a single full bin.
  return std::max(0.0, h);
}

absl::StatusOr<double> VoxelOccupancyEntropyBits(const PointCloud& cloud, double voxel_m) {
  if (!(voxel_m > 0) || !std::isfinite(voxel_m)) {
    return absl::InvalidArgumentError(
        StrCat("voxel size must be positive and finite, got ", voxel_m));
  }
  std::unordered_map<std::array<int64_t, 3>, size_t, VoxelKeyHash> occupancy;
  for (size_t i = 0; i < cloud.size(); ++i) {
    std::array<int64_t, 3> key;
    for (int a = 0; a < 3; ++a) {
      const double index = std::floor(cloud.points[i][a] / voxel_m);
      if (!(std::abs(index) < kMaxVoxelIndex)) {
        return absl::InvalidArgumentError(
            StrCat("point ", i, ": voxel index ", index, " along axis ", a,
                   " is out of range; the voxel size ", voxel_m, " is too small for this cloud"));
      }
      key[a] = static_cast<int64_t>(index);
    }
    ++occupancy[key];
  }
  std::vector<size_t> counts;
  counts.reserve(occupancy.size());
  for (const auto& [key, count] : occupancy) counts.push_back(count);
  // Summation order follows the hash map; sort so results are reproducible.
  std::sort(counts.begin(), counts.end());
  return HistogramEntropyBits(counts);
}

absl::StatusOr<Eigen::Vector3d> AxisHistogramEntropyBits(const PointCloud& cloud, int bins,
                                                         const Eigen::Vector3d& min,
                                                         const Eigen::Vector3d& max) {
  if (bins < 1) return absl::InvalidArgumentError(StrCat("bins must be >= 1, got ", bins));
  if (!min.allFinite() || !max.allFinite()) {
    return absl::InvalidArgumentError("histogram range is not finite");
  }
  Eigen::Vector3d entropy;
  for (int a = 0; a < 3; ++a) {
    std::vector<size_t> counts(static_cast<size_t>(bins), 0);
    const double width = max[a] - min[a];
    for (const Eigen::Vector3d& p : cloud.points) {
      double bin = 0;
      if (width > 0) bin = std::floor((p[a] - min[a]) / width * bins);
      bin = std::clamp(bin, 0.0, static_cast<double>(bins - 1));
      ++counts[static_cast<size_t>(bin)];
    }
    entropy[a] = HistogramEntropyBits(counts);
  }
  return entropy;
}

absl::StatusOr<double> ApproximateEntropy(const std::vector<double>& series, int m, double r) {
  if (m < 1) return absl::InvalidArgumentError(StrCat("ApEn m must be >= 1, got ", m));
  if (!(r >= 0) || !std::isfinite(r)) {
    return absl::InvalidArgumentError(StrCat("ApEn r must be >= 0 and finite, got ", r));
  }
  if (series.size() < static_cast<size_t>(m) + 2) {
    return absl::InvalidArgumentError(
        StrCat("ApEn(m = ", m, ") needs at least ", m + 2, " values, got ", series.size()));
  }
  for (size_t i = 0; i < series.size(); ++i) {
    if (!std::isfinite(series[i])) {
      return absl::InvalidArgumentError(StrCat("ApEn: value ", i, " is not finite"));
    }
  }
  return Phi(series, m, r) - Phi(series, m + 1, r);
}

std::vector<double> RangeProfile(const PointCloud& cloud, size_t stride) {
  if (stride == 0) stride = 1;
  std::vector<double> ranges;
  ranges.reserve(cloud.size() / stride + 1);
  for (size_t i = 0; i < cloud.size(); i += stride) ranges.push_back(cloud.points[i].norm());
  return ranges;
}

absl::StatusOr<EntropyFrame> ResolveEntropyFrame(const PointCloud& cloud,
                                                 const CloudEntropyOptions& options) {
  if (!(options.voxel_m >= 0) || !std::isfinite(options.voxel_m)) {
    return absl::InvalidArgumentError(
        StrCat("--voxel must be >= 0 and finite, got ", options.voxel_m));
  }
  if (options.bins < 1 || options.bins > 1000000) {
    return absl::InvalidArgumentError(StrCat("--bins must be in [1, 1000000], got ", options.bins));
  }
  if (options.m < 1 || options.m > 10) {
    return absl::InvalidArgumentError(StrCat("--m must be in [1, 10], got ", options.m));
  }
  if (!(options.r >= 0) || !std::isfinite(options.r)) {
    return absl::InvalidArgumentError(StrCat("--r must be >= 0 and finite, got ", options.r));
  }
  EntropyFrame frame;
  frame.bins = options.bins;
  frame.m = options.m;
  frame.apen_max_points = options.apen_max_points;
  if (!cloud.empty()) {
    frame.min = frame.max = cloud.points[0];
    for (const Eigen::Vector3d& p : cloud.points) {
      frame.min = frame.min.cwiseMin(p);
      frame.max = frame.max.cwiseMax(p);
    }
  }
  frame.voxel_m = options.voxel_m;
  if (frame.voxel_m == 0) {
    const double longest = (frame.max - frame.min).maxCoeff();
    // A single point (or none) has no extent: any grid gives 0 bits.
    frame.voxel_m = longest > 0 ? longest / options.bins : 1.0;
  }
  frame.r = options.r;
  if (frame.r == 0) {
    frame.r = 0.2 * StandardDeviation(
                        RangeProfile(cloud, ApenStride(cloud.size(), options.apen_max_points)));
  }
  return frame;
}

absl::StatusOr<CloudStats> ComputeCloudStats(const PointCloud& cloud, const EntropyFrame& frame) {
  CloudStats stats;
  stats.points = cloud.size();
  if (!cloud.empty()) {
    stats.min = stats.max = cloud.points[0];
    for (const Eigen::Vector3d& p : cloud.points) {
      stats.min = stats.min.cwiseMin(p);
      stats.max = stats.max.cwiseMax(p);
    }
  }
  GTB_ASSIGN_OR_RETURN(stats.voxel_entropy_bits, VoxelOccupancyEntropyBits(cloud, frame.voxel_m));
  GTB_ASSIGN_OR_RETURN(stats.axis_entropy_bits,
                       AxisHistogramEntropyBits(cloud, frame.bins, frame.min, frame.max));
  stats.apen_stride = ApenStride(cloud.size(), frame.apen_max_points);
  const std::vector<double> profile = RangeProfile(cloud, stats.apen_stride);
  stats.apen_series_length = profile.size();
  if (profile.size() >= static_cast<size_t>(frame.m) + 2) {
    GTB_ASSIGN_OR_RETURN(stats.approximate_entropy, ApproximateEntropy(profile, frame.m, frame.r));
  }
  return stats;
}

}  // namespace gtbench::registration
