#include <cstdio>

#include <gtest/gtest.h>

#include "services/fusion/clock_estimation.h"
#include "services/fusion/fuse.h"
#include "tests/services/fusion/simulation.h"

namespace gtbench::fusion {
namespace {

using testing::SimConfig;
using testing::Simulate;
using testing::Simulation;

void Print(const char* what, const ValidationStats& s) {
  std::printf("  %-8s n=%4zu linear %7.1f +- %6.1f mm, angular %5.2f +- %5.2f deg\n", what,
              s.count, s.linear_mean_mm, s.linear_std_mm, s.angular_mean_deg, s.angular_std_deg);
}

void PrintReport(const FuseReport& r) {
  for (const SourceReport& s : r.sources) {
    std::printf("  %-8s rows %5zu used %5zu gated %4zu offset %9lld ns drift %7.2f ppm nis %.2f\n",
                s.name.c_str(), s.rows, s.rows_used, s.rows_gated,
                static_cast<long long>(s.clock.offset_ns), s.clock.drift_ppm, s.nis_mean);
    if (s.validation) Print(s.name.c_str(), *s.validation);
  }
  if (r.filter) Print("filter", *r.filter);
  if (r.smoother) Print("smoother", *r.smoother);
  std::printf("  wheel scale %.4f base factor %.4f, %zu nodes, %zu B/node, %zu recoveries\n",
              r.wheel_scale_and_base.x(), r.wheel_scale_and_base.y(), r.nodes, r.bytes_per_node,
              r.recoveries);
}

TEST(SimulationTest, FusedErrorIsFarBelowEverySourceAlone) {
  Simulation sim = Simulate(SimConfig{});
  FuseSettings settings;
  ASSERT_TRUE(EstimateClocks(&sim.inputs, settings).ok());
  const absl::StatusOr<FuseOutput> out = FuseSources(sim.inputs, settings);
  ASSERT_TRUE(out.ok()) << out.status();
  const FuseReport& r = out->report;
  PrintReport(r);
  ASSERT_TRUE(r.smoother && r.filter);
  const ValidationStats& laser = *r.sources[0].validation;
  const ValidationStats& vision = *r.sources[1].validation;
  // The sources as simulated: GTlaser ~20 mm, vision ~110 mm.
  EXPECT_NEAR(laser.linear_mean_mm, 20.0, 8.0);
  EXPECT_GT(vision.linear_mean_mm, 80.0);
  // Validation covers the odometry-only stretch, the dropouts and the
  // optimistic stretch; the smoother still stays far below the best source.
  EXPECT_LT(r.smoother->linear_mean_mm, 0.5 * laser.linear_mean_mm);
  EXPECT_LT(r.smoother->linear_mean_mm, r.filter->linear_mean_mm);
  EXPECT_LT(r.smoother->angular_mean_deg, r.filter->angular_mean_deg);
  EXPECT_LT(r.smoother->angular_mean_deg, laser.angular_mean_deg);
  // Wheel parameters: true scale 1.02 and base factor 1.04; the slip pulls
  // the base estimate, so it is only roughly right.
  EXPECT_NEAR(r.wheel_scale_and_base.x(), 1.02, 0.01);
  EXPECT_NEAR(r.wheel_scale_and_base.y(), 1.04, 0.05);
}

TEST(SimulationTest, MostInjectedOutliersAreGated) {
  Simulation sim = Simulate(SimConfig{});
  FuseSettings settings;
  ASSERT_TRUE(EstimateClocks(&sim.inputs, settings).ok());
  const absl::StatusOr<FuseOutput> out = FuseSources(sim.inputs, settings);
  ASSERT_TRUE(out.ok()) << out.status();
  const SourceReport& laser = out->report.sources[0];
  const SourceReport& vision = out->report.sources[1];
  std::printf("  laser: %zu outliers injected, %zu gated; vision: %zu outliers + %zu optimistic, "
              "%zu gated\n", sim.laser_outliers, laser.rows_gated, sim.vision_outliers,
              sim.optimistic_rows, vision.rows_gated);
  ASSERT_GT(sim.laser_outliers, 10u);
  EXPECT_GE(laser.rows_gated, sim.laser_outliers * 9 / 10);
  // Few honest rows lost besides (the gate is at 99 %).
  EXPECT_LE(laser.rows_gated, sim.laser_outliers + laser.rows / 20);
  EXPECT_GE(vision.rows_gated, sim.vision_outliers * 9 / 10);
}

// The vision source's over-optimistic stretch (10 mm claimed, 150 mm off)
// must not decide the drift: weighted by its claims it carried 3/4 of the
// weight and pulled the fit to -247 ppm. The scatter of the fitted drift over
// seeds is ~20 ppm (vision's 70 mm at ~1 m/s over 180 s), hence 40.
TEST(SimulationTest, EstimatesClockOffsetsAndDrift) {
  Simulation sim = Simulate(SimConfig{});
  ASSERT_TRUE(EstimateClocks(&sim.inputs, FuseSettings{}).ok());
  // Mapping = device + offset + drift (device - anchor) - latency must undo
  // the simulated device = true + latency - offset_true - drift_true (...):
  // check the mapped stamp of a row against its true time, mid-run.
  const auto check = [](const ClockModel& c, const testing::TrueClock& truth) {
    const int64_t true_ns = testing::kSimStartNs + 90'000'000'000;
    const int64_t mapped = c.ToReferenceNs(testing::DeviceStamp(true_ns, truth));
    EXPECT_NEAR(static_cast<double>(mapped - true_ns), 0.0, 5e6);  // 5 ms
    EXPECT_NEAR(c.drift_ppm, truth.drift_ppm, 40.0);
  };
  check(sim.inputs.pose3[0].clock, sim.laser_clock);  // the reference: latency only
  check(sim.inputs.pose6[0].clock, sim.vision_clock);
  EXPECT_NE(sim.inputs.pose6[0].clock.offset_ns, 0);
}

// The left wheel slips 15 % for 6 s (300 readings at 50 Hz). Each reading
// is within the slip allowance, but fitted they pulled the wheel scale to
// 1.0167 (true 0.204 / 0.200 = 1.02) and the odometry-only stretch that
// follows drifted by ~46 mm; the run test rejects them for pass 2.
TEST(SimulationTest, AWheelSlipIsRejectedNotFitted) {
  Simulation sim = Simulate(SimConfig{});
  FuseSettings settings;
  ASSERT_TRUE(EstimateClocks(&sim.inputs, settings).ok());
  const absl::StatusOr<FuseOutput> out = FuseSources(sim.inputs, settings);
  ASSERT_TRUE(out.ok()) << out.status();
  const SourceReport& wheels = out->report.sources[2];
  std::printf("  wheels: %zu gated, scale %.4f\n", wheels.rows_gated,
              out->report.wheel_scale_and_base.x());
  EXPECT_NEAR(out->report.wheel_scale_and_base.x(), 1.02, 0.001);
  EXPECT_GE(wheels.rows_gated, 270u);
  EXPECT_LE(wheels.rows_gated, 300u + 100u);  // the slip's edges, not healthy stretches

  // Without impairments no wheel run is rejected.
  SimConfig clean;
  clean.impairments = false;
  Simulation healthy = Simulate(clean);
  ASSERT_TRUE(EstimateClocks(&healthy.inputs, settings).ok());
  const absl::StatusOr<FuseOutput> fused = FuseSources(healthy.inputs, settings);
  ASSERT_TRUE(fused.ok()) << fused.status();
  EXPECT_LE(fused->report.sources[2].rows_gated, fused->report.sources[2].rows / 100);
}

TEST(SimulationTest, SpatialModelAlsoBeatsTheSources) {
  SimConfig cfg;
  cfg.duration_s = 60;
  cfg.clock_errors = false;
  Simulation sim = Simulate(cfg);
  FuseSettings settings;
  settings.planar = false;
  const absl::StatusOr<FuseOutput> out = FuseSources(sim.inputs, settings);
  ASSERT_TRUE(out.ok()) << out.status();
  PrintReport(out->report);
  EXPECT_EQ(out->covariance_dim, 6);
  EXPECT_LT(out->report.smoother->linear_mean_mm,
            0.6 * out->report.sources[0].validation->linear_mean_mm);
}

TEST(SimulationTest, NeedsAPoseSource) {
  Simulation sim = Simulate(SimConfig{});
  sim.inputs.pose3.clear();
  sim.inputs.pose6.clear();
  EXPECT_EQ(FuseSources(sim.inputs, FuseSettings{}).status().code(),
            absl::StatusCode::kFailedPrecondition);
}

TEST(SimulationTest, AnInputBeyondTheNodeLimitIsRefusedNotFused) {
  const Simulation sim = Simulate(SimConfig{});
  FuseSettings settings;
  settings.max_nodes = 1000;  // the 180 s simulation makes ~12k events
  const auto refused = FuseSources(sim.inputs, settings);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(refused.status().message().find("max_nodes = 1000"), std::string::npos)
      << refused.status();
}

}  // namespace
}  // namespace gtbench::fusion
