#include "services/registration/smallest_eigenvector.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace gtbench::registration {
namespace {

Eigen::Matrix3d WithSpectrum(const Eigen::Vector3d& eigenvalues, std::mt19937* rng) {
  std::normal_distribution<double> g(0, 1);
  const Eigen::Matrix3d q =
      Eigen::Quaterniond(g(*rng), g(*rng), g(*rng), g(*rng)).normalized().toRotationMatrix();
  return q * eigenvalues.asDiagonal() * q.transpose();
}

// The smallest eigenvalue's direction, as Eigen's solver gives it, wherever
// that direction is well defined: spectra from a disc to a ball, at scales
// from 1e-12 to 1e12 (coordinates in metres or micrometres).
TEST(SmallestEigenvectorTest, MatchesEigenOnWellSeparatedSpectra) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (double scale : {1e-12, 1e-3, 1.0, 1e4, 1e12}) {
    for (int n = 0; n < 2000; ++n) {
      // The smallest at least 1e-3 (relative) below the middle one.
      const double mid = 0.01 + u(rng), top = mid + u(rng), low = mid * (0.999 * u(rng));
      const Eigen::Matrix3d c = scale * WithSpectrum(Eigen::Vector3d(low, mid, top), &rng);
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(c);
      const Eigen::Vector3d v = SmallestEigenvector(c);
      ASSERT_NEAR(v.norm(), 1.0, 1e-12);
      ASSERT_GT(std::abs(v.dot(eig.eigenvectors().col(0))), 1 - 1e-9)
          << "scale " << scale << " spectrum " << low << " " << mid << " " << top;
    }
  }
}

// Where the two smallest are equal (a line, a ball, a point) any unit
// vector of that eigenspace is right: the answer is a unit vector that C
// maps to lambda_min times itself.
TEST(SmallestEigenvectorTest, DegenerateSpectraGiveAUnitVectorOfTheEigenspace) {
  std::mt19937 rng(5);
  const Eigen::Vector3d spectra[] = {{0, 0, 1}, {1, 1, 1}, {0, 0, 0}, {2, 2, 5},
                                     {1e-9, 1e-9, 1}, {0, 1, 1}, {1e-20, 1, 2}};
  for (const Eigen::Vector3d& spectrum : spectra) {
    for (int n = 0; n < 50; ++n) {
      const Eigen::Matrix3d c = WithSpectrum(spectrum, &rng);
      const Eigen::Vector3d v = SmallestEigenvector(c);
      ASSERT_NEAR(v.norm(), 1.0, 1e-9) << spectrum.transpose();
      EXPECT_LT((c * v - spectrum.minCoeff() * v).norm(), 1e-7 * (1 + spectrum.maxCoeff()))
          << spectrum.transpose();
    }
  }
  // Rounding can leave a covariance's smallest eigenvalue a hair below 0.
  const Eigen::Matrix3d c = WithSpectrum(Eigen::Vector3d(-1e-17, 0.5, 1), &rng);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(c);
  EXPECT_GT(std::abs(SmallestEigenvector(c).dot(eig.eigenvectors().col(0))), 1 - 1e-9);
}

// A matrix no covariance can be (non-finite entries) still returns, the
// caller having rejected such points before; no crash, no hang.
TEST(SmallestEigenvectorTest, NonFiniteInputReturns) {
  Eigen::Matrix3d c = Eigen::Matrix3d::Identity();
  c(0, 1) = c(1, 0) = std::numeric_limits<double>::quiet_NaN();
  (void)SmallestEigenvector(c);
  c(0, 1) = c(1, 0) = std::numeric_limits<double>::infinity();
  (void)SmallestEigenvector(c);
}

}  // namespace
}  // namespace gtbench::registration
