// The cloud-stats, filter and assemble command lines: their JSON, the order
// of filter steps, planted outliers, and the exit code 2 (no output file)
// for every bad flag.
#include "services/registration/cloud_commands.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/pointcloud/formats.h"
#include "tests/support/scratch_dir.h"

namespace gtbench::registration {
namespace {

namespace fs = std::filesystem;

class CloudCommandsTest : public gtbench::testing::ScratchDirTest {
 protected:
  // Runs `gtbench <args...>` in process; fills out_ and err_.
  int Run(std::vector<std::string> args) {
    args.insert(args.begin(), "gtbench");
    std::vector<const char*> argv;
    for (const std::string& a : args) argv.push_back(a.c_str());
    std::ostringstream out, err;
    const int code = RunCloudCommandLine(static_cast<int>(argv.size()), argv.data(), out, err);
    out_ = out.str();
    err_ = err.str();
    return code;
  }

  std::string out_;
  std::string err_;
};

// 10 x 10 x 10 points 0.1 m apart in [0, 0.9]^3, then three far outliers.
PointCloud CubeWithOutliers() {
  PointCloud cloud;
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j) {
      for (int k = 0; k < 10; ++k) cloud.points.emplace_back(0.1 * i, 0.1 * j, 0.1 * k);
    }
  }
  cloud.points.emplace_back(50, 0.5, 0.5);
  cloud.points.emplace_back(0.5, -40, 0.5);
  cloud.points.emplace_back(0.5, 0.5, 60);
  return cloud;
}

TEST_F(CloudCommandsTest, CloudStatsReportsCountBoxAndEntropies) {
  PointCloud grid;  // 4 x 4 x 4 integer points: exact in float32
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      for (int k = 0; k < 4; ++k) grid.points.emplace_back(i, j, k);
    }
  }
  ASSERT_TRUE(WritePlyBinary(grid, Path("grid.ply")).ok());
  ASSERT_EQ(Run({"cloud-stats", "--cloud", Path("grid.ply"), "--voxel", "1", "--bins", "4", "--m",
                 "2", "--r", "0.5", "--json"}),
            0)
      << err_;
  const nlohmann::json j = nlohmann::json::parse(out_);
  EXPECT_EQ(j["points"], 64);
  EXPECT_EQ(j["bbox_min"], nlohmann::json({0.0, 0.0, 0.0}));
  EXPECT_EQ(j["bbox_max"], nlohmann::json({3.0, 3.0, 3.0}));
  EXPECT_DOUBLE_EQ(j["shannon_entropy_bits"].get<double>(), 6.0);  // 64 voxels, 1 point each
  EXPECT_DOUBLE_EQ(j["axis_entropy_bits"][0].get<double>(), 2.0);  // 4 bins, 16 points each
  EXPECT_EQ(j["voxel_m"], 1.0);
  EXPECT_EQ(j["apen_series"], "range_profile");
  EXPECT_EQ(j["apen_m"], 2);
  EXPECT_EQ(j["apen_r"], 0.5);
  EXPECT_EQ(j["apen_series_length"], 64);
  EXPECT_TRUE(j["approximate_entropy"].is_number());
  EXPECT_EQ(j["cloud"], Path("grid.ply"));
}

TEST_F(CloudCommandsTest, CloudStatsErrors) {
  EXPECT_EQ(Run({"cloud-stats", "--cloud", Path("missing.ply"), "--json"}), 3);
  EXPECT_NE(err_.find("missing.ply"), std::string::npos) << err_;
  EXPECT_EQ(Run({"cloud-stats", "--cloud", "x.ply", "--voxel", "nan"}), 2);
  EXPECT_NE(err_.find("--voxel"), std::string::npos) << err_;
  EXPECT_EQ(Run({"cloud-stats", "--cloud", "x.ply", "--m", "0"}), 2);
  EXPECT_EQ(Run({"cloud-stats", "--cloud", "x.ply", "--bins", "many"}), 2);
  EXPECT_EQ(Run({"cloud-stats"}), 2);  // --cloud is required
  // A malformed file: the reader's message, naming the file, and exit 3.
  { std::ofstream(Path("bad.csv")) << "x,y,z\n1,2,3\n1,2\n"; }
  EXPECT_EQ(Run({"cloud-stats", "--cloud", Path("bad.csv")}), 3);
  EXPECT_NE(err_.find("bad.csv"), std::string::npos) << err_;
}

