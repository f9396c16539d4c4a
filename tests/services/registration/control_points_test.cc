// Control-point files and errors: hand-computed residuals, an exactly
// recovered rigid transform, and hostile CSV, each error naming file and line.
#include "services/registration/control_points.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

namespace gtbench::registration {
namespace {

std::vector<ControlPoint> Points(std::vector<std::pair<std::string, Eigen::Vector3d>> list) {
  std::vector<ControlPoint> out;
  for (auto& [id, p] : list) out.push_back({id, p, 0});
  return out;
}

TEST(ParseControlPointsTest, ReadsAnyColumnOrderCommentsAndExtraColumns) {
  const absl::StatusOr<std::vector<ControlPoint>> points = ParseControlPoints(
      "\xEF\xBB\xBF# surveyed 2014-05-12, total station\r\n"
      "Z, code, X, ID, y\r\n"
      "\r\n"
      "3.5, pillar, 1, CP1, -2\r\n"
      "  # a comment after the header\n"
      "0,  wall ,10.25, CP 2 ,4e1\n",
      "survey.csv");
  ASSERT_TRUE(points.ok()) << points.status();
  ASSERT_EQ(points->size(), 2u);
  EXPECT_EQ((*points)[0].id, "CP1");
  EXPECT_EQ((*points)[0].position, Eigen::Vector3d(1, -2, 3.5));
  EXPECT_EQ((*points)[0].line, 4);
  EXPECT_EQ((*points)[1].id, "CP 2");  // comma-separated: inner blanks kept
  EXPECT_EQ((*points)[1].position, Eigen::Vector3d(10.25, 40, 0));
  EXPECT_EQ((*points)[1].line, 6);
}

TEST(ParseControlPointsTest, ReadsWhitespaceSeparatedFiles) {
  const absl::StatusOr<std::vector<ControlPoint>> points =
      ParseControlPoints("id x y z\nA\t1 2 3\n  B  -1.5   0   2.25  \n", "map.txt");
  ASSERT_TRUE(points.ok()) << points.status();
  ASSERT_EQ(points->size(), 2u);
  EXPECT_EQ((*points)[1].id, "B");
  EXPECT_EQ((*points)[1].position, Eigen::Vector3d(-1.5, 0, 2.25));
}

// Each hostile file fails with a message naming the file, the line and what.
TEST(ParseControlPointsTest, RejectsHostileFilesNamingFileAndLine) {
  const std::string huge = "id,x,y,z\nA,1,2," + std::string(5000, '3') + "\n";
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"", {"cp.csv", "no header"}},
      {"# only a comment\n", {"cp.csv", "no header"}},
      {"id,x,y,z\n", {"cp.csv", "no control points"}},
      {"id,x,y\nA,1,2\n", {"cp.csv:1", "\"z\""}},
      {"id,x,y,z,X\nA,1,2,3,4\n", {"cp.csv:1", "\"x\" appears twice"}},
      {"id,x,y,z\nA,1,2,3\nB,1,2\n", {"cp.csv:3", "expected 4 fields", "found 3"}},
      {"id,x,y,z\nA,1,2,3\nA,4,5,6\n", {"cp.csv:3", "duplicate id", "line 2"}},
      {"id,x,y,z\nA,1,nan,3\n", {"cp.csv:2", "y", "not finite"}},
      {"id,x,y,z\nA,1,2,inf\n", {"cp.csv:2", "z", "not finite"}},
      {"id,x,y,z\nA,1e999,2,3\n", {"cp.csv:2", "x", "not finite"}},
      {"id,x,y,z\nA,1.2.3,2,3\n", {"cp.csv:2", "x", "not a number"}},
      {"id,x,y,z\nA,,2,3\n", {"cp.csv:2", "not a number"}},
      {"id,x,y,z\n,1,2,3\n", {"cp.csv:2", "empty id"}},
      {"id,x,y,z\nA\x1b[31m,1,2,3\n", {"cp.csv:2", "id"}},
      {"id,x,y,z\n\xff\xfe,1,2,3\n", {"cp.csv:2", "id"}},
      {huge, {"cp.csv:2", "exceeds 4096"}},
  };
  for (const auto& [content, needles] : cases) {
    const absl::StatusOr<std::vector<ControlPoint>> r = ParseControlPoints(content, "cp.csv");
    ASSERT_FALSE(r.ok()) << content.substr(0, 40);
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
    for (const std::string& needle : needles) {
      EXPECT_NE(r.status().message().find(needle), std::string::npos)
          << r.status() << " lacks " << needle;
    }
    EXPECT_LT(r.status().message().size(), 400u);  // never echoes a whole line
  }
}

