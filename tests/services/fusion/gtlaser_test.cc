#include "services/fusion/gtlaser.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <random>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "common/geometry/angles.h"
#include "tests/services/fusion/gtlaser_sim.h"

namespace gtbench::fusion {
namespace {

using namespace gtlaser_sim;  // NOLINT: the simulated arena of every test here

TEST(GtLaserTest, TracksRobotThroughStillStartPersonAndOcclusion) {
  SimRun run = Simulate();
  GtLaserOptions options;
  options.hull = run.arena.hull;
  const auto start = std::chrono::steady_clock::now();
  auto track = TrackGtLaser(run.frames, run.arena.T_world_lasers, run.truth[0], options);
  const double track_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(track.ok()) << track.status();
  ASSERT_EQ(track->outcomes.size(), run.truth.size());

  double sum_pos = 0, sum_head = 0, sum_d2 = 0, max_pos = 0, max_pos_person = 0;
  size_t n = 0;
  for (size_t k = 0; k < run.truth.size(); ++k) {
    const GtLaserOutcome& o = track->outcomes[k];
    if (Occluded(k)) {
      // Only the person is left near the robot in 195: it must not be fitted.
      EXPECT_EQ(o.failure, k == kOccluded[0] ? GtLaserFailure::kNotConverged
                                             : GtLaserFailure::kTooFewPoints)
          << k << ": " << o.reason;
      EXPECT_FALSE(o.T_world_body.has_value());
      EXPECT_FALSE(o.reason.empty());
      continue;
    }
    ASSERT_TRUE(o.T_world_body.has_value()) << "frame " << k << ": " << o.reason;
    const Eigen::Vector3d e(o.T_world_body->t.x() - run.truth[k].t.x(),
                            o.T_world_body->t.y() - run.truth[k].t.y(),
                            WrapAngle(o.T_world_body->theta - run.truth[k].theta));
    const double pos = e.head<2>().norm();
    sum_pos += pos;
    sum_head += std::abs(e.z());
    sum_d2 += e.dot(o.covariance.inverse() * e);
    max_pos = std::max(max_pos, pos);
    if (Person(k)) max_pos_person = std::max(max_pos_person, pos);
    if (k < 80) {
      EXPECT_GT(o.fit.points_used, 40u) << "still robot learned as background? " << k;
    }
    ++n;
  }
  const double mean_pos = sum_pos / n, mean_head = sum_head / n, mean_d2 = sum_d2 / n;
  std::printf("GTlaser sim: %zu poses, mean pos %.2f mm (max %.2f, near person %.2f), "
              "mean heading %.3f deg, mean d2 %.2f, tracked in %.3f s\n",
              n, 1e3 * mean_pos, 1e3 * max_pos, 1e3 * max_pos_person, mean_head / kDeg, mean_d2,
              track_s);
  EXPECT_EQ(n, run.truth.size() - 3);
  EXPECT_EQ(track->poses, n);
  EXPECT_LT(mean_pos, 0.010);
  EXPECT_LT(mean_head, 0.5 * kDeg);
  EXPECT_LT(max_pos, 0.03);
  EXPECT_LT(max_pos_person, 0.02);
  EXPECT_GT(mean_d2, 1.0);
  EXPECT_LT(mean_d2, 6.0);
  // Tracking resumed right after the occlusion, from the last good pose.
  EXPECT_TRUE(track->outcomes[kOccluded[0] + 1].T_world_body.has_value());
  EXPECT_TRUE(track->outcomes[kOccluded[2] + 1].T_world_body.has_value());

  const std::vector<Pose3Row> rows = ToPose3Rows(track->outcomes);
  ASSERT_EQ(rows.size(), n);
  // Row 195 is frame 196: the failed frame is skipped.
  EXPECT_EQ(rows[kOccluded[0]].stamp_ns, static_cast<int64_t>(kOccluded[0] + 1) * 100'000'000);
  EXPECT_EQ(rows[0].covariance, track->outcomes[0].covariance);
}

TEST(GtLaserTest, RefusesAJumpAndStaysAtTheLastGoodPose) {
  // Frames 0-4 at A, then the robot is 0.12 m away, which ICP follows but a
  // 5 cm jump limit refuses: each later fit is measured from A, the last
  // good pose, and refused again.
  Arena arena;
  const SE2 A{{4.0, 3.0}, 0.2}, B{{4.12, 3.0}, 0.2};
  std::vector<GtLaserFrame> frames;
  for (int k = 0; k < 10; ++k) {
    GtLaserFrame f{k, {}};
    for (size_t l = 0; l < 4; ++l) f.scans.push_back(arena.Scan(l, k < 5 ? A : B, std::nullopt));
    frames.push_back(std::move(f));
  }
  GtLaserOptions options;
  options.hull = arena.hull;
  options.max_jump_m = 0.05;
  auto track = TrackGtLaser(frames, arena.T_world_lasers, A, options);
  ASSERT_TRUE(track.ok()) << track.status();
  EXPECT_EQ(track->poses, 5u);
  for (int k = 5; k < 10; ++k) {
    const GtLaserOutcome& o = track->outcomes[k];
    EXPECT_EQ(o.failure, GtLaserFailure::kJump) << k << ": " << o.reason;
    EXPECT_NEAR(o.fit.T_world_body.t.x(), 4.12, 0.01);
    EXPECT_NE(o.reason.find("from the last good one"), std::string::npos);
  }
  EXPECT_EQ(GtLaserFailureName(track->outcomes[9].failure), "jump");
}

// A body-frame rectangle's visible points from one laser, noise-free.
std::vector<Eigen::Vector2d> SeenPoints(const SE2& T_world_body, const RectangleHull& hull,
                                        const SE2& T_world_laser) {
  std::vector<Segment> segs;
  AddBox(&segs, T_world_body, hull.center_body_m, hull.length_m, hull.width_m);
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 720; ++i) {
    const double a = T_world_laser.theta + i * 0.5 * kDeg;
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    const double r = Cast(T_world_laser.t, d, segs, {});
    if (std::isfinite(r)) points.push_back(T_world_laser.t + r * d);
  }
  return points;
}

TEST(GtLaserHullIcpTest, NoiseFreeTwoSidesConvergeExactlyWithFlooredCovariance) {
  const RectangleHull hull{0.6, 0.4, Eigen::Vector2d(0.1, -0.05)};
  const SE2 truth{{2.0, 1.0}, 0.3};
  const auto points = SeenPoints(truth, hull, SE2{{0.0, -1.0}, 0.0});
  const HullFit fit = FitHull(points, hull, SE2{{2.08, 0.95}, 0.4}, HullIcpOptions{});
  ASSERT_TRUE(fit.converged);
  EXPECT_FALSE(fit.degenerate);
  EXPECT_NEAR(fit.T_world_body.t.x(), 2.0, 1e-7);
  EXPECT_NEAR(fit.T_world_body.t.y(), 1.0, 1e-7);
  EXPECT_NEAR(fit.T_world_body.theta, 0.3, 1e-7);
  EXPECT_LT(fit.rmse_m, 1e-7);
  EXPECT_EQ(fit.points_used, points.size());
  // sigma is the 2 mm floor: every variance is positive, none huge.
  EXPECT_GT(fit.covariance.determinant(), 0.0);
  EXPECT_LT(fit.covariance(0, 0), 1e-4);
}

TEST(GtLaserHullIcpTest, OneVisibleSideReportsLargeVarianceAlongIt) {
  // Laser on the long side's normal through its middle: only y = -0.2 is seen.
  const RectangleHull hull{0.6, 0.4, Eigen::Vector2d::Zero()};
  const SE2 truth{{0.0, 0.0}, 0.0};
  const auto points = SeenPoints(truth, hull, SE2{{0.0, -3.0}, 0.0});
  double reach_m = 0;
  for (const auto& p : points) {
    ASSERT_NEAR(p.y(), -0.2, 1e-9);
    reach_m = std::max(reach_m, std::abs(p.x()));
  }
  const HullFit fit = FitHull(points, hull, SE2{{0.05, 0.02}, 0.01}, HullIcpOptions{});
  ASSERT_TRUE(fit.converged);
  EXPECT_TRUE(fit.degenerate);
  EXPECT_NEAR(fit.T_world_body.t.y(), 0.0, 1e-7);
  EXPECT_NEAR(fit.T_world_body.theta, 0.0, 1e-7);
  // Along the side only the ends of the seen points say anything: the fit
  // moves from 0.05 just far enough to put them all on the side.
  EXPECT_LE(std::abs(fit.T_world_body.t.x()), 0.3 - reach_m + 1e-9);
  EXPECT_GT(std::abs(fit.T_world_body.t.x()), 0.3 - reach_m - 1e-3);
  // degenerate_std_m^2 = 1, give or take the end point the fit left on the
  // corner (one point's worth along x, which tilts the weak direction).
  EXPECT_GT(fit.covariance(0, 0), 0.9);
  EXPECT_LE(fit.covariance(0, 0), 1.0 + 1e-9);
  EXPECT_LT(fit.covariance(1, 1), 1e-5);
  EXPECT_GT(fit.covariance(0, 0), 1e4 * fit.covariance(1, 1));
}

TEST(GtLaserScanTest, ScanToWorldDropsInvalidReturns) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const PlanarScan scan{0.0, kPi / 4, 0.1, 30.0, {1.0f, nan, 2.0f, inf, 0.01f, 50.0f}};
  auto points = ScanToWorld(scan, SE2{{1.0, 2.0}, kPi / 2});
  ASSERT_TRUE(points.ok()) << points.status();
  ASSERT_EQ(points->size(), 2u);
  EXPECT_NEAR(((*points)[0] - Eigen::Vector2d(1.0, 3.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(((*points)[1] - Eigen::Vector2d(-1.0, 2.0)).norm(), 0.0, 1e-12);
  auto empty = ScanToWorld(PlanarScan{0.0, 0.01, 0.1, 30.0, {}}, SE2{});
  ASSERT_TRUE(empty.ok());
  EXPECT_TRUE(empty->empty());
}

TEST(GtLaserScanTest, RejectsHostileScans) {
  const auto message = [](const PlanarScan& s) {
    return std::string(ScanToWorld(s, SE2{}).status().message());
  };
  EXPECT_NE(message({0.0, 0.0, 0.1, 30.0, {1.0f}}).find("angle_increment_rad is zero"),
            std::string::npos);
  EXPECT_NE(message({0.0, std::nan(""), 0.1, 30.0, {1.0f}}).find("finite"), std::string::npos);
  EXPECT_NE(message({0.0, 0.01, 5.0, 1.0, {1.0f}}).find("range limits"), std::string::npos);
  EXPECT_NE(message({0.0, 1e-6, 0.1, 30.0, std::vector<float>(kMaxBeamsPerScan + 1, 1.0f)})
                .find("exceed the limit"),
            std::string::npos);
  EXPECT_NE(message({0.0, 0.01, 0.1, 30.0, std::vector<float>(1000, 1.0f)}).find("one turn"),
            std::string::npos);
}

TEST(GtLaserScanTest, TrackerRejectsInconsistentFramesAndSurvivesEmptyScans) {
  const std::vector<SE2> lasers = {SE2{}};
  const PlanarScan a{0.0, 0.01, 0.1, 30.0, std::vector<float>(10, 5.0f)};
  PlanarScan b = a;
  b.ranges_m.resize(11, 5.0f);
  std::vector<GtLaserFrame> frames = {{0, {a}}, {1, {b}}};
  auto layout = TrackGtLaser(frames, lasers, SE2{});
  EXPECT_NE(layout.status().message().find("frame 1 laser 0: beam layout"), std::string::npos)
      << layout.status();
  frames = {{5, {a}}, {5, {a}}};
  EXPECT_NE(TrackGtLaser(frames, lasers, SE2{}).status().message().find("does not follow"),
            std::string::npos);
  frames = {{0, {a, a}}};
  EXPECT_NE(TrackGtLaser(frames, lasers, SE2{}).status().message().find("2 scans for 1 lasers"),
            std::string::npos);
  PlanarScan zero = a;
  zero.angle_increment_rad = 0;
  frames = {{0, {a}}, {1, {zero}}};
  EXPECT_NE(TrackGtLaser(frames, lasers, SE2{}).status().message().find("frame 1 laser 0"),
            std::string::npos);

  const PlanarScan empty{0.0, 0.01, 0.1, 30.0, {}};
  frames = {{0, {empty}}, {1, {empty}}};
  auto track = TrackGtLaser(frames, lasers, SE2{});
  ASSERT_TRUE(track.ok()) << track.status();
  ASSERT_EQ(track->outcomes.size(), 2u);
  EXPECT_EQ(track->outcomes[1].failure, GtLaserFailure::kTooFewPoints);
  EXPECT_TRUE(ToPose3Rows(track->outcomes).empty());
  EXPECT_TRUE(TrackGtLaser({}, lasers, SE2{})->outcomes.empty());
}

TEST(GtLaserBackgroundTest, RobotStandingStillForMostOfTheRunStaysForeground) {
  // Beam 0: the robot at 2 m in 6 of 10 frames, the wall at 5 m otherwise.
  // The 0.9 quantile is rank floor(0.9 * 9) = 8 of the sorted ranges: 5 m.
  // Beam 1: no return in 9 of 10 frames -> +inf.
  std::vector<GtLaserFrame> frames;
  for (int k = 0; k < 10; ++k) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const std::vector<float> ranges = {k < 6 ? 2.0f : 5.0f, k == 3 ? 7.0f : nan};
    frames.push_back({k, {PlanarScan{0.0, 0.01, 0.1, 30.0, ranges}}});
  }
  auto model = BuildBackgroundModel(frames, 1, BackgroundOptions{});
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_EQ(model->range_m[0][0], 5.0f);
  EXPECT_TRUE(std::isinf(model->range_m[0][1]));
  const PlanarScan& scan = frames[0].scans[0];
  EXPECT_TRUE(model->IsForeground(0, 0, scan, 2.0f));
  EXPECT_FALSE(model->IsForeground(0, 0, scan, 4.97f));  // within the 6 cm margin
  EXPECT_TRUE(model->IsForeground(0, 1, scan, 7.0f));
  EXPECT_FALSE(model->IsForeground(0, 0, scan, std::numeric_limits<float>::quiet_NaN()));
  BackgroundOptions bad;
  bad.quantile = 1.5;
  EXPECT_FALSE(BuildBackgroundModel(frames, 1, bad).ok());
}

}  // namespace
}  // namespace gtbench::fusion