TEST_F(CloudCommandsTest, FilterDropsExactlyThePlantedOutliers) {
  ASSERT_TRUE(WritePlyBinary(CubeWithOutliers(), Path("cube.ply")).ok());
  for (const std::vector<std::string>& flags :
       {std::vector<std::string>{"--sor", "6,1.0"},
        std::vector<std::string>{"--iqr", "1.5", "--per-axis"}}) {
    std::vector<std::string> args = {"filter", "--cloud",        Path("cube.ply"),
                                     "--out",  Path("kept.pcd"), "--json"};
    args.insert(args.end(), flags.begin(), flags.end());
    ASSERT_EQ(Run(args), 0) << flags[0] << ": " << err_;
    const nlohmann::json j = nlohmann::json::parse(out_);
    EXPECT_EQ(j["input_points"], 1003);
    EXPECT_EQ(j["output_points"], 1000) << flags[0];
    ASSERT_EQ(j["steps"].size(), 1u);
    EXPECT_EQ(j["steps"][0]["points_before"], 1003);
    EXPECT_EQ(j["steps"][0]["points_after"], 1000);
    const PointCloud kept = *ReadPointCloudFile(Path("kept.pcd"));
    ASSERT_EQ(kept.size(), 1000u);
    for (const Eigen::Vector3d& p : kept.points) {
      ASSERT_LE(p.cwiseAbs().maxCoeff(), 0.9 + 1e-6) << flags[0];
    }
    // The same grid, bins and r before and after; the outliers stretched
    // the occupancy histogram over 1003 cells of 60.9 m / 64.
    EXPECT_EQ(j["entropy_before"]["voxel_m"], j["entropy_after"]["voxel_m"]);
    EXPECT_EQ(j["entropy_before"]["apen_r"], j["entropy_after"]["apen_r"]);
    EXPECT_EQ(j["entropy_after"]["points"], 1000);
    fs::remove(Path("kept.pcd"));
  }
}

TEST_F(CloudCommandsTest, FilterRunsStepsInCommandLineOrder) {
  ASSERT_TRUE(WritePlyBinary(CubeWithOutliers(), Path("cube.ply")).ok());
  ASSERT_EQ(Run({"filter", "--cloud", Path("cube.ply"), "--out", Path("a.ply"), "--range-max", "10",
                 "--voxel", "0.25", "--crop-max", "0.5,0.5,0.5", "--chi2", "0.999", "--range-min",
                 "0.0", "--json"}),
            0)
      << err_;
  const nlohmann::json j = nlohmann::json::parse(out_);
  ASSERT_EQ(j["steps"].size(), 4u);  // range-min joins the range step
  EXPECT_EQ(j["steps"][0]["filter"], "range");
  EXPECT_EQ(j["steps"][0]["points_after"], 1000);  // the outliers are > 10 m away
  EXPECT_EQ(j["steps"][0]["params"]["max_m"], 10.0);
  EXPECT_EQ(j["steps"][1]["filter"], "voxel");
  EXPECT_EQ(j["steps"][1]["points_after"], 64);  // 4 voxels of 0.25 m per axis over [0, 0.9]
  EXPECT_EQ(j["steps"][2]["filter"], "crop");
  EXPECT_EQ(j["steps"][2]["params"]["min"], nlohmann::json({nullptr, nullptr, nullptr}));
  EXPECT_EQ(j["steps"][3]["filter"], "chi2");
  EXPECT_EQ(j["steps"][3]["points_before"], j["steps"][2]["points_after"]);
  EXPECT_EQ(ReadPointCloudFile(Path("a.ply"))->size(), j["output_points"].get<size_t>());

  // Swapped: the voxel grid first sees all 1003 points.
  ASSERT_EQ(Run({"filter", "--cloud", Path("cube.ply"), "--out", Path("b.ply"), "--voxel", "0.25",
                 "--range-max", "10"}),
            0)
      << err_;
  const nlohmann::json k = nlohmann::json::parse(out_);
  EXPECT_EQ(k["steps"][0]["filter"], "voxel");
  EXPECT_EQ(k["steps"][0]["points_after"], 67);
  EXPECT_EQ(k["steps"][1]["points_after"], 64);
}

