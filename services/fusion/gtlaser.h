// GTlaser as RAWSEEDS built it: fixed planar lasers around an arena watch a
// robot with a rectangular hull; per scan, the robot's points are separated
// from the static scene and the hull outline is fitted to them, giving a
// 3-DoF pose with covariance that FuseSources consumes as a Pose3Row source.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "absl/status/statusor.h"
#include "common/geometry/se2.h"
#include "services/fusion/gtlaser_background.h"
#include "services/fusion/gtlaser_hull_icp.h"
#include "services/fusion/gtlaser_scan.h"
#include "services/fusion/sources.h"

namespace gtbench::fusion {

struct GtLaserOptions {
  RectangleHull hull;
  BackgroundOptions background;
  HullIcpOptions icp;
  // Points farther than this from the previous pose's hull outline are not
  // the robot (people, carts, other robots far away).
  double gate_m = 1.5;
  size_t min_points = 10;  // fewer foreground points inside the gate: no pose
  // A fitted pose farther than this from the previous good one is refused
  // (a capture by something else, or a lost track).
  double max_jump_m = 0.5;
  double max_jump_rad = 0.6;
};

enum class GtLaserFailure {
  kNone,
  kTooFewPoints,  // occluded, out of view, or everything gated away
  kNotConverged,
  kJump,
};

// A pose whose geometry leaves a direction unobservable (one visible side:
// the slide along it) is kept, not refused: fit.degenerate is set and that
// direction carries HullIcpOptions::degenerate_std_m, so the fuser takes it
// from other sources while the well-seen directions still count.
struct GtLaserOutcome {
  int64_t stamp_ns = 0;
  GtLaserFailure failure = GtLaserFailure::kNone;
  std::string reason;                   // empty when a pose was produced
  size_t foreground_points = 0;         // off the background, inside the gate
  HullFit fit;                          // of the last attempt (also when refused)
  std::optional<SE2> T_world_body;      // set iff failure == kNone
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // world (x, y, theta)
};

struct GtLaserTrack {
  BackgroundModel background;
  std::vector<GtLaserOutcome> outcomes;  // one per frame, in order
  size_t poses = 0;
};

// Tracks the robot through `frames` (stamps strictly increasing, every frame
// with one scan per laser and the same beam layout per laser throughout)
// starting from `T_world_body_initial`, the pose at or just before the first
// frame. Lost track: a frame that yields no pose leaves the tracker at the
// last good pose, and the next frame starts (gate and ICP) from there, so a
// short occlusion costs only its own frames. INVALID_ARGUMENT for a bad
// scan, laser count, beam layout or stamp order, naming the frame and laser.
absl::StatusOr<GtLaserTrack> TrackGtLaser(std::span<const GtLaserFrame> frames,
                                          std::span<const SE2> T_world_lasers,
                                          const SE2& T_world_body_initial,
                                          const GtLaserOptions& options = {});

// The produced poses as a FuseSources pose3 source (failed frames skipped).
std::vector<Pose3Row> ToPose3Rows(std::span<const GtLaserOutcome> outcomes);

std::string_view GtLaserFailureName(GtLaserFailure failure);

}  // namespace gtbench::fusion
