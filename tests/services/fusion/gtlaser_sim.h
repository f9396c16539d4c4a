// A simulated GTlaser arena for tests: four corner lasers ray-cast against
// walls, a pillar, a static box, a passing person and a rectangular robot
// driving a path with a still start, turns and occlusions.
#pragma once

#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "common/geometry/angles.h"
#include "common/geometry/se2.h"
#include "services/fusion/gtlaser.h"

namespace gtbench::fusion::gtlaser_sim {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kDeg = kPi / 180.0;

// Ray casting against segments and circles, written from the line/circle
// equations (o + s d = a + u (b - a); |o + s d - c| = r), not from the code
// under test.
struct Segment {
  Eigen::Vector2d a, b;
};
struct Circle {
  Eigen::Vector2d c;
  double r = 0;
};

inline double Cast(const Eigen::Vector2d& o, const Eigen::Vector2d& d, const std::vector<Segment>& segs,
            const std::vector<Circle>& circles) {
  double best = std::numeric_limits<double>::infinity();
  for (const Segment& s : segs) {
    const Eigen::Vector2d e = s.b - s.a;
    const double den = d.x() * (-e.y()) - d.y() * (-e.x());
    if (std::abs(den) < 1e-12) continue;
    const Eigen::Vector2d w = s.a - o;
    const double t = (w.x() * (-e.y()) - w.y() * (-e.x())) / den;
    const double u = (d.x() * w.y() - d.y() * w.x()) / den;
    if (t > 1e-9 && u >= 0 && u <= 1) best = std::min(best, t);
  }
  for (const Circle& c : circles) {
    const Eigen::Vector2d w = o - c.c;
    const double b = w.dot(d), disc = b * b - (w.squaredNorm() - c.r * c.r);
    if (disc < 0) continue;
    const double t = -b - std::sqrt(disc);
    if (t > 1e-9) best = std::min(best, t);
  }
  return best;
}

inline void AddBox(std::vector<Segment>* segs, const SE2& T, const Eigen::Vector2d& center, double lx,
            double ly) {
  const Eigen::Vector2d k[4] = {{lx / 2, ly / 2}, {-lx / 2, ly / 2}, {-lx / 2, -ly / 2},
                                {lx / 2, -ly / 2}};
  for (int i = 0; i < 4; ++i) segs->push_back({T * (center + k[i]), T * (center + k[(i + 1) % 4])});
}

// 10 x 8 m arena, a pillar and a static box, four corner lasers of 270 deg
// at 0.25 deg, 1 cm range noise, a few NaN/inf returns per scan.
struct Arena {
  std::vector<SE2> T_world_lasers = {SE2{{0.2, 0.2}, 45 * kDeg}, SE2{{9.8, 0.2}, 135 * kDeg},
                                     SE2{{9.8, 7.8}, -135 * kDeg}, SE2{{0.2, 7.8}, -45 * kDeg}};
  RectangleHull hull{0.6, 0.4, Eigen::Vector2d(0.1, 0.0)};
  double noise_m = 0.01;
  std::mt19937 rng{7};

  PlanarScan Scan(size_t l, const std::optional<SE2>& robot,
                  const std::optional<Eigen::Vector2d>& person) {
    std::vector<Segment> segs;
    AddBox(&segs, SE2{}, {5.0, 4.0}, 10.0, 8.0);
    AddBox(&segs, SE2{}, {2.3, 5.8}, 0.6, 0.6);
    if (robot) AddBox(&segs, *robot, hull.center_body_m, hull.length_m, hull.width_m);
    std::vector<Circle> circles = {{{8.5, 6.5}, 0.2}};
    if (person) circles.push_back({*person, 0.15});
    PlanarScan scan{-135 * kDeg, 0.25 * kDeg, 0.05, 30.0, {}};
    std::normal_distribution<double> noise(0.0, noise_m);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const SE2& T = T_world_lasers[l];
    for (int i = 0; i < 1081; ++i) {
      const double a = T.theta + scan.angle_min_rad + i * scan.angle_increment_rad;
      double r = Cast(T.t, {std::cos(a), std::sin(a)}, segs, circles) + noise(rng);
      const double x = u(rng);
      if (x < 0.005) r = std::numeric_limits<double>::quiet_NaN();
      if (x > 0.998) r = std::numeric_limits<double>::infinity();
      scan.ranges_m.push_back(static_cast<float>(r));
    }
    return scan;
  }
};

// Body pose at 10 Hz: 8 s standing still, then straights and turns.
inline std::vector<SE2> RobotPath() {
  struct Leg {
    double seconds, v, omega;
  };
  const Leg legs[] = {{8, 0, 0},   {6, 0.4, 0}, {4, 0.3, 0.4},
                      {6, 0.4, 0}, {4, 0.3, 0.5}, {5, 0.4, 0}};
  std::vector<SE2> path = {SE2{{3.0, 2.5}, 0.0}};
  for (const Leg& leg : legs) {
    for (int k = 0; k < static_cast<int>(leg.seconds * 10); ++k) {
      SE2 T = path.back();
      const double th = T.theta + 0.05 * leg.omega;  // midpoint heading over 0.1 s
      T.t += 0.1 * leg.v * Eigen::Vector2d(std::cos(th), std::sin(th));
      T.theta = WrapAngle(T.theta + 0.1 * leg.omega);
      path.push_back(T);
    }
  }
  return path;
}

// The person walks down x = 6.85 from y = 6.5 at 1 m/s between 17 s and
// 22 s, passing ~0.3 m from the robot's side as it drives up x ~ 6.1.
inline std::optional<Eigen::Vector2d> Person(size_t k) {
  const double t = 0.1 * static_cast<double>(k);
  if (t < 17 || t > 22) return std::nullopt;
  return Eigen::Vector2d(6.85, 6.5 - (t - 17));
}

// The robot vanishes (a dropout, or something in front of every laser) in
// frame 195, with the person 0.4 m away, and in frames 280 and 281.
inline constexpr size_t kOccluded[] = {195, 280, 281};
inline bool Occluded(size_t k) { return k == kOccluded[0] || k == kOccluded[1] || k == kOccluded[2]; }

struct SimRun {
  std::vector<SE2> truth;
  std::vector<GtLaserFrame> frames;
  Arena arena;
};

inline SimRun Simulate() {
  SimRun run;
  run.truth = RobotPath();
  for (size_t k = 0; k < run.truth.size(); ++k) {
    const bool hidden = Occluded(k);
    GtLaserFrame f{static_cast<int64_t>(k) * 100'000'000, {}};
    for (size_t l = 0; l < 4; ++l) {
      f.scans.push_back(run.arena.Scan(l, hidden ? std::nullopt : std::optional(run.truth[k]),
                                       Person(k)));
    }
    run.frames.push_back(std::move(f));
  }
  return run;
}

}  // namespace gtbench::fusion::gtlaser_sim
