#include "common/trajectory/pose_covariances.h"

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

namespace gtbench {
namespace {

Trajectory Stamped(size_t n) {
  Trajectory t;
  for (size_t i = 0; i < n; ++i) {
    t.stamps_ns.push_back(1000 + static_cast<int64_t>(i) * 10);
    t.positions.emplace_back(static_cast<double>(i), 0, 0);
    t.rotations.push_back(Eigen::Matrix3d::Identity());
  }
  return t;
}

PoseCovariances Planar(size_t n, double variance) {
  PoseCovariances c;
  c.dim = 3;
  for (size_t i = 0; i < n; ++i) {
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) c.values.push_back(r == k ? variance : 0.0);
    }
  }
  return c;
}

const std::string kPlanarHeader = "t,c11,c12,c13,c21,c22,c23,c31,c32,c33\n";

TEST(PoseCovariancesTest, TheFuseFileRoundTripsExactly) {
  const Trajectory gt = Stamped(3);
  PoseCovariances c = Planar(3, 0.01);
  c.values[1] = c.values[3] = 0.001;  // x-y correlation of pose 0
  const std::string file = FormatCovarianceCsv(gt.stamps_ns, c);
  EXPECT_EQ(file.substr(0, kPlanarHeader.size()), kPlanarHeader);
  auto parsed = ParseCovarianceCsv(file, "gt.cov.csv", gt);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(parsed->dim, 3);
  EXPECT_EQ(parsed->values, c.values);
  auto unpacked = UnpackPoseCovariances(PackPoseCovariances(*parsed));
  ASSERT_TRUE(unpacked.ok()) << unpacked.status();
  EXPECT_EQ(unpacked->values, c.values);
}

TEST(PoseCovariancesTest, SixDimensionalHeaderIsRecognised) {
  const Trajectory gt = Stamped(2);
  PoseCovariances c;
  c.dim = 6;
  for (int i = 0; i < 2; ++i) {
    for (int k = 0; k < 36; ++k) c.values.push_back(k % 7 == 0 ? 1e-4 : 0.0);
  }
  auto parsed = ParseCovarianceCsv(FormatCovarianceCsv(gt.stamps_ns, c), "six", gt);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(parsed->dim, 6);
  EXPECT_EQ(parsed->poses(), 2u);
}

void ExpectError(const std::string& file, const Trajectory& gt, const std::string& part) {
  auto parsed = ParseCovarianceCsv(file, "gt.cov.csv", gt);
  ASSERT_FALSE(parsed.ok());
  EXPECT_EQ(parsed.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(parsed.status().message()).find(part), std::string::npos)
      << parsed.status().message();
}

TEST(PoseCovariancesTest, ParseErrorsNameTheLine) {
  const Trajectory gt = Stamped(2);
  const std::string good0 = "1000,1,0,0,0,1,0,0,0,1\n";
  ExpectError(kPlanarHeader + good0 + "1010,1,0,0,0,1,nan,0,0,1\n", gt,
              "gt.cov.csv:3: pose 1: c23 is nan, not finite");
  ExpectError(kPlanarHeader + good0 + "1010,1,0.5,0,0,1,0,0,0,1\n", gt,
              "gt.cov.csv:3: pose 1: not symmetric: c12 = 0.5 but c21 = 0");
  ExpectError(kPlanarHeader + good0 + "1010,-1,0,0,0,1,0,0,0,1\n", gt,
              "gt.cov.csv:3: pose 1: not positive semi-definite: smallest eigenvalue -1");
  // Symmetric with a positive diagonal, yet indefinite (eigenvalues 3, -1, 1).
  ExpectError(kPlanarHeader + "1000,1,2,0,2,1,0,0,0,1\n" + good0, gt,
              "gt.cov.csv:2: pose 0: not positive semi-definite");
  ExpectError(kPlanarHeader + good0 + "1011,1,0,0,0,1,0,0,0,1\n", gt,
              "gt.cov.csv:3: t = 1011 but ground-truth pose 1 is at 1010 ns");
  ExpectError(kPlanarHeader + good0, gt, "gt.cov.csv: 1 rows for a ground truth of 2 poses");
  ExpectError(kPlanarHeader + good0 + good0 + good0, gt, "gt.cov.csv:3: t = 1000");
  ExpectError(kPlanarHeader + good0 + "1010,1,0,0,0,1,0,0,1\n", gt,
              "gt.cov.csv:3: expected 10 columns, found 9");
  ExpectError(kPlanarHeader + good0 + "1010,1,0,0,0,1,0,0,0,x\n", gt,
              "gt.cov.csv:3: c33 \"x\" is not a number");
  ExpectError(kPlanarHeader + "1.5,1,0,0,0,1,0,0,0,1\n", gt, "gt.cov.csv:2: t \"1.5\"");
  ExpectError("t,c11,c12\n", gt, "gt.cov.csv:1: header");
  ExpectError("", gt, "gt.cov.csv: empty");
}

TEST(PoseCovariancesTest, AGroundTruthWithoutStampsMatchesByRowIndex) {
  Trajectory kitti = Stamped(2);
  kitti.stamps_ns.clear();
  const std::string file = kPlanarHeader + "7,1,0,0,0,1,0,0,0,1\n3,2,0,0,0,2,0,0,0,2\n";
  auto parsed = ParseCovarianceCsv(file, "kitti.cov.csv", kitti);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(parsed->values[9], 2.0);  // row 2 is pose 1, whatever its t
}

TEST(PoseCovariancesTest, ValidationNamesThePose) {
  PoseCovariances c = Planar(4, 0.1);
  EXPECT_TRUE(ValidatePoseCovariances(c, 4).ok());
  EXPECT_TRUE(ValidatePoseCovariances(Planar(4, 0.0), 4).ok());  // exact poses
  EXPECT_TRUE(ValidatePoseCovariances(PoseCovariances{}, 4).ok());
  EXPECT_EQ(ValidatePoseCovariances(c, 5).message(),
            "covariances: 4 blocks for a ground truth of 5 poses");
  c.values[2 * 9 + 4] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ValidatePoseCovariances(c, 4).message(), "covariance of pose 2: c22 is inf, not finite");
  c = Planar(4, 0.1);
  c.values[3 * 9 + 8] = -0.5;
  EXPECT_NE(ValidatePoseCovariances(c, 4).message().find("covariance of pose 3: not positive"),
            std::string::npos);
  c = Planar(4, 0.1);
  c.values.pop_back();
  EXPECT_EQ(ValidatePoseCovariances(c, 4).code(), absl::StatusCode::kInvalidArgument);
  c = Planar(4, 0.1);
  c.dim = 4;
  EXPECT_EQ(ValidatePoseCovariances(c, 4).code(), absl::StatusCode::kInvalidArgument);
}

TEST(PoseCovariancesTest, TruncatedOrForeignBlobsAreDataLoss) {
  const std::string packed = PackPoseCovariances(Planar(3, 0.1));
  EXPECT_EQ(UnpackPoseCovariances(packed.substr(0, packed.size() - 1)).status().code(),
            absl::StatusCode::kDataLoss);
  EXPECT_EQ(UnpackPoseCovariances("GTBTxxxxxxxxxxxxxxxxxxxx").status().code(),
            absl::StatusCode::kDataLoss);
  std::string huge = packed.substr(0, 20);
  huge[12] = '\xff';  // n far past the bytes that follow
  EXPECT_EQ(UnpackPoseCovariances(huge).status().code(), absl::StatusCode::kDataLoss);
}

}  // namespace
}  // namespace gtbench
