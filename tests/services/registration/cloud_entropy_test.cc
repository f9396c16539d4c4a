// The entropy measures against values worked out by hand: histogram entropy
// of uniform and concentrated counts, and Pincus' ApEn on a four-value
// series, a constant, a periodic signal and white noise.
#include "services/registration/cloud_entropy.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace gtbench::registration {
namespace {

PointCloud GridCloud(int n, double spacing) {
  PointCloud cloud;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) cloud.points.emplace_back(i * spacing, j * spacing, k * spacing);
    }
  }
  return cloud;
}

TEST(HistogramEntropyTest, UniformIsLog2NAndConcentratedIsZero) {
  EXPECT_DOUBLE_EQ(HistogramEntropyBits(std::vector<size_t>(8, 5)), 3.0);
  EXPECT_NEAR(HistogramEntropyBits(std::vector<size_t>(1000, 1)), std::log2(1000.0), 1e-12);
  EXPECT_EQ(HistogramEntropyBits({40, 0, 0, 0}), 0.0);
  // p = (1/4, 1/4, 1/2): 2 * 1/4 * 2 + 1/2 * 1 = 1.5 bits.
  EXPECT_DOUBLE_EQ(HistogramEntropyBits({1, 1, 2}), 1.5);
  EXPECT_EQ(HistogramEntropyBits({}), 0.0);
  EXPECT_EQ(HistogramEntropyBits({0, 0}), 0.0);
}

TEST(VoxelEntropyTest, OnePointPerVoxelIsLog2NAndOneVoxelIsZero) {
  // 4 x 4 x 4 points at the centres of unit voxels: 64 occupied, 1 each.
  PointCloud spread = GridCloud(4, 1.0);
  for (Eigen::Vector3d& p : spread.points) p += Eigen::Vector3d::Constant(0.5);
  EXPECT_DOUBLE_EQ(*VoxelOccupancyEntropyBits(spread, 1.0), 6.0);
  // The same 64 points inside one 10 m voxel.
  EXPECT_EQ(*VoxelOccupancyEntropyBits(spread, 10.0), 0.0);
  // Half the points in one voxel, half spread over 32: 1/2 * 1 + 32 * (1/64) * 6 = 3.5.
  PointCloud mixed;
  for (int i = 0; i < 32; ++i) mixed.points.emplace_back(0.1, 0.1, 0.1);
  for (int i = 0; i < 32; ++i) mixed.points.emplace_back(i + 1.5, 0.5, 0.5);
  EXPECT_DOUBLE_EQ(*VoxelOccupancyEntropyBits(mixed, 1.0), 3.5);
}

TEST(VoxelEntropyTest, RejectsBadVoxelSizes) {
  const PointCloud cloud = GridCloud(2, 1.0);
  EXPECT_FALSE(VoxelOccupancyEntropyBits(cloud, 0).ok());
  EXPECT_FALSE(VoxelOccupancyEntropyBits(cloud, -1).ok());
  EXPECT_FALSE(VoxelOccupancyEntropyBits(cloud, NAN).ok());
  PointCloud far;
  far.points.emplace_back(1e10, 0, 0);
  absl::StatusOr<double> tiny = VoxelOccupancyEntropyBits(far, 1e-9);
  ASSERT_FALSE(tiny.ok());
  EXPECT_NE(tiny.status().message().find("point 0"), std::string::npos);
}

TEST(AxisEntropyTest, EvenlySpreadAxisIsLog2BinsAndFlatAxisIsZero) {
  PointCloud cloud;
  for (int i = 0; i < 8; ++i) cloud.points.emplace_back(i, 0, i < 4 ? 0 : 1);
  const Eigen::Vector3d h =
      *AxisHistogramEntropyBits(cloud, 8, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(7, 0, 1));
  EXPECT_DOUBLE_EQ(h.x(), 3.0);  // 8 values, one per bin
  EXPECT_EQ(h.y(), 0.0);         // zero-width range: one bin
  EXPECT_DOUBLE_EQ(h.z(), 1.0);  // half in the first bin, half in the last
  EXPECT_FALSE(
      AxisHistogramEntropyBits(cloud, 0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()).ok());
}

TEST(ApproximateEntropyTest, MatchesPincusFormulaByHandOnATinySeries) {
  // u = 1 2 1 3, m = 1, r = 0.5. Length-1 templates: C = 2/4, 1/4, 2/4, 1/4,
  // Phi^1 = (2 ln 1/2 + 2 ln 1/4) / 4 = -1.5 ln 2. Length-2 templates (1,2),
  // (2,1), (1,3) match only themselves: Phi^2 = ln 1/3. ApEn = ln 3 - 1.5 ln 2.
  const double apen = *ApproximateEntropy({1, 2, 1, 3}, 1, 0.5);
  EXPECT_NEAR(apen, std::log(3.0) - 1.5 * std::log(2.0), 1e-15);
  // With r = 1: length 1, C = 3/4 (1 ~ 1, 2), 4/4 (2 ~ all), 3/4, 2/4 (3 ~ 2, 3);
  // length 2, (1,2) ~ (2,1) ~ (1,3) except (2,1)-(1,3) (|1 - 3| = 2), so
  // C = 3/3, 2/3, 2/3. ApEn = (2 ln 3/4 + ln 1/2) / 4 - 2 ln(2/3) / 3 < 0, as
  // Pincus' statistic can be on a series this short.
  EXPECT_NEAR(*ApproximateEntropy({1, 2, 1, 3}, 1, 1.0),
              (2 * std::log(0.75) + std::log(0.5)) / 4 - 2 * std::log(2.0 / 3.0) / 3, 1e-15);
}