TEST_F(CloudCommandsTest, BadFilterFlagsExitTwoAndWriteNothing) {
  ASSERT_TRUE(WritePlyBinary(CubeWithOutliers(), Path("cube.ply")).ok());
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--voxel", "nan"}, "--voxel"},
      {{"--voxel", "-0.1"}, "--voxel"},
      {{"--voxel", "0"}, "--voxel"},
      {{"--sor", "-3,1"}, "--sor"},
      {{"--sor", "2.5,1"}, "--sor"},
      {{"--sor", "6"}, "--sor"},
      {{"--sor", "6,-1"}, "--sor"},
      {{"--iqr", "-1"}, "--iqr"},
      {{"--tau", "0"}, "--tau"},
      {{"--chi2", "1.5"}, "--chi2"},
      {{"--chi2", "1"}, "--chi2"},
      {{"--chi2", "inf"}, "--chi2"},
      {{"--crop-min", "1,2"}, "--crop-min"},
      {{"--crop-min", "1,1,1", "--crop-max", "0,2,2"}, "--crop-min"},
      {{"--range-min", "2", "--range-max", "1"}, "--range-max"},
      {{"--range-min", "-1"}, "--range-min"},
      {{"--voxel", "0.1", "--voxel", "0.2"}, "--voxel"},
      {{"--bogus", "1"}, "--bogus"},
  };
  for (const auto& [flags, named] : cases) {
    std::vector<std::string> args = {"filter", "--cloud", Path("cube.ply"), "--out",
                                     Path("never.ply")};
    args.insert(args.end(), flags.begin(), flags.end());
    EXPECT_EQ(Run(args), 2) << flags[0] << " " << flags[1];
    EXPECT_NE(err_.find(named), std::string::npos) << err_;
    EXPECT_FALSE(fs::exists(Path("never.ply"))) << flags[0];
  }
  EXPECT_EQ(
      Run({"filter", "--cloud", Path("cube.ply"), "--out", Path("never.txt"), "--voxel", "0.1"}),
      2);
  EXPECT_NE(err_.find("unknown extension"), std::string::npos) << err_;
  EXPECT_FALSE(fs::exists(Path("never.txt")));
  // A missing input is exit 3, also without output.
  EXPECT_EQ(Run({"filter", "--cloud", Path("nope.ply"), "--out", Path("never.ply")}), 3);
  EXPECT_FALSE(fs::exists(Path("never.ply")));
  // A filter that fails on the data (too few points for quartiles) names the step.
  PointCloud three;
  three.points = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(2, 0, 0)};
  ASSERT_TRUE(WritePlyBinary(three, Path("three.ply")).ok());
  EXPECT_EQ(
      Run({"filter", "--cloud", Path("three.ply"), "--out", Path("never.ply"), "--iqr", "1.5"}), 3);
  EXPECT_NE(err_.find("step 1 (iqr"), std::string::npos) << err_;
  EXPECT_FALSE(fs::exists(Path("never.ply")));
}

