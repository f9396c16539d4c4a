#include "services/fusion/fuse_command.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/trajectory/formats.h"
#include "services/fusion/fusion_csv.h"
#include "tests/services/fusion/simulation.h"
#include "tests/support/scratch_dir.h"

namespace gtbench::fusion {
namespace {

namespace fs = std::filesystem;

class FuseCommandTest : public gtbench::testing::ScratchDirTest {
 protected:
};

std::string D(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

// The simulation written out in the file layouts the CLI reads.
struct Files {
  std::string laser, vision, wheels, validation, at;
};

Files WriteSimulation(FuseCommandTest* t, const testing::Simulation& sim,
                      const std::function<std::string(const std::string&, const std::string&)>& write) {
  (void)t;
  Files f;
  std::string text = "# GTlaser\nt,x,y,theta,c11,c12,c13,c21,c22,c23,c31,c32,c33\n";
  for (const Pose3Row& r : sim.inputs.pose3[0].rows) {
    text += std::to_string(r.stamp_ns) + "," + D(r.x) + "," + D(r.y) + "," + D(r.theta);
    for (int i = 0; i < 9; ++i) text += "," + D(r.covariance(i / 3, i % 3));
    text += "\n";
  }
  f.laser = write("laser.csv", text);
  text = "t,x,y,z,qw,qx,qy,qz";
  for (int r = 1; r <= 6; ++r) {
    for (int c = 1; c <= 6; ++c) text += ",c" + std::to_string(r) + std::to_string(c);
  }
  text += "\n";
  for (const Pose6Row& r : sim.inputs.pose6[0].rows) {
    const Eigen::Quaterniond q(r.T_world_body.R);
    const Eigen::Vector3d& p = r.T_world_body.t;
    text += std::to_string(r.stamp_ns) + "," + D(p.x()) + "," + D(p.y()) + "," + D(p.z()) + "," +
            D(q.w()) + "," + D(q.x()) + "," + D(q.y()) + "," + D(q.z());
    for (int i = 0; i < 36; ++i) text += "," + D(r.covariance(i / 6, i % 6));
    text += "\n";
  }
  f.vision = write("vision.csv", text);
  text = "# wheel_diameter_m: 0.200\n# ticks_per_revolution: 4096\n# wheel_base_m: 0.500\n"
         "t,left_ticks,right_ticks\n";
  for (const WheelTicksRow& r : sim.inputs.wheels[0].rows) {
    text += std::to_string(r.stamp_ns) + "," + std::to_string(r.left_ticks) + "," +
            std::to_string(r.right_ticks) + "\n";
  }
  f.wheels = write("wheels.csv", text);
  text = "t,x,y,theta\n";
  std::string at;
  for (const PlanarPose& v : sim.inputs.validation) {
    text += std::to_string(v.stamp_ns) + "," + D(v.x) + "," + D(v.y) + "," + D(v.theta) + "\n";
    at += std::to_string(v.stamp_ns + 1) + "\n";  // odd stamps: exactness shows in the output
  }
  f.validation = write("validation.csv", text);
  f.at = write("at.txt", at);
  return f;
}

TEST_F(FuseCommandTest, FusesFilesAndWritesExactStampsCovariancesAndReport) {
  testing::SimConfig cfg;
  cfg.duration_s = 60;
  const testing::Simulation sim = testing::Simulate(cfg);
  const Files f = WriteSimulation(this, sim, [this](const std::string& n, const std::string& s) {
    return Write(n, s);
  });
  FuseOptions options;
  options.pose3_files = {f.laser};
  options.pose6_files = {f.vision};
  options.odometry_files = {f.wheels};
  options.validation_file = f.validation;
  options.at_file = f.at;
  options.out_file = (dir_ / "fused.tum").string();
  options.planar = true;
  options.estimate_clocks = true;
  options.latency_ns = {{f.laser, sim.laser_clock.latency_ns}, {f.vision, sim.vision_clock.latency_ns}};
  const absl::StatusOr<FuseResult> result = RunFuse(options);
  ASSERT_TRUE(result.ok()) << result.status();

  const absl::StatusOr<Trajectory> written =
      ReadTrajectoryFile(result->trajectory_path, TrajectoryFormat::kTum);
  ASSERT_TRUE(written.ok()) << written.status();
  ASSERT_EQ(written->size(), sim.inputs.validation.size());
  EXPECT_EQ(written->stamps_ns[7], sim.inputs.validation[7].stamp_ns + 1);

  std::ifstream cov(result->covariance_path);
  std::string header, first;
  std::getline(cov, header);
  std::getline(cov, first);
  EXPECT_EQ(header, "t,c11,c12,c13,c21,c22,c23,c31,c32,c33");
  EXPECT_EQ(first.substr(0, first.find(',')), std::to_string(sim.inputs.validation[0].stamp_ns + 1));

  const nlohmann::json j = nlohmann::json::parse(FuseReportJson(*result));
  ASSERT_EQ(j["sources"].size(), 3u);
  EXPECT_EQ(j["sources"][0]["name"], f.laser);
  EXPECT_EQ(j["sources"][0]["latency_ns"], sim.laser_clock.latency_ns);
  EXPECT_GT(j["sources"][0]["rows_used"].get<int>(), 400);
  EXPECT_TRUE(j["sources"][0]["validation"].contains("linear_mean_mm"));
  EXPECT_LT(j["smoother"]["linear_mean_mm"].get<double>(),
            j["sources"][0]["validation"]["linear_mean_mm"].get<double>());
  EXPECT_TRUE(j["filter"].contains("angular_std_deg"));
}

TEST_F(FuseCommandTest, ReportsTheBadLineOfAnInputFile) {
  FuseOptions options;
  options.pose3_files = {Write("bad.csv", "t,x,y,theta,c11,c12,c13,c21,c22,c23,c31,c32,c33\n"
                                          "1,0,0,0,1,0,0,0,1,0,0,0,1\n"
                                          "2,0,0,0,1,0,0,0,1,0,0\n")};
  options.out_file = (dir_ / "out.tum").string();
  const absl::StatusOr<FuseResult> result = RunFuse(options);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().message(), options.pose3_files[0] + ":3: expected 13 columns, found 11");
}

}  // namespace
}  // namespace gtbench::fusion
