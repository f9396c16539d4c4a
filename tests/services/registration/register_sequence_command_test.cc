// `gtbench register sequence` as a function: the three 3DTK scans with the
// odometry of their .pose files close their loop better after the pose
// graph (the JSON says so per edge) and the optimised poses are written;
// bad input names the flag or file.
#include "services/registration/register_sequence_command.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/trajectory/formats.h"
#include "tests/support/test_data.h"

namespace gtbench::registration {
namespace {

using ::gtbench::testing::SharedDataPath;

TEST(RegisterSequenceCommandTest, ThreeDtkScansCloseTheirLoopAndThePosesAreWritten) {
  GTB_REQUIRE_SHARED_DATA("scans/3dtk_dat/scan002.3d");
  RegisterSequenceOptions options;
  for (int k = 0; k < 3; ++k) {
    options.scan_paths.push_back(
        SharedDataPath("scans/3dtk_dat/scan00" + std::to_string(k) + ".3d").string());
  }
  options.init_3dtk = true;
  options.voxel_m = 0.2;
  options.max_corr_dist_m = {1.0, 0.25};
  options.threads = 2;
  const auto out = std::filesystem::temp_directory_path() /
                   ("gtb_regseq_" + std::to_string(::getpid()) + ".kitti");
  options.out_path = out.string();
  auto report = RegisterSequenceFiles(options);
  ASSERT_TRUE(report.ok()) << report.status();
  const nlohmann::json json = nlohmann::json::parse(RegisterSequenceReportToJson(*report));
  EXPECT_EQ(json["scans"], 3);
  ASSERT_EQ(json["edges"].size(), 3u);
  const nlohmann::json loop = json["edges"][2];
  EXPECT_EQ(loop["i"], 0);
  EXPECT_EQ(loop["j"], 2);
  EXPECT_LT(loop["residual_optimized"].get<double>(), loop["residual_sequential"].get<double>());
  ASSERT_EQ(json["pairs"].size(), 3u);
  EXPECT_TRUE(json["pairs"][0]["consecutive"].get<bool>());
  EXPECT_FALSE(json["pairs"][2]["consecutive"].get<bool>());
  EXPECT_GT(json["pairs"][2]["fitness"].get<double>(), 0.3);
  EXPECT_TRUE(json["pairs"][2]["used"].get<bool>());
  ASSERT_EQ(json["optimized"].size(), 3u);
  EXPECT_EQ(json["optimized"][0].size(), 4u);
  auto written = ReadTrajectoryFile(out.string(), TrajectoryFormat::kKitti);
  ASSERT_TRUE(written.ok()) << written.status();
  ASSERT_EQ(written->size(), 3u);
  EXPECT_NEAR(written->positions[2].x(), json["optimized"][2][0][3].get<double>(), 1e-6);
  std::filesystem::remove(out);
}

TEST(RegisterSequenceCommandTest, BadInputNamesTheFlagOrFile) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("gtb_regseq_bad_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string pcd = (dir / "a.pcd").string();
  std::ofstream(pcd) << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                        "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n";
  std::ofstream(dir / "one.tum") << "0 0 0 0 0 0 0 1\n";
  auto message = [](const RegisterSequenceOptions& o) {
    auto r = RegisterSequenceFiles(o);
    EXPECT_FALSE(r.ok());
    return std::string(r.status().message());
  };
  RegisterSequenceOptions o;
  o.scan_paths = {pcd};
  EXPECT_NE(message(o).find("at least two"), std::string::npos);
  o.scan_paths = {pcd, pcd};
  o.init_path = (dir / "one.tum").string();
  EXPECT_NE(message(o).find("1 poses for 2 scans"), std::string::npos);
  o.init_3dtk = true;
  EXPECT_NE(message(o).find("give one of them"), std::string::npos);
  o.init_3dtk = false;
  o.init_path.clear();
  o.method = "ndt";
  EXPECT_FALSE(RegisterSequenceFiles(o).ok());
  o.method = "icp";
  o.scan_paths = {pcd, (dir / "missing.pcd").string()};
  EXPECT_NE(message(o).find("missing.pcd"), std::string::npos);
  o.scan_paths = {pcd, pcd};
  o.voxel_m = std::nan("");
  EXPECT_NE(message(o).find("--voxel"), std::string::npos);
  // One point per scan is too few to register: refused, not "converged".
  o.voxel_m = 0;
  EXPECT_FALSE(RegisterSequenceFiles(o).ok());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gtbench::registration
