#include "services/fusion/gtlaser_hull_icp.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "common/geometry/angles.h"

namespace gtbench::fusion {
namespace {

// The nearest feature of the outline to a rectangle-centred point q,
// linearised as a line n^T q = h: a side (n its outward normal) when q
// projects inside it, else the corner (n from the corner to q). The corner
// case matters: a point beyond a side's end, scored against the adjacent
// side's line, would pull the fit sideways into a false minimum.
struct NearestSide {
  Eigen::Vector2d n;
  double h = 0;
  double distance_m = 0;  // to the outline
};

// With `corners` off, a point off a corner is scored against the line of
// the side it is nearer to (for the covariance: a point sitting on a corner
// says nothing reliable about the direction from the corner).
NearestSide FindNearestSide(double half_x, double half_y, const Eigen::Vector2d& q,
                            bool corners = true) {
  const double sx = q.x() >= 0 ? 1.0 : -1.0, sy = q.y() >= 0 ? 1.0 : -1.0;
  const double over_x = std::abs(q.x()) - half_x, over_y = std::abs(q.y()) - half_y;
  if (corners && over_x > 0 && over_y > 0) {
    const Eigen::Vector2d corner(sx * half_x, sy * half_y);
    const double d = std::hypot(over_x, over_y);
    const Eigen::Vector2d n = (q - corner) / d;
    return {n, n.dot(corner), d};
  }
  // Beside a side, inside (the shallower side), or off a corner without
  // `corners` (the side whose line is farther out, the one the point extends).
  const bool x_side = over_x >= over_y;
  if (x_side) return {Eigen::Vector2d(sx, 0.0), half_x, std::abs(over_x)};
  return {Eigen::Vector2d(0.0, sy), half_y, std::abs(over_y)};
}

// Residual rows at a pose; theta's Jacobian column scaled by 1 / scale_m so
// all three directions count in "points' worth" of information.
struct Rows {
  std::vector<Eigen::Vector3d> J;
  std::vector<double> r;
};

Rows Associate(std::span<const Eigen::Vector2d> points_world, const RectangleHull& hull,
               const SE2& T_world_body, double max_dist_m, double scale_m, bool corners) {
  Rows rows;
  const Eigen::Matrix2d Rt = T_world_body.R().transpose();
  Eigen::Matrix2d S;
  S << 0, -1, 1, 0;
  const double half_x = hull.length_m / 2, half_y = hull.width_m / 2;
  for (const Eigen::Vector2d& p : points_world) {
    const Eigen::Vector2d p_body = Rt * (p - T_world_body.t);
    const Eigen::Vector2d q = p_body - hull.center_body_m;
    const NearestSide side = FindNearestSide(half_x, half_y, q, corners);
    if (side.distance_m > max_dist_m) continue;
    // r = n^T (R^T (p - t) - c) - h; dr/dt = -(R n)^T; dr/dtheta = -n^T S R^T (p - t).
    const Eigen::Vector2d n_world = T_world_body.R() * side.n;
    rows.J.emplace_back(-n_world.x(), -n_world.y(), -side.n.dot(S * p_body) / scale_m);
    rows.r.push_back(side.n.dot(q) - side.h);
  }
  return rows;
}

}  // namespace

double DistanceToOutline(const RectangleHull& hull, const Eigen::Vector2d& p_body) {
  return FindNearestSide(hull.length_m / 2, hull.width_m / 2, p_body - hull.center_body_m)
      .distance_m;
}

HullFit FitHull(std::span<const Eigen::Vector2d> points_world, const RectangleHull& hull,
                const SE2& T_world_body_initial, const HullIcpOptions& options) {
  const double scale_m = std::max(std::hypot(hull.length_m, hull.width_m) / 2, 1e-3);
  HullFit fit;
  SE2 T = T_world_body_initial;
  T.theta = WrapAngle(T.theta);

  for (fit.iterations = 1; fit.iterations <= options.max_iterations; ++fit.iterations) {
    const Rows rows = Associate(points_world, hull, T, options.max_corr_dist_m, scale_m, true);
    fit.correspondences = rows.r.size();
    if (rows.r.size() < 4) break;
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < rows.r.size(); ++i) {
      const double a = std::abs(rows.r[i]);
      const double w = a <= options.huber_k_m ? 1.0 : options.huber_k_m / a;
      H += w * rows.J[i] * rows.J[i].transpose();
      g += w * rows.J[i] * rows.r[i];
    }
    // A lone visible side leaves its slide with no information (g has no
    // component there either); the tiny damping keeps that direction put
    // while corner rows, when there are any, still move it.
    const Eigen::Vector3d step = -(H + 1e-6 * Eigen::Matrix3d::Identity()).ldlt().solve(g);
    const double step_theta = step.z() / scale_m;
    T.t += step.head<2>();
    T.theta = WrapAngle(T.theta + step_theta);
    if (step.head<2>().norm() < options.translation_eps_m &&
        std::abs(step_theta) < options.rotation_eps_rad) {
      fit.converged = true;
      break;
    }
  }
  fit.iterations = std::min(fit.iterations, options.max_iterations);
  fit.T_world_body = T;

  // Statistics over the inliers at the final pose, unweighted (the Huber
  // weights are ~1 on them).
  const Rows inliers = Associate(points_world, hull, T, options.inlier_m, scale_m, false);
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  double sum_r2 = 0;
  size_t n = 0;
  for (size_t i = 0; i < inliers.r.size(); ++i) {
    if (std::abs(inliers.r[i]) > options.inlier_m) continue;
    H += inliers.J[i] * inliers.J[i].transpose();
    sum_r2 += inliers.r[i] * inliers.r[i];
    ++n;
  }
  fit.points_used = n;
  if (n < 4) {
    fit.converged = false;
    return fit;
  }
  fit.rmse_m = std::sqrt(sum_r2 / static_cast<double>(n));
  const double sigma2 = std::max(sum_r2 / static_cast<double>(n - 3),
                                 options.sigma_floor_m * options.sigma_floor_m);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(H);
  Eigen::Matrix3d cov_scaled = Eigen::Matrix3d::Zero();
  for (int k = 0; k < 3; ++k) {
    const double lambda = eig.eigenvalues()(k);
    const Eigen::Vector3d v = eig.eigenvectors().col(k);
    double variance = 0;
    if (lambda < options.min_direction_information) {
      fit.degenerate = true;
      variance = options.degenerate_std_m * options.degenerate_std_m;
    } else {
      variance = sigma2 / lambda;
    }
    cov_scaled += variance * v * v.transpose();
  }
  const Eigen::Vector3d unscale(1.0, 1.0, 1.0 / scale_m);
  fit.covariance = unscale.asDiagonal() * cov_scaled * unscale.asDiagonal();
  fit.covariance = 0.5 * (fit.covariance + fit.covariance.transpose()).eval();
  return fit;
}

}  // namespace gtbench::fusion
