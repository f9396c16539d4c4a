// T_tracked_scanner from repeated scans of a simulated calibration room:
// the room (walls, floor, ceiling, a pillar, a table, a cabinet) sampled on
// a 7 cm grid, scanned from six tracked poses (turned and tilted) with a
// known scanner offset, each scan a different random subset with 2 mm noise,
// the tracker's poses with 0.5 mm / 0.01 deg noise. The expected transform
// is the one the simulation used, not anything the code computes.
#include "services/fusion/scan_calibration.h"

#include <cmath>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "common/geometry/so3.h"

namespace gtbench::fusion {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Points on the faces of an axis-aligned box [lo, hi], `step` apart.
void AddBoxSurface(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double step,
                   std::vector<Eigen::Vector3d>* out) {
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (double side : {lo[axis], hi[axis]}) {
      for (double a = lo[u]; a <= hi[u] + 1e-9; a += step) {
        for (double b = lo[v]; b <= hi[v] + 1e-9; b += step) {
          Eigen::Vector3d p;
          p[axis] = side;
          p[u] = a;
          p[v] = b;
          out->push_back(p);
        }
      }
    }
  }
}

std::vector<Eigen::Vector3d> Room() {
  std::vector<Eigen::Vector3d> room;
  AddBoxSurface({0, 0, 0}, {6, 4, 3}, 0.07, &room);              // walls, floor, ceiling
  AddBoxSurface({1.0, 2.6, 0}, {1.4, 3.0, 3}, 0.07, &room);      // pillar
  AddBoxSurface({3.5, 0.6, 0.7}, {4.7, 1.4, 0.75}, 0.07, &room);  // table top
  AddBoxSurface({5.3, 2.5, 0}, {6.0, 3.8, 1.8}, 0.07, &room);     // cabinet
  return room;
}

SE3 Pose(double x, double y, double z, double yaw, double tilt_x, double tilt_y) {
  SE3 T;
  T.R = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(tilt_x, Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(tilt_y, Eigen::Vector3d::UnitY()))
            .toRotationMatrix();
  T.t = {x, y, z};
  return T;
}

struct Session {
  std::vector<PointCloud> scans;
  std::vector<SE3> tracked;
};

Session Scan(const SE3& X, const std::vector<SE3>& truth) {
  const std::vector<Eigen::Vector3d> room = Room();
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0, 1);
  std::uniform_real_distribution<double> keep(0, 1);
  Session s;
  for (const SE3& T : truth) {
    const SE3 T_scanner_world = (T * X).Inverse();
    PointCloud scan;
    for (const Eigen::Vector3d& p : room) {
      if (keep(rng) > 0.7) continue;
      const Eigen::Vector3d n(noise(rng), noise(rng), noise(rng));
      scan.points.push_back(T_scanner_world * (p + 0.002 * n));
    }
    s.scans.push_back(std::move(scan));
    SE3 measured = T;
    measured.t += 0.0005 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    measured.R = measured.R * ExpSO3(0.01 * kDeg * Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    s.tracked.push_back(measured);
  }
  return s;
}

ScanCalibrationOptions Options() {
  ScanCalibrationOptions options;
  options.icp.method = registration::RegistrationMethod::kPointToPlane;
  options.icp.max_corr_dist_m = {0.3, 0.1};
  options.icp.rotation_eps_rad = 1e-4 * kDeg;
  options.icp.translation_eps_m = 1e-6;
  options.icp.threads = 2;
  return options;
}

TEST(ScanCalibrationTest, RecoversTheScannerOffsetFromRepeatedScansOfARoom) {
  SE3 X;
  X.R = ExpSO3(8 * kDeg * Eigen::Vector3d(0.3, 0.2, 1).normalized());
  X.t = {0.12, -0.05, 0.35};
  const std::vector<SE3> truth = {
      Pose(2.5, 1.8, 1.0, 0, 0, 0),          Pose(2.8, 2.0, 1.1, 40 * kDeg, 10 * kDeg, 0),
      Pose(3.0, 1.6, 0.9, -35 * kDeg, 0, -8 * kDeg), Pose(2.6, 2.2, 1.0, 80 * kDeg, 5 * kDeg, 5 * kDeg),
      Pose(3.2, 1.9, 1.2, -70 * kDeg, -6 * kDeg, 12 * kDeg), Pose(2.9, 1.7, 1.0, 15 * kDeg, -10 * kDeg, 0)};
  const Session session = Scan(X, truth);
  // A hand measurement: 2 cm and 1.5 deg off.
  SE3 guess = X;
  guess.t += Eigen::Vector3d(0.02, -0.01, 0.015);
  guess.R = guess.R * ExpSO3(1.5 * kDeg * Eigen::Vector3d(1, -1, 0.5).normalized());

  auto result = CalibrateScannerFrame(session.scans, session.tracked, guess, Options());
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->pairs, 15u);
  EXPECT_GE(result->pairs_used, 13u);  // a pair may stop short of the fitness bar
  const double rotation_error = LogSO3(X.R.transpose() * result->T_tracked_scanner.R).norm();
  const double translation_error = (result->T_tracked_scanner.t - X.t).norm();
  std::printf("scan calibration: %.4f deg, %.2f mm off (guess %.2f deg, %.1f mm); residual "
              "rms %.4f deg, %.2f mm\n",
              rotation_error / kDeg, 1e3 * translation_error,
              LogSO3(X.R.transpose() * guess.R).norm() / kDeg, 1e3 * (guess.t - X.t).norm(),
              result->rotation_rms_rad / kDeg, 1e3 * result->translation_rms_m);
  EXPECT_LT(rotation_error, 0.05 * kDeg);
  EXPECT_LT(translation_error, 0.003);
}

TEST(ScanCalibrationTest, ScansThatOnlyTranslateLeaveTheRotationUndetermined) {
  SE3 X;
  X.t = {0.1, 0, 0.3};
  const std::vector<SE3> truth = {Pose(2.5, 1.8, 1.0, 0, 0, 0), Pose(3.0, 1.8, 1.0, 0, 0, 0),
                                  Pose(2.5, 2.3, 1.1, 0, 0, 0)};
  const Session session = Scan(X, truth);
  auto result = CalibrateScannerFrame(session.scans, session.tracked, X, Options());
  EXPECT_EQ(result.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(result.status().message().find("rotating"), std::string::npos) << result.status();
}

TEST(ScanCalibrationTest, RefusesMismatchedAndNonFiniteInput) {
  std::vector<PointCloud> scans(2);
  std::vector<SE3> tracked(3);
  EXPECT_EQ(CalibrateScannerFrame(scans, tracked, SE3{}).status().code(),
            absl::StatusCode::kInvalidArgument);
  tracked.resize(2);
  tracked[1].t.x() = std::nan("");
  EXPECT_EQ(CalibrateScannerFrame(scans, tracked, SE3{}).status().code(),
            absl::StatusCode::kInvalidArgument);
  tracked[1].t.x() = 0;
  // Empty clouds: the registration's own refusal, naming the pair.
  auto empty = CalibrateScannerFrame(scans, tracked, SE3{});
  EXPECT_FALSE(empty.ok());
  EXPECT_NE(empty.status().message().find("scans 1 onto 0"), std::string::npos) << empty.status();
}

}  // namespace
}  // namespace gtbench::fusion
