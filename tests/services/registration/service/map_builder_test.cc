#include "services/registration/service/map_builder.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "services/registration/filters.h"

namespace gtbench::registration {
namespace {

PointCloud Grid(double step, int n, double offset) {
  PointCloud c;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) c.points.emplace_back(offset + step * i, step * j, 0.01 * i * j);
  }
  return c;
}

// Two scans added one by one give the centroids one voxel grid gives on
// their union, moved by the same poses.
TEST(MapBuilder, ScanByScanEqualsOneGridOverTheUnion) {
  const PointCloud a = Grid(0.03, 40, 0.0);
  const PointCloud b = Grid(0.027, 40, 0.4);
  Eigen::Matrix4d Ta = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d Tb = Eigen::Matrix4d::Identity();
  Tb.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Tb.topRightCorner<3, 1>() = Eigen::Vector3d(1.5, -0.2, 0.05);
  MapBuilder map(0.1, 1'000'000);
  ASSERT_TRUE(map.Add(a, Ta).ok());
  ASSERT_TRUE(map.Add(b, Tb).ok());
  const PointCloud built = map.Build();

  PointCloud both = TransformPointCloud(a, Ta);
  const PointCloud moved_b = TransformPointCloud(b, Tb);
  both.points.insert(both.points.end(), moved_b.points.begin(), moved_b.points.end());
  auto expected = VoxelGridDownsample(both, 0.1);
  ASSERT_TRUE(expected.ok());
  ASSERT_EQ(built.size(), expected->size());
  // Same set of centroids (orders differ): match each by nearest.
  for (const Eigen::Vector3d& p : expected->points) {
    double best = 1e9;
    for (const Eigen::Vector3d& q : built.points) best = std::min(best, (p - q).norm());
    EXPECT_LT(best, 1e-9);
  }
}

TEST(MapBuilder, KeepsEveryPointWithoutAVoxelAndRefusesPastTheBudget) {
  MapBuilder map(0, 2000);
  ASSERT_TRUE(map.Add(Grid(0.1, 30, 0), Eigen::Matrix4d::Identity()).ok());
  EXPECT_EQ(map.size(), 900u);
  ASSERT_TRUE(map.Add(Grid(0.1, 30, 5), Eigen::Matrix4d::Identity()).ok());
  const absl::Status over = map.Add(Grid(0.1, 30, 9), Eigen::Matrix4d::Identity());
  EXPECT_EQ(over.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(over.message().find("map_voxel_m"), std::string_view::npos);
}

TEST(MapBuilder, IntensitiesSurviveOnlyWhenEveryScanHasThem) {
  PointCloud a = Grid(0.1, 3, 0);
  a.intensities.assign(a.size(), 7.0f);
  MapBuilder with(0.05, 100);
  ASSERT_TRUE(with.Add(a, Eigen::Matrix4d::Identity()).ok());
  EXPECT_EQ(with.Build().intensities, std::vector<float>(9, 7.0f));
  ASSERT_TRUE(with.Add(Grid(0.1, 3, 1), Eigen::Matrix4d::Identity()).ok());
  EXPECT_TRUE(with.Build().intensities.empty());
}

TEST(MapBuilder, AVoxelTooSmallForTheExtentIsRefused) {
  PointCloud far;
  far.points.emplace_back(1e6, 0, 0);
  MapBuilder map(1e-12, 100);
  EXPECT_EQ(map.Add(far, Eigen::Matrix4d::Identity()).code(), absl::StatusCode::kOutOfRange);
}

}  // namespace
}  // namespace gtbench::registration