TEST(CompareControlPointsTest, HandComputedErrorsAsGiven) {
  const auto measured =
      Points({{"A", {3, 4, 0}}, {"B", {1, 1, 2}}, {"C", {1, 2, 2}}, {"only_map", {9, 9, 9}}});
  const auto surveyed =
      Points({{"C", {0, 0, 0}}, {"survey_only", {0, 0, 0}}, {"A", {0, 0, 0}}, {"B", {1, 1, 1}}});
  const absl::StatusOr<ControlPointReport> r =
      CompareControlPoints(measured, surveyed, ControlPointAlign::kNone);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->residuals.size(), 3u);
  // In surveyed order: C (1,2,2) -> 3, A (3,4,0) -> 5, B (0,0,1) -> 1.
  EXPECT_EQ(r->residuals[0].id, "C");
  EXPECT_EQ(r->residuals[0].delta_m, Eigen::Vector3d(1, 2, 2));
  EXPECT_DOUBLE_EQ(r->residuals[0].error_m, 3);
  EXPECT_EQ(r->residuals[1].id, "A");
  EXPECT_DOUBLE_EQ(r->residuals[1].error_m, 5);
  EXPECT_EQ(r->residuals[2].delta_m, Eigen::Vector3d(0, 0, 1));
  EXPECT_DOUBLE_EQ(r->mean_m, 3);
  EXPECT_DOUBLE_EQ(r->rmse_m, std::sqrt(35.0 / 3));
  EXPECT_DOUBLE_EQ(r->median_m, 3);
  EXPECT_DOUBLE_EQ(r->max_m, 5);
  EXPECT_EQ(r->max_id, "A");
  EXPECT_EQ(r->unmatched_measured, std::vector<std::string>{"only_map"});
  EXPECT_EQ(r->unmatched_surveyed, std::vector<std::string>{"survey_only"});
  EXPECT_EQ(r->T_survey_map, Eigen::Matrix4d::Identity());
}

TEST(CompareControlPointsTest, MedianOfAnEvenCountAveragesTheMiddleTwo) {
  const auto measured =
      Points({{"a", {1, 0, 0}}, {"b", {2, 0, 0}}, {"c", {4, 0, 0}}, {"d", {10, 0, 0}}});
  const auto surveyed =
      Points({{"a", {0, 0, 0}}, {"b", {0, 0, 0}}, {"c", {0, 0, 0}}, {"d", {0, 0, 0}}});
  const absl::StatusOr<ControlPointReport> r =
      CompareControlPoints(measured, surveyed, ControlPointAlign::kNone);
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(r->median_m, 3);  // (2 + 4) / 2
  EXPECT_DOUBLE_EQ(r->max_m, 10);
  EXPECT_EQ(r->max_id, "d");
}

TEST(CompareControlPointsTest, RigidAlignmentRecoversAKnownTransform) {
  Eigen::Matrix4d T_survey_map = Eigen::Matrix4d::Identity();
  T_survey_map.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  T_survey_map.topRightCorner<3, 1>() = Eigen::Vector3d(512300.5, 5402100.25, 310.75);
  std::vector<ControlPoint> measured, surveyed;
  const std::vector<Eigen::Vector3d> map = {
      {0, 0, 0}, {10, 0, 0}, {0, 8, 0}, {3, 4, 2.5}, {-6, 2, 1}};
  for (size_t i = 0; i < map.size(); ++i) {
    const std::string id = "P" + std::to_string(i);
    measured.push_back({id, map[i], 0});
    surveyed.push_back({id, (T_survey_map * map[i].homogeneous()).head<3>(), 0});
  }
  const absl::StatusOr<ControlPointReport> r =
      CompareControlPoints(measured, surveyed, ControlPointAlign::kRigid);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_LT((r->T_survey_map - T_survey_map).cwiseAbs().maxCoeff(), 1e-8)
      << r->T_survey_map;  // UTM-sized translation: 1e-8 m is ~1e-15 relative
  EXPECT_LT(r->max_m, 1e-8);
  // Compared as given, the error is the whole frame difference.
  const absl::StatusOr<ControlPointReport> raw =
      CompareControlPoints(measured, surveyed, ControlPointAlign::kNone);
  ASSERT_TRUE(raw.ok());
  EXPECT_GT(raw->mean_m, 1e6);
}

TEST(CompareControlPointsTest, NotEnoughOrDegenerateMatchesFail) {
  const auto a = Points({{"1", {0, 0, 0}}, {"2", {1, 0, 0}}});
  const auto b = Points({{"3", {0, 0, 0}}});
  EXPECT_EQ(CompareControlPoints(a, b, ControlPointAlign::kNone).status().code(),
            absl::StatusCode::kFailedPrecondition);
  const absl::StatusOr<ControlPointReport> two =
      CompareControlPoints(a, a, ControlPointAlign::kRigid);
  ASSERT_FALSE(two.ok());
  EXPECT_NE(two.status().message().find("at least 3"), std::string::npos) << two.status();
  const auto line =
      Points({{"1", {0, 0, 0}}, {"2", {1, 1, 1}}, {"3", {2, 2, 2}}, {"4", {5, 5, 5}}});
  const absl::StatusOr<ControlPointReport> collinear =
      CompareControlPoints(line, line, ControlPointAlign::kRigid);
  ASSERT_FALSE(collinear.ok());
  EXPECT_NE(collinear.status().message().find("collinear"), std::string::npos)
      << collinear.status();
}

}  // namespace
}  // namespace gtbench::registration
