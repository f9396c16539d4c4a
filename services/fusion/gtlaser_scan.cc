#include "services/fusion/gtlaser_scan.h"

#include <cmath>
#include <numbers>

#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"

namespace gtbench::fusion {

absl::Status ValidatePlanarScan(const PlanarScan& scan, std::string_view where) {
  auto error = [&](std::string_view what) {
    return absl::InvalidArgumentError(StrCat(where, ": ", what));
  };
  if (!std::isfinite(scan.angle_min_rad) || !std::isfinite(scan.angle_increment_rad)) {
    return error("angle_min_rad and angle_increment_rad must be finite");
  }
  if (scan.angle_increment_rad == 0.0) return error("angle_increment_rad is zero");
  if (!std::isfinite(scan.range_min_m) || !std::isfinite(scan.range_max_m) ||
      scan.range_min_m < 0 || scan.range_min_m >= scan.range_max_m) {
    return error(StrCat("range limits [", scan.range_min_m, ", ", scan.range_max_m,
                        "] m are not 0 <= range_min < range_max, finite"));
  }
  const size_t n = scan.ranges_m.size();
  if (n > kMaxBeamsPerScan) {
    return error(StrCat(n, " ranges exceed the limit of ", kMaxBeamsPerScan));
  }
  // One turn plus one increment of slack: a 360 deg laser repeats its first beam.
  const double sweep = std::abs(scan.angle_increment_rad) * static_cast<double>(n > 0 ? n - 1 : 0);
  if (sweep > 2 * std::numbers::pi + std::abs(scan.angle_increment_rad)) {
    return error(StrCat(n, " beams of ", scan.angle_increment_rad,
                        " rad sweep more than one turn"));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<Eigen::Vector2d>> ScanToWorld(const PlanarScan& scan,
                                                         const SE2& T_world_laser) {
  GTB_RETURN_IF_ERROR(ValidatePlanarScan(scan, "scan"));
  std::vector<Eigen::Vector2d> points;
  points.reserve(scan.ranges_m.size());
  for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const float r = scan.ranges_m[i];
    if (IsValidReturn(scan, r)) points.push_back(T_world_laser * BeamPoint(scan, i, r));
  }
  return points;
}

absl::Status ValidateGtLaserFrames(std::span<const GtLaserFrame> frames, size_t laser_count) {
  for (size_t f = 0; f < frames.size(); ++f) {
    const GtLaserFrame& frame = frames[f];
    if (frame.scans.size() != laser_count) {
      return absl::InvalidArgumentError(StrCat("frame ", f, ": ", frame.scans.size(),
                                               " scans for ", laser_count, " lasers"));
    }
    if (f > 0 && frame.stamp_ns <= frames[f - 1].stamp_ns) {
      return absl::InvalidArgumentError(StrCat("frame ", f, ": stamp ", frame.stamp_ns,
                                               " ns does not follow ", frames[f - 1].stamp_ns));
    }
    for (size_t l = 0; l < laser_count; ++l) {
      const PlanarScan& scan = frame.scans[l];
      GTB_RETURN_IF_ERROR(ValidatePlanarScan(scan, StrCat("frame ", f, " laser ", l)));
      const PlanarScan& first = frames[0].scans[l];
      if (scan.ranges_m.size() != first.ranges_m.size() ||
          scan.angle_min_rad != first.angle_min_rad ||
          scan.angle_increment_rad != first.angle_increment_rad) {
        return absl::InvalidArgumentError(
            StrCat("frame ", f, " laser ", l, ": beam layout (", scan.ranges_m.size(),
                   " beams from ", scan.angle_min_rad, " rad by ", scan.angle_increment_rad,
                   ") differs from frame 0's; a fixed laser keeps its layout"));
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace gtbench::fusion
