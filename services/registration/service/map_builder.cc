#include "services/registration/service/map_builder.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/strings/str_cat.h"

namespace gtbench::registration {
namespace {

// Voxel indices stay well inside int64 and exact in double.
constexpr double kMaxIndex = 1e15;

}  // namespace

absl::Status MapBuilder::Add(const PointCloud& scan, const Eigen::Matrix4d& T) {
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T.topRightCorner<3, 1>();
  const bool with_intensity = scan.has_intensities();
  if (!with_intensity) intensities_ = false;
  ++scans_;
  if (voxel_m_ <= 0) {
    if (points_.size() + scan.size() > max_points_) {
      return absl::ResourceExhaustedError(
          StrCat("the map would hold more than ", max_points_,
                 " points; set map_voxel_m to thin it"));
    }
    for (size_t k = 0; k < scan.size(); ++k) {
      points_.points.push_back(R * scan.points[k] + t);
      points_.intensities.push_back(with_intensity ? scan.intensities[k] : 0.0f);
    }
    return absl::OkStatus();
  }
  // p * (1 / voxel), as VoxelGridDownsample: a point on a boundary falls
  // into the same voxel in both.
  const double inverse = 1.0 / voxel_m_;
  for (size_t k = 0; k < scan.size(); ++k) {
    const Eigen::Vector3d p = R * scan.points[k] + t;
    const Eigen::Vector3d f = (p * inverse).array().floor();
    if (!(f.cwiseAbs().maxCoeff() < kMaxIndex)) {
      return absl::OutOfRangeError(
          StrCat("map_voxel_m ", voxel_m_, " is too small for a map reaching ", p.norm(), " m"));
    }
    Cell& cell = voxels_[Key{static_cast<int64_t>(f.x()), static_cast<int64_t>(f.y()),
                             static_cast<int64_t>(f.z())}];
    cell.sum += p;
    if (with_intensity) cell.intensity_sum += scan.intensities[k];
    ++cell.count;
    if (voxels_.size() > max_points_) {
      return absl::ResourceExhaustedError(
          StrCat("the map would hold more than ", max_points_,
                 " voxels; set a larger map_voxel_m"));
    }
  }
  return absl::OkStatus();
}

PointCloud MapBuilder::Build() const {
  const bool intensities = intensities_ && scans_ > 0;
  if (voxel_m_ <= 0) {
    PointCloud out;
    out.points = points_.points;
    if (intensities) out.intensities = points_.intensities;
    return out;
  }
  std::vector<std::pair<Key, const Cell*>> cells;
  cells.reserve(voxels_.size());
  for (const auto& [key, cell] : voxels_) cells.emplace_back(key, &cell);
  std::sort(cells.begin(), cells.end(), [](const auto& a, const auto& b) {
    if (a.first.x != b.first.x) return a.first.x < b.first.x;
    if (a.first.y != b.first.y) return a.first.y < b.first.y;
    return a.first.z < b.first.z;
  });
  PointCloud out;
  out.points.reserve(cells.size());
  for (const auto& [key, cell] : cells) {
    out.points.push_back(cell->sum / double(cell->count));
    if (intensities) {
      out.intensities.push_back(static_cast<float>(cell->intensity_sum / double(cell->count)));
    }
  }
  return out;
}

}  // namespace gtbench::registration
