// The robot's rectangular hull fitted to the points the fixed lasers see of
// it: point-to-line ICP on the outline (nearest side per point, so one or two
// visible sides are enough), Huber-weighted Gauss-Newton on world
// (x, y, theta), and the covariance the fit itself supports.
#pragma once

#include <span>

#include <Eigen/Core>

#include "common/geometry/se2.h"

namespace gtbench::fusion {

struct RectangleHull {
  double length_m = 0.6;  // along body x
  double width_m = 0.4;   // along body y
  Eigen::Vector2d center_body_m = Eigen::Vector2d::Zero();  // rectangle centre in the body frame
};

// Unsigned distance from a body-frame point to the hull's outline (inside
// points too: the lasers see the outline, never the inside).
double DistanceToOutline(const RectangleHull& hull, const Eigen::Vector2d& p_body);

struct HullIcpOptions {
  int max_iterations = 40;
  double max_corr_dist_m = 0.25;  // farther from the nearest side: no correspondence
  double huber_k_m = 0.02;        // Huber threshold on the point-to-line residual
  // After convergence, points within this of their side make the statistics
  // (points used, RMSE, sigma^2, covariance).
  double inlier_m = 0.06;
  double translation_eps_m = 1e-5;  // converged when a step is below both
  double rotation_eps_rad = 1e-5;
  // sigma floor: a noise-free fit would otherwise claim a zero covariance.
  double sigma_floor_m = 0.002;
  // Degeneracy: with theta scaled by the hull's half diagonal, a direction
  // of the final fit carrying less information than this many points' worth
  // (one visible side: the slide along it carries none) is reported with
  // degenerate_std_m (m, or half-diagonal x rad) instead of a made-up small
  // variance. The steps leave such a direction where it started.
  double min_direction_information = 3.0;
  double degenerate_std_m = 1.0;
};

struct HullFit {
  SE2 T_world_body;
  // World (x, y, theta): sigma^2 (J^T J)^-1 over the inliers, sigma^2 =
  // max(sum r^2 / (n - 3), sigma_floor^2); degenerate directions as above.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  size_t correspondences = 0;  // within max_corr_dist_m at the last iteration
  size_t points_used = 0;      // inliers
  double rmse_m = 0;           // of the inliers' residuals
  int iterations = 0;
  bool converged = false;
  bool degenerate = false;     // some direction was below min_direction_information
};

// Fits from `T_world_body_initial`. Points are world points already
// separated from the background; outliers (a person nearby) are handled by
// max_corr_dist_m and the Huber weights. Never fails: a fit with fewer than
// 4 inliers comes back not converged.
HullFit FitHull(std::span<const Eigen::Vector2d> points_world, const RectangleHull& hull,
                const SE2& T_world_body_initial, const HullIcpOptions& options);

}  // namespace gtbench::fusion
