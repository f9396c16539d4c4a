// The globally consistent cloud of a registered sequence: every scan moved
// by its optimised pose into one frame, through a voxel grid accumulated
// scan by scan, so a week of scans never has to be in memory at once. The
// grid's centroids are those of one grid over the whole union (PCL's voxel
// boundaries, floor(p / voxel)); only the summation order differs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <unordered_map>

#include "absl/status/statusor.h"
#include <Eigen/Core>

#include "common/pointcloud/point_cloud.h"

namespace gtbench::registration {

class MapBuilder {
 public:
  // `voxel_m` 0 keeps every point. At most `max_points` points (or voxels).
  MapBuilder(double voxel_m, size_t max_points) : voxel_m_(voxel_m), max_points_(max_points) {}

  // Adds `scan` seen from T_world_scan. RESOURCE_EXHAUSTED past max_points;
  // OUT_OF_RANGE when a point's voxel index does not fit (a voxel far too
  // small for the map's extent). Intensities survive only when every scan
  // has them.
  absl::Status Add(const PointCloud& scan, const Eigen::Matrix4d& T_world_scan);

  size_t size() const { return voxel_m_ > 0 ? voxels_.size() : points_.size(); }

  // Voxels in index order (x, then y, then z), so equal input gives an
  // equal cloud.
  PointCloud Build() const;

 private:
  struct Key {
    int64_t x, y, z;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    size_t operator()(const Key& k) const {
      uint64_t h = static_cast<uint64_t>(k.x) * 0x9E3779B97F4A7C15ull;
      h ^= static_cast<uint64_t>(k.y) + 0x7F4A7C159E3779B9ull + (h << 6) + (h >> 2);
      h ^= static_cast<uint64_t>(k.z) + 0x94D049BB133111EBull + (h << 6) + (h >> 2);
      return static_cast<size_t>(h);
    }
  };
  struct Cell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double intensity_sum = 0;
    int64_t count = 0;
  };

  double voxel_m_;
  size_t max_points_;
  bool intensities_ = true;
  size_t scans_ = 0;
  std::unordered_map<Key, Cell, KeyHash> voxels_;
  PointCloud points_;  // voxel 0
};

}  // namespace gtbench::registration