TEST(ApproximateEntropyTest, ConstantIsZeroPeriodicSmallNoiseLarge) {
  EXPECT_EQ(*ApproximateEntropy(std::vector<double>(200, 4.2), 2, 0.1), 0.0);

  const double sd_sine = std::sqrt(0.5);
  std::vector<double> sine;
  for (int i = 0; i < 1000; ++i) sine.push_back(std::sin(2 * M_PI * i / 8.0));
  const double periodic = *ApproximateEntropy(sine, 2, 0.2 * sd_sine);
  // Each 2-template fixes the next value, so Phi^2 ~ Phi^3 (a finite N
  // leaves it a few 1e-6 either side of 0).
  EXPECT_LT(std::abs(periodic), 0.01);

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(0, 1);
  std::vector<double> noise;
  for (int i = 0; i < 1000; ++i) noise.push_back(uniform(rng));
  const double r = 0.2 * std::sqrt(1.0 / 12.0);
  const double random = *ApproximateEntropy(noise, 2, r);
  // For i.i.d. values ApEn tends to -ln P(|u - v| <= r) = -ln(2r - r^2) for
  // U(0, 1), 2.19 here; N = 1000 biases it downwards a little.
  EXPECT_GT(random, 1.6);
  EXPECT_LT(random, -std::log(2 * r - r * r) + 0.05);
  EXPECT_GT(random, 100 * std::abs(periodic));
}

TEST(ApproximateEntropyTest, RejectsBadParameters) {
  EXPECT_FALSE(ApproximateEntropy({1, 2, 3, 4}, 0, 0.1).ok());
  EXPECT_FALSE(ApproximateEntropy({1, 2, 3, 4}, 2, -0.1).ok());
  EXPECT_FALSE(ApproximateEntropy({1, 2, 3, 4}, 2, NAN).ok());
  EXPECT_FALSE(ApproximateEntropy({1, 2, 3}, 2, 0.1).ok());  // needs m + 2 = 4
  EXPECT_FALSE(ApproximateEntropy({1, NAN, 3, 4}, 1, 0.1).ok());
}

TEST(CloudStatsTest, FrameDefaultsAndStatsOfAGrid) {
  const PointCloud cloud = GridCloud(4, 1.0);  // 0..3 on each axis
  CloudEntropyOptions options;
  options.bins = 4;
  const EntropyFrame frame = *ResolveEntropyFrame(cloud, options);
  EXPECT_DOUBLE_EQ(frame.voxel_m, 0.75);  // longest edge 3 m / 4 bins
  EXPECT_EQ(frame.max, Eigen::Vector3d(3, 3, 3));
  const CloudStats stats = *ComputeCloudStats(cloud, frame);
  EXPECT_EQ(stats.points, 64u);
  EXPECT_EQ(stats.min, Eigen::Vector3d::Zero());
  // 0, 1, 2, 3 fall in bins 0, 1, 2, 3 of [0, 3] (3 clamped into the last).
  EXPECT_DOUBLE_EQ(stats.axis_entropy_bits.x(), 2.0);
  // Voxels of 0.75 m: 0 -> 0, 1 -> 1, 2 -> 2, 3 -> 4: four cells per axis.
  EXPECT_DOUBLE_EQ(stats.voxel_entropy_bits, 6.0);
  ASSERT_TRUE(stats.approximate_entropy.has_value());
  EXPECT_EQ(stats.apen_series_length, 64u);
}

TEST(CloudStatsTest, StridesLongProfilesAndSkipsApenOnTinyClouds) {
  PointCloud line;
  for (int i = 0; i < 100; ++i) line.points.emplace_back(i, 0, 0);
  EXPECT_EQ(RangeProfile(line, 30), (std::vector<double>{0, 30, 60, 90}));
  CloudEntropyOptions options;
  options.apen_max_points = 30;
  const CloudStats stats = *ComputeCloudStats(line, *ResolveEntropyFrame(line, options));
  EXPECT_EQ(stats.apen_stride, 4u);
  EXPECT_EQ(stats.apen_series_length, 25u);

  PointCloud two;
  two.points = {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(2, 0, 0)};
  const CloudStats small = *ComputeCloudStats(two, *ResolveEntropyFrame(two, {}));
  EXPECT_FALSE(small.approximate_entropy.has_value());
  const CloudStats none = *ComputeCloudStats(PointCloud{}, *ResolveEntropyFrame(PointCloud{}, {}));
  EXPECT_EQ(none.points, 0u);
  EXPECT_EQ(none.voxel_entropy_bits, 0.0);
}

TEST(CloudStatsTest, RejectsBadOptions) {
  auto bad = [](double voxel_m, int bins, int m, double r) {
    CloudEntropyOptions o;
    o.voxel_m = voxel_m;
    o.bins = bins;
    o.m = m;
    o.r = r;
    return !ResolveEntropyFrame(PointCloud{}, o).ok();
  };
  EXPECT_TRUE(bad(-1, 64, 2, 0));
  EXPECT_TRUE(bad(NAN, 64, 2, 0));
  EXPECT_TRUE(bad(0, 0, 2, 0));
  EXPECT_TRUE(bad(0, 64, 0, 0));
  EXPECT_TRUE(bad(0, 64, 2, -0.5));
  EXPECT_TRUE(bad(0, 64, 2, INFINITY));
  EXPECT_FALSE(bad(0.5, 64, 2, 0.1));
}

}  // namespace
}  // namespace gtbench::registration