TEST_F(CloudCommandsTest, AssembleReassemblesFourFaces) {
  // Object points on a 0.25 m lattice, quarter turns, a centre on the
  // lattice: every coordinate is exact in the float32 files.
  PointCloud object;
  for (int i = -2; i <= 2; ++i) {
    for (int j = -2; j <= 2; ++j) {
      for (int k = 0; k < 3; ++k) object.points.emplace_back(0.25 * i, 0.25 * j, 0.25 * k);
    }
  }
  const Eigen::Vector3d center(1.5, -2.25, 0.75);
  std::vector<std::string> args = {"assemble", "--table-center",   "1.5,-2.25,0.75",
                                   "--out",    Path("merged.pcd"), "--json"};
  PointCloud expected;
  for (int f = 0; f < 4; ++f) {
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(f * M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    PointCloud face;
    for (size_t i = static_cast<size_t>(f); i < object.size(); i += 4) {
      Eigen::Vector3d p = center + R * object.points[i];
      p = (p * 4).array().round() / 4;  // drop AngleAxis' 1e-16 smear
      face.points.push_back(p);
      expected.points.push_back(object.points[i]);
    }
    const std::string file = Path("face" + std::to_string(f) + ".ply");
    ASSERT_TRUE(WritePlyBinary(face, file).ok());
    args.push_back("--face");
    args.push_back(file + ":" + std::to_string(90 * f));
  }
  ASSERT_EQ(Run(args), 0) << err_;
  const nlohmann::json j = nlohmann::json::parse(out_);
  EXPECT_EQ(j["faces"].size(), 4u);
  EXPECT_EQ(j["faces"][1]["angle_deg"], 90.0);
  EXPECT_EQ(j["points"], object.size());
  EXPECT_EQ(j["merged_points"], object.size());
  EXPECT_EQ(j["bbox_min"], nlohmann::json({-0.5, -0.5, 0.0}));
  EXPECT_EQ(j["out"], Path("merged.pcd"));
  const PointCloud merged = *ReadPointCloudFile(Path("merged.pcd"));
  ASSERT_EQ(merged.size(), expected.size());
  for (size_t i = 0; i < merged.size(); ++i) {
    EXPECT_LE((merged.points[i] - expected.points[i]).norm(), 1e-9) << i;
  }

  // A 10 m voxel grid on the merged cloud: origin-aligned cells, so the
  // object ([-0.5, 0.5]^2 x [0, 0.5]) straddles 2 x 2 x 1 of them.
  args.push_back("--voxel");
  args.push_back("10");
  ASSERT_EQ(Run(args), 0) << err_;
  EXPECT_EQ(nlohmann::json::parse(out_)["points"], 4);
  EXPECT_EQ(nlohmann::json::parse(out_)["merged_points"], object.size());
}

TEST_F(CloudCommandsTest, AssembleErrors) {
  PointCloud one;
  one.points.emplace_back(1, 2, 3);
  ASSERT_TRUE(WritePlyBinary(one, Path("one.ply")).ok());
  EXPECT_EQ(Run({"assemble", "--face", Path("one.ply"), "--table-center", "0,0,0"}), 2);
  EXPECT_NE(err_.find("FILE:ANGLE_DEG"), std::string::npos) << err_;
  EXPECT_EQ(Run({"assemble", "--face", Path("one.ply") + ":0", "--table-center", "0,0"}), 2);
  EXPECT_NE(err_.find("--table-center"), std::string::npos) << err_;
  EXPECT_EQ(Run({"assemble", "--face", Path("one.ply") + ":0", "--table-center", "0,0,nan"}), 2);
  EXPECT_EQ(Run({"assemble", "--face", Path("one.ply") + ":0", "--table-center", "0,0,0", "--out",
                 Path("m.xyz")}),
            2);
  EXPECT_EQ(Run({"assemble", "--table-center", "0,0,0"}), 2);  // no --face
  EXPECT_EQ(Run({"assemble", "--face", Path("gone.ply") + ":90", "--face", Path("one.ply") + ":0",
                 "--table-center", "0,0,0", "--out", Path("m.ply")}),
            3);
  EXPECT_NE(err_.find("gone.ply"), std::string::npos) << err_;
  EXPECT_FALSE(fs::exists(Path("m.ply")));
}

TEST(CloudCommandNamesTest, OnlyTheThreeCommands) {
  EXPECT_TRUE(IsCloudCommand("cloud-stats"));
  EXPECT_TRUE(IsCloudCommand("filter"));
  EXPECT_TRUE(IsCloudCommand("assemble"));
  EXPECT_FALSE(IsCloudCommand("pair"));
  EXPECT_FALSE(IsCloudCommand(""));
}

}  // namespace
}  // namespace gtbench::registration
