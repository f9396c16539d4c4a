// Planar scans of GTlaser's fixed lasers (the fields of
// gtbench.v1.PlanarScanPayload), their checks, and their world points.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/geometry/se2.h"

namespace gtbench::fusion {

struct PlanarScan {
  double angle_min_rad = 0;  // of the first range, counter-clockwise from the laser's +x
  double angle_increment_rad = 0;
  double range_min_m = 0;
  double range_max_m = 0;
  std::vector<float> ranges_m;  // NaN (or anything outside [min, max]): no return
};

// Beyond this a scan is refused rather than processed (the densest planar
// lasers give ~1.5e4 beams per sweep).
inline constexpr size_t kMaxBeamsPerScan = 100'000;

// What every use of a scan relies on: finite fields, a non-zero increment,
// a sweep of at most one turn, 0 <= range_min < range_max, at most
// kMaxBeamsPerScan ranges. INVALID_ARGUMENT prefixed with `where`.
absl::Status ValidatePlanarScan(const PlanarScan& scan, std::string_view where);

// A valid return: finite and within [range_min, range_max] (inclusive, as
// ROS's LaserScan).
inline bool IsValidReturn(const PlanarScan& scan, float range_m) {
  return std::isfinite(range_m) && range_m >= scan.range_min_m && range_m <= scan.range_max_m;
}

// The point of beam i at range r in the laser frame.
inline Eigen::Vector2d BeamPoint(const PlanarScan& scan, size_t i, double range_m) {
  const double a = scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
  return {range_m * std::cos(a), range_m * std::sin(a)};
}

// World points of the valid returns; the others are dropped. Errors as
// ValidatePlanarScan.
absl::StatusOr<std::vector<Eigen::Vector2d>> ScanToWorld(const PlanarScan& scan,
                                                         const SE2& T_world_laser);

// All fixed lasers' sweeps at one stamp, scans[i] from laser i.
struct GtLaserFrame {
  int64_t stamp_ns = 0;
  std::vector<PlanarScan> scans;
};

// Every frame has `laser_count` valid scans, each laser keeps the beam
// layout (count, first angle, increment) of its first frame, stamps strictly
// increase. INVALID_ARGUMENT naming the frame and laser otherwise.
absl::Status ValidateGtLaserFrames(std::span<const GtLaserFrame> frames, size_t laser_count);

}  // namespace gtbench::fusion
