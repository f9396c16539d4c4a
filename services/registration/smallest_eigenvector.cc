#include "services/registration/smallest_eigenvector.h"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace gtbench::registration {
namespace {

Eigen::Vector3d ByEigen(const Eigen::Matrix3d& c) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(c);
  return eig.eigenvectors().col(0);
}

}  // namespace

Eigen::Vector3d SmallestEigenvector(const Eigen::Matrix3d& c) {
  const double scale = c.cwiseAbs().maxCoeff();
  if (!(scale > 0) || !std::isfinite(scale)) return ByEigen(c);
  // Scaled so the largest entry is 1: the tolerances below are absolute.
  const double s = 1.0 / scale;
  const double a = c(0, 0) * s, b = c(1, 1) * s, f = c(2, 2) * s;
  const double d = c(0, 1) * s, e = c(0, 2) * s, g = c(1, 2) * s;
  // det(A - l I) = -l^3 + trace l^2 - minors l + det.
  const double trace = a + b + f;
  const double minors = a * b + a * f + b * f - d * d - e * e - g * g;
  const double det = a * (b * f - g * g) - d * (d * f - g * e) + e * (d * g - b * e);
  // From 0, left of the smallest root for a covariance (positive
  // semi-definite) and left of the cubic's inflection at trace / 3, Newton
  // climbs to the smallest root without overshooting; a root a rounding
  // below 0 is overshot once, then reached the same way.
  double l = 0;
  bool converged = false;
  for (int it = 0; it < 24 && !converged; ++it) {
    const double p = ((trace - l) * l - minors) * l + det;
    const double dp = (2 * trace - 3 * l) * l - minors;
    if (!(dp < 0)) break;
    const double step = p / dp;
    l -= step;
    converged = !(std::abs(step) > 1e-15);
  }
  if (converged) {
    // Each row of A - l I is orthogonal to the eigenvector; the longest
    // cross product of two is the best-conditioned estimate of it. Its
    // length is about the product of the other two eigenvalues' gaps to l.
    const Eigen::Vector3d r0(a - l, d, e), r1(d, b - l, g), r2(e, g, f - l);
    const Eigen::Vector3d c01 = r0.cross(r1), c02 = r0.cross(r2), c12 = r1.cross(r2);
    const double n01 = c01.squaredNorm(), n02 = c02.squaredNorm(), n12 = c12.squaredNorm();
    constexpr double kMinSquaredNorm = 1e-12;
    if (n01 >= n02 && n01 >= n12 && n01 > kMinSquaredNorm) return c01 / std::sqrt(n01);
    if (n02 >= n12 && n02 > kMinSquaredNorm) return c02 / std::sqrt(n02);
    if (n12 > kMinSquaredNorm) return c12 / std::sqrt(n12);
  }
  return ByEigen(c);
}

}  // namespace gtbench::registration
