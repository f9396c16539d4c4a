#include "services/fusion/gtlaser.h"

#include <cmath>

#include "common/geometry/angles.h"
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"

namespace gtbench::fusion {
namespace {

absl::Status ValidateOptions(const GtLaserOptions& o) {
  const RectangleHull& h = o.hull;
  if (!(h.length_m > 0) || !(h.width_m > 0) || !std::isfinite(h.length_m) ||
      !std::isfinite(h.width_m) || !h.center_body_m.allFinite()) {
    return absl::InvalidArgumentError(StrCat("hull ", h.length_m, " x ", h.width_m,
                                             " m: sizes must be finite and > 0, centre finite"));
  }
  const double positive[] = {o.gate_m, o.max_jump_m, o.max_jump_rad, o.icp.max_corr_dist_m,
                             o.icp.huber_k_m, o.icp.inlier_m, o.icp.degenerate_std_m};
  for (double v : positive) {
    if (!(v > 0) || !std::isfinite(v)) {
      return absl::InvalidArgumentError(
          StrCat("GTlaser option ", v, ": gates, jumps, ICP distances must be finite and > 0"));
    }
  }
  if (o.icp.max_iterations < 1) {
    return absl::InvalidArgumentError(StrCat("ICP max_iterations ", o.icp.max_iterations, " < 1"));
  }
  return absl::OkStatus();
}

// Foreground points of one frame within the gate around the previous hull.
std::vector<Eigen::Vector2d> ForegroundPoints(const GtLaserFrame& frame,
                                              std::span<const SE2> T_world_lasers,
                                              const BackgroundModel& background,
                                              const SE2& T_world_body_prev,
                                              const GtLaserOptions& options) {
  std::vector<Eigen::Vector2d> points;
  const SE2 T_body_world = T_world_body_prev.Inverse();
  for (size_t l = 0; l < frame.scans.size(); ++l) {
    const PlanarScan& scan = frame.scans[l];
    for (size_t b = 0; b < scan.ranges_m.size(); ++b) {
      const float r = scan.ranges_m[b];
      if (!background.IsForeground(l, b, scan, r)) continue;
      const Eigen::Vector2d p = T_world_lasers[l] * BeamPoint(scan, b, r);
      if (DistanceToOutline(options.hull, T_body_world * p) <= options.gate_m) points.push_back(p);
    }
  }
  return points;
}

}  // namespace

std::string_view GtLaserFailureName(GtLaserFailure failure) {
  switch (failure) {
    case GtLaserFailure::kNone: return "none";
    case GtLaserFailure::kTooFewPoints: return "too_few_points";
    case GtLaserFailure::kNotConverged: return "not_converged";
    case GtLaserFailure::kJump: return "jump";
  }
  return "unknown";
}

absl::StatusOr<GtLaserTrack> TrackGtLaser(std::span<const GtLaserFrame> frames,
                                          std::span<const SE2> T_world_lasers,
                                          const SE2& T_world_body_initial,
                                          const GtLaserOptions& options) {
  GTB_RETURN_IF_ERROR(ValidateOptions(options));
  if (T_world_lasers.empty()) return absl::InvalidArgumentError("no lasers");
  for (size_t l = 0; l < T_world_lasers.size(); ++l) {
    if (!T_world_lasers[l].t.allFinite() || !std::isfinite(T_world_lasers[l].theta)) {
      return absl::InvalidArgumentError(StrCat("laser ", l, ": pose is not finite"));
    }
  }
  if (!T_world_body_initial.t.allFinite() || !std::isfinite(T_world_body_initial.theta)) {
    return absl::InvalidArgumentError("initial robot pose is not finite");
  }
  GtLaserTrack track;
  if (frames.empty()) return track;
  // Validates every frame (laser count, layouts, stamps) as well.
  GTB_ASSIGN_OR_RETURN(track.background,
                       BuildBackgroundModel(frames, T_world_lasers.size(), options.background));

  SE2 T_last_good = T_world_body_initial;
  T_last_good.theta = WrapAngle(T_last_good.theta);
  track.outcomes.reserve(frames.size());
  for (const GtLaserFrame& frame : frames) {
    GtLaserOutcome& out = track.outcomes.emplace_back();
    out.stamp_ns = frame.stamp_ns;
    const std::vector<Eigen::Vector2d> points =
        ForegroundPoints(frame, T_world_lasers, track.background, T_last_good, options);
    out.foreground_points = points.size();
    if (points.size() < options.min_points) {
      out.failure = GtLaserFailure::kTooFewPoints;
      out.reason = StrCat(points.size(), " foreground points within ", options.gate_m,
                          " m of the last pose, need ", options.min_points);
      continue;
    }
    out.fit = FitHull(points, options.hull, T_last_good, options.icp);
    if (!out.fit.converged) {
      out.failure = GtLaserFailure::kNotConverged;
      out.reason = StrCat("ICP did not converge in ", out.fit.iterations, " iterations (",
                          out.fit.points_used, " inliers of ", points.size(), " points)");
      continue;
    }
    const double jump_m = (out.fit.T_world_body.t - T_last_good.t).norm();
    const double jump_rad = std::abs(WrapAngle(out.fit.T_world_body.theta - T_last_good.theta));
    if (jump_m > options.max_jump_m || jump_rad > options.max_jump_rad) {
      out.failure = GtLaserFailure::kJump;
      out.reason = StrCat("pose jumped ", jump_m, " m, ", jump_rad,
                          " rad from the last good one (limits ", options.max_jump_m, " m, ",
                          options.max_jump_rad, " rad)");
      continue;
    }
    out.T_world_body = out.fit.T_world_body;
    out.covariance = out.fit.covariance;
    T_last_good = out.fit.T_world_body;
    ++track.poses;
  }
  return track;
}

std::vector<Pose3Row> ToPose3Rows(std::span<const GtLaserOutcome> outcomes) {
  std::vector<Pose3Row> rows;
  for (const GtLaserOutcome& o : outcomes) {
    if (!o.T_world_body) continue;
    Pose3Row row;
    row.stamp_ns = o.stamp_ns;
    row.x = o.T_world_body->t.x();
    row.y = o.T_world_body->t.y();
    row.theta = WrapAngle(o.T_world_body->theta);
    row.covariance = o.covariance;
    rows.push_back(row);
  }
  return rows;
}

}  // namespace gtbench::fusion
