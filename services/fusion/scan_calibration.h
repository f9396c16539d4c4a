// The fixed transform between the frame an instrument tracks (the prism
// frame the theodolite gives, the iSpace sensor) and the scanner's own
// frame, T_tracked_scanner (the ETH paper's T_B<-T), from repeated scans of
// a calibration room: each overlapping pair of scans is registered by our
// ICP core, giving the scanner's motion B between them; the tracker gives
// the tracked frame's motion A; the unknown X solves A X = X B for every
// pair (hand-eye calibration). Rotation from the motions' rotation axes
// (alpha = R_X beta, Park and Martin's closed form), translation by linear
// least squares ((R_A - I) t_X = R_X t_B - t_A).
#pragma once

#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "common/geometry/se3.h"
#include "common/pointcloud/point_cloud.h"
#include "services/registration/registration.h"

namespace gtbench::fusion {

struct ScanCalibrationOptions {
  registration::IcpOptions icp;
  // A pair's registration counts when it converged with at least this
  // fitness (inliers / source points).
  double min_fitness = 0.6;
  // Pairs that rotate less say little about the rotation axis: left out of
  // the rotation fit (all converged pairs enter the translation fit).
  double min_rotation_rad = 0.1;
};

struct ScanCalibrationResult {
  SE3 T_tracked_scanner;
  size_t pairs = 0, pairs_used = 0, pairs_for_rotation = 0;
  // RMS over the pairs used of A X - X B: rotation angle and translation.
  double rotation_rms_rad = 0, translation_rms_m = 0;
};

// `scans[i]` is scan i in the scanner frame, `T_world_tracked[i]` the
// tracked frame's pose when it was taken; `T_tracked_scanner_guess` seeds
// the registrations (a rough hand measurement is enough). Every pair of
// scans is tried. INVALID_ARGUMENT for mismatched or non-finite input,
// FAILED_PRECONDITION when fewer than two pairs with non-parallel rotation
// axes register (the rotation is then not determined).
absl::StatusOr<ScanCalibrationResult> CalibrateScannerFrame(
    std::span<const PointCloud> scans, std::span<const SE3> T_world_tracked,
    const SE3& T_tracked_scanner_guess, const ScanCalibrationOptions& options = {});

}  // namespace gtbench::fusion
