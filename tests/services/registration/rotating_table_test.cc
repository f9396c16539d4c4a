// A synthetic object scanned on a rotating table as faces at 0/90/180/270
// degrees (and at odd angles) reassembles to the original points.
#include "services/registration/rotating_table.h"

#include <cmath>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace gtbench::registration {
namespace {

// The object in the table frame, and the scanner's view of the points whose
// azimuth falls in each face's quarter, posed with Eigen's own AngleAxis
// (independent of TableFromScanner).
struct Scanned {
  PointCloud object_table;  // concatenated in face order
  std::vector<TableFace> faces;
};

Scanned ScanObject(const std::vector<double>& angles_deg, const Eigen::Vector3d& center) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> coord(-0.4, 0.4);
  PointCloud object;
  for (int i = 0; i < 400; ++i) {
    object.points.emplace_back(coord(rng), coord(rng), coord(rng) + 0.5);
    object.normals.push_back(object.points.back().normalized());
  }
  Scanned scanned;
  const size_t n = angles_deg.size();
  for (size_t f = 0; f < n; ++f) {
    TableFace face;
    face.angle_deg = angles_deg[f];
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(angles_deg[f] * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (size_t i = 0; i < object.size(); ++i) {
      const Eigen::Vector3d& q = object.points[i];
      const double azimuth = std::atan2(q.y(), q.x()) + M_PI;  // [0, 2 pi]
      const size_t sector = std::min(n - 1, static_cast<size_t>(azimuth / (2 * M_PI) * n));
      if (sector != f) continue;
      face.cloud_scanner.points.push_back(center + R * q);
      face.cloud_scanner.normals.push_back(R * object.normals[i]);
      scanned.object_table.points.push_back(q);
      scanned.object_table.normals.push_back(object.normals[i]);
    }
    scanned.faces.push_back(face);
  }
  return scanned;
}

void ExpectSameCloud(const PointCloud& got, const PointCloud& want, double tolerance) {
  ASSERT_EQ(got.size(), want.size());
  ASSERT_EQ(got.normals.size(), want.normals.size());
  double worst = 0;
  for (size_t i = 0; i < want.size(); ++i) {
    worst = std::max(worst, (got.points[i] - want.points[i]).cwiseAbs().maxCoeff());
    worst = std::max(worst, (got.normals[i] - want.normals[i]).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, tolerance);
}

TEST(RotatingTableTest, FourQuarterTurnFacesReassembleTheObject) {
  const Eigen::Vector3d center(2.5, -1.25, 0.3);
  const Scanned scanned = ScanObject({0, 90, 180, 270}, center);
  for (const TableFace& face : scanned.faces) ASSERT_GT(face.cloud_scanner.size(), 50u);
  const PointCloud assembled = *AssembleTableFaces(scanned.faces, center);
  ExpectSameCloud(assembled, scanned.object_table, 1e-9);
}

TEST(RotatingTableTest, OddAnglesAndNegativeTurnsReassembleToo) {
  const Eigen::Vector3d center(-0.7, 3.1, 0);
  const Scanned scanned = ScanObject({-30, 37.5, 101, 222.25, 450}, center);
  const PointCloud assembled = *AssembleTableFaces(scanned.faces, center);
  ExpectSameCloud(assembled, scanned.object_table, 1e-9);
}

TEST(RotatingTableTest, QuarterTurnsAreExact) {
  const Eigen::Matrix4d T = TableFromScanner(Eigen::Vector3d(1, 2, 3), 90);
  // q = Rz(-90) (p - c): (x, y) -> (y, -x).
  Eigen::Matrix4d expected;
  expected << 0, 1, 0, -2, -1, 0, 0, 1, 0, 0, 1, -3, 0, 0, 0, 1;
  EXPECT_EQ(T, expected);
  EXPECT_EQ(TableFromScanner(Eigen::Vector3d::Zero(), -270),
            TableFromScanner(Eigen::Vector3d::Zero(), 90));
}

TEST(RotatingTableTest, RejectsNoFacesAndNonFiniteInput) {
  EXPECT_FALSE(AssembleTableFaces({}, Eigen::Vector3d::Zero()).ok());
  TableFace face;
  face.cloud_scanner.points.emplace_back(1, 0, 0);
  face.angle_deg = NAN;
  EXPECT_FALSE(AssembleTableFaces({face}, Eigen::Vector3d::Zero()).ok());
  face.angle_deg = 0;
  EXPECT_FALSE(AssembleTableFaces({face}, Eigen::Vector3d(NAN, 0, 0)).ok());
}

TEST(FaceSpecTest, TheAngleFollowsTheLastColon) {
  const FaceSpec spec = *ParseFaceSpec("C:/scans/front:side.ply:-90.5");
  EXPECT_EQ(spec.path, "C:/scans/front:side.ply");
  EXPECT_EQ(spec.angle_deg, -90.5);
  for (const char* bad :
       {"face.ply", "face.ply:", ":90", "face.ply:nan", "face.ply:inf", "face.ply:90deg"}) {
    absl::StatusOr<FaceSpec> parsed = ParseFaceSpec(bad);
    EXPECT_FALSE(parsed.ok()) << bad;
    EXPECT_NE(parsed.status().message().find("--face"), std::string::npos);
  }
}

}  // namespace
}  // namespace gtbench::registration
