// GTlaser's model of the static scene, per laser and beam, so that the
// robot's points can be told from the walls.
//
// Why per-beam range quantiles: anything in front of a fixed laser (robot,
// person) can only shorten a beam, so the static range is at the far end of
// that beam's range distribution. The background of a beam is a high
// quantile (default 0.9) of its ranges over frames spread over the whole
// run; it stays right as long as the beam is blocked in fewer than ~90 % of
// those frames. "The first N frames" would learn a robot that stands still
// at the start as scenery, and a per-cell majority vote would do the same
// once it stood still for half the run; the quantile does neither. A high
// quantile rather than the maximum keeps a rare long return (noise, a door
// opening) from hiding the robot on that beam.
#pragma once

#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "services/fusion/gtlaser_scan.h"

namespace gtbench::fusion {

struct BackgroundOptions {
  double quantile = 0.9;
  // A return at least this much shorter than the beam's background is
  // foreground: a few range-noise sigmas plus the quantile's own bias.
  double margin_m = 0.06;
  // Frames the model is learned from, evenly spread over the run (memory:
  // max_frames x beams x lasers floats).
  size_t max_frames = 500;
};

struct BackgroundModel {
  // [laser][beam]; +inf when the beam mostly has no return.
  std::vector<std::vector<float>> range_m;
  double margin_m = 0.06;

  // Precondition: laser and beam inside the model.
  bool IsForeground(size_t laser, size_t beam, const PlanarScan& scan, float range_m) const {
    const double background_m = this->range_m[laser][beam];
    return IsValidReturn(scan, range_m) && static_cast<double>(range_m) < background_m - margin_m;
  }
};

// INVALID_ARGUMENT as ValidateGtLaserFrames, or for a quantile outside
// [0, 1], a negative margin, max_frames of 0, or no frames.
absl::StatusOr<BackgroundModel> BuildBackgroundModel(std::span<const GtLaserFrame> frames,
                                                     size_t laser_count,
                                                     const BackgroundOptions& options);

}  // namespace gtbench::fusion
