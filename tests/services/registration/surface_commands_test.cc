// The reconstruct command and filter's --mls step as command lines: their
// JSON, exit code 2 for every bad flag and 3 for rejected input, and no
// output file on either.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/pointcloud/formats.h"
#include "services/registration/cloud_commands.h"
#include "services/registration/reconstruct_command.h"
#include "tests/support/test_data.h"
#include "tests/support/scratch_dir.h"

namespace gtbench::registration {
namespace {

namespace fs = std::filesystem;

class SurfaceCommandsTest : public gtbench::testing::ScratchDirTest {
 protected:
  // `gtbench reconstruct <args...>` in process.
  int Reconstruct(std::vector<std::string> args) {
    args.insert(args.begin(), "reconstruct");
    return Call(args, &RunReconstructCommandLine);
  }
  // `gtbench filter <args...>` in process (argv[1] is the command name there).
  int Filter(std::vector<std::string> args) {
    args.insert(args.begin(), {"gtbench", "filter"});
    return Call(args, &RunCloudCommandLine);
  }

  std::string out_;
  std::string err_;

 private:
  int Call(const std::vector<std::string>& args,
           int (*run)(int, const char* const*, std::ostream&, std::ostream&)) {
    std::vector<const char*> argv;
    for (const std::string& a : args) argv.push_back(a.c_str());
    std::ostringstream out, err;
    const int code = run(static_cast<int>(argv.size()), argv.data(), out, err);
    out_ = out.str();
    err_ = err.str();
    return code;
  }
};

// A ball of radius 1 at the origin, Fibonacci lattice, no normals.
PointCloud Ball(int n) {
  PointCloud cloud;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1 - 2 * (i + 0.5) / n;
    const double r = std::sqrt(1 - z * z);
    cloud.points.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  return cloud;
}

TEST_F(SurfaceCommandsTest, ReconstructWritesAMeshAndReportsIt) {
  ASSERT_TRUE(WritePlyBinary(Ball(3000), Path("ball.ply")).ok());
  ASSERT_EQ(Reconstruct({"--cloud", Path("ball.ply"), "--out", Path("ball_mesh.ply"), "--depth",
                         "5", "--viewpoint", "0,0,0", "--json"}),
            0)
      << err_;
  const nlohmann::json j = nlohmann::json::parse(out_);
  EXPECT_EQ(j["cloud"], Path("ball.ply"));
  EXPECT_EQ(j["out"], Path("ball_mesh.ply"));
  EXPECT_EQ(j["input_points"], 3000);
  EXPECT_EQ(j["points"], 3000);
  EXPECT_EQ(j["normals"], "estimated");
  EXPECT_EQ(j["depth"], 5);
  EXPECT_EQ(j["point_weight"], 4.0);
  EXPECT_GT(j["faces"].get<int>(), 100);
  EXPECT_GT(j["vertices"].get<int>(), 50);
  EXPECT_TRUE(j["seconds"].is_number());
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(j["bbox_min"][a].get<double>(), -1.0, 0.05) << a;
    EXPECT_NEAR(j["bbox_max"][a].get<double>(), 1.0, 0.05) << a;
  }
  // The file holds what the JSON says: our reader counts its vertices.
  const absl::StatusOr<PointCloud> vertices = ReadPointCloudFile(Path("ball_mesh.ply"));
  ASSERT_TRUE(vertices.ok()) << vertices.status();
  EXPECT_EQ(static_cast<int>(vertices->size()), j["vertices"].get<int>());
  EXPECT_FALSE(fs::exists(Path("ball_mesh.ply.part")));

  // --voxel thins first; the mesh is the same ball.
  ASSERT_EQ(Reconstruct({"--cloud", Path("ball.ply"), "--out", Path("thin.ply"), "--depth", "5",
                         "--voxel", "0.2"}),
            0)
      << err_;
  const nlohmann::json thin = nlohmann::json::parse(out_);
  EXPECT_EQ(thin["input_points"], 3000);
  EXPECT_LT(thin["points"].get<int>(), 3000);
  EXPECT_EQ(thin["voxel_m"], 0.2);
}

TEST_F(SurfaceCommandsTest, ReconstructUsageErrorsAreExit2AndWriteNothing) {
  ASSERT_TRUE(WritePlyBinary(Ball(500), Path("ball.ply")).ok());
  const std::string out = Path("mesh.ply");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--depth", "13"}, "--depth"},
      {{"--depth", "0"}, "--depth"},
      {{"--depth", "7.5"}, "--depth"},
      {{"--depth", "deep"}, "--depth"},
      {{"--point-weight", "nan"}, "--point-weight"},
      {{"--point-weight", "-1"}, "--point-weight"},
      {{"--samples-per-node", "0"}, "--samples-per-node"},
      {{"--normals-k", "2"}, "--normals-k"},
      {{"--viewpoint", "1,2"}, "--viewpoint"},
      {{"--viewpoint", "1,2,inf"}, "--viewpoint"},
      {{"--voxel", "-0.1"}, "--voxel"},
      {{"--threads", "0"}, "--threads"},
  };
  for (const auto& [flags, named] : cases) {
    std::vector<std::string> args = {"--cloud", Path("ball.ply"), "--out", out};
    args.insert(args.end(), flags.begin(), flags.end());
    EXPECT_EQ(Reconstruct(args), 2) << flags[0] << " " << flags[1];
    EXPECT_EQ(err_.rfind("gtbench reconstruct: ", 0), 0u) << err_;
    EXPECT_NE(err_.find(named), std::string::npos) << err_;
    EXPECT_EQ(std::count(err_.begin(), err_.end(), '\n'), 1) << err_;
    EXPECT_FALSE(fs::exists(out));
  }
  EXPECT_EQ(Reconstruct({"--cloud", Path("ball.ply"), "--out", Path("mesh.obj")}), 2);
  EXPECT_NE(err_.find("--out"), std::string::npos) << err_;
  EXPECT_EQ(Reconstruct({"--out", out}), 2);  // --cloud is required
  EXPECT_EQ(Reconstruct({"--cloud", Path("ball.ply")}), 2);
  EXPECT_EQ(Reconstruct({"--cloud", Path("ball.ply"), "--out", out, "--bogus"}), 2);
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(SurfaceCommandsTest, ReconstructRejectedInputIsExit3AndWritesNothing) {
  const std::string out = Path("mesh.ply");
  EXPECT_EQ(Reconstruct({"--cloud", Path("missing.ply"), "--out", out}), 3);
  EXPECT_NE(err_.find("missing.ply"), std::string::npos) << err_;
  { std::ofstream(Path("two.csv")) << "x,y,z\n0,0,0\n1,0,0\n"; }
  EXPECT_EQ(Reconstruct({"--cloud", Path("two.csv"), "--out", out}), 3);
  EXPECT_NE(err_.find("two.csv"), std::string::npos) << err_;
  EXPECT_NE(err_.find("at least 3 points"), std::string::npos) << err_;
  { std::ofstream(Path("nan.csv")) << "x,y,z\n0,0,0\n1,nan,0\n0,1,0\n"; }
  EXPECT_EQ(Reconstruct({"--cloud", Path("nan.csv"), "--out", out}), 3);
  EXPECT_NE(err_.find("nan.csv"), std::string::npos) << err_;
  { std::ofstream(Path("same.csv")) << "x,y,z\n1,1,1\n1,1,1\n1,1,1\n1,1,1\n"; }
  EXPECT_EQ(Reconstruct({"--cloud", Path("same.csv"), "--out", out}), 3);
  EXPECT_NE(err_.find("coincide"), std::string::npos) << err_;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".part"));
}

TEST_F(SurfaceCommandsTest, ReconstructsTheStanfordBunny) {
  GTB_REQUIRE_SHARED_DATA("scans/pcl_test/bunny.pcd");
  const std::string bunny = gtbench::testing::SharedDataPath("scans/pcl_test/bunny.pcd").string();
  const absl::StatusOr<PointCloud> cloud = ReadPointCloudFile(bunny);
  ASSERT_TRUE(cloud.ok()) << cloud.status();
  Eigen::Vector3d min = cloud->points[0], max = min, centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : cloud->points) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
    centroid += p;
  }
  centroid /= static_cast<double>(cloud->size());
  // The model is all round, so no outside viewpoint sees every face; the
  // body is near star-shaped about its centroid, so normals towards it are
  // consistently inward.
  std::ostringstream viewpoint;
  viewpoint.precision(17);
  viewpoint << centroid.x() << "," << centroid.y() << "," << centroid.z();
  ASSERT_EQ(Reconstruct({"--cloud", bunny, "--out", Path("bunny.ply"), "--depth", "7",
                         "--normals-k", "10", "--viewpoint", viewpoint.str(), "--json"}),
            0)
      << err_;
  const nlohmann::json j = nlohmann::json::parse(out_);
  EXPECT_EQ(j["input_points"], cloud->size());
  EXPECT_GT(j["faces"].get<int>(), 500);
  // The surface passes through the points: each lies near a mesh vertex.
  // Depth 7 over 1.1 x the 0.155 m box: cells of 1.3 mm.
  const absl::StatusOr<PointCloud> mesh = ReadPointCloudFile(Path("bunny.ply"));
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  std::vector<double> nearest;
  for (const Eigen::Vector3d& p : cloud->points) {
    double best = INFINITY;
    for (const Eigen::Vector3d& v : mesh->points) best = std::min(best, (v - p).squaredNorm());
    nearest.push_back(std::sqrt(best));
  }
  std::sort(nearest.begin(), nearest.end());
  const double median = nearest[nearest.size() / 2];
  const double p95 = nearest[nearest.size() * 95 / 100];
  // Poisson also closes the open bottom, so its box may grow beyond the
  // points' (measured: 16 mm down in z), never shrink much.
  const double extent = (max - min).maxCoeff();
  for (int a = 0; a < 3; ++a) {
    EXPECT_LT(j["bbox_min"][a].get<double>(), min[a] + 0.02 * extent) << a;
    EXPECT_GT(j["bbox_max"][a].get<double>(), max[a] - 0.02 * extent) << a;
  }
  // Measured: median 2.3 mm, max 5.1 mm (1.5 % and 3.3 % of the extent).
  EXPECT_LT(median, 0.02 * extent);
  EXPECT_LT(nearest.back(), 0.05 * extent);
  std::cerr << "bunny: point to nearest vertex median " << median << " m, p95 " << p95 << " m, max "
            << nearest.back() << " m\n";
  std::cerr << "bunny: " << cloud->size() << " points -> " << j["vertices"] << " vertices, "
            << j["faces"] << " faces in " << j["seconds"] << " s\n";
}

TEST_F(SurfaceCommandsTest, FilterMlsStepSmoothsAndReportsItsParameters) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.01);
  PointCloud plane;
  for (int i = 0; i < 30; ++i) {
    for (int j = 0; j < 30; ++j) plane.points.emplace_back(0.05 * i, 0.05 * j, 1.0 + noise(rng));
  }
  ASSERT_TRUE(WritePlyBinary(plane, Path("plane.ply")).ok());
  ASSERT_EQ(Filter({"--cloud", Path("plane.ply"), "--out", Path("smooth.ply"), "--voxel", "0.01",
                    "--mls", "0.25", "--mls-order", "1", "--json"}),
            0)
      << err_;
  const nlohmann::json j = nlohmann::json::parse(out_);
  ASSERT_EQ(j["steps"].size(), 2u);
  EXPECT_EQ(j["steps"][0]["filter"], "voxel");
  EXPECT_EQ(j["steps"][1]["filter"], "mls");
  EXPECT_EQ(j["steps"][1]["params"], nlohmann::json({{"radius_m", 0.25}, {"order", 1}}));
  EXPECT_EQ(j["steps"][1]["points_before"], 900);
  EXPECT_EQ(j["steps"][1]["points_after"], 900);
  const absl::StatusOr<PointCloud> smooth = ReadPointCloudFile(Path("smooth.ply"));
  ASSERT_TRUE(smooth.ok()) << smooth.status();
  ASSERT_TRUE(smooth->has_normals());  // MLS normals are written with the points
  double before = 0, after = 0;
  for (const Eigen::Vector3d& p : plane.points) before += (p.z() - 1) * (p.z() - 1);
  for (const Eigen::Vector3d& p : smooth->points) after += (p.z() - 1) * (p.z() - 1);
  EXPECT_LT(after, before / 4) << before << " -> " << after;  // sums over 900 points each

  // Default order 2, placed first when it comes first.
  ASSERT_EQ(Filter({"--cloud", Path("plane.ply"), "--out", Path("s2.pcd"), "--mls", "0.25",
                    "--voxel", "0.01"}),
            0)
      << err_;
  const nlohmann::json k = nlohmann::json::parse(out_);
  EXPECT_EQ(k["steps"][0]["filter"], "mls");
  EXPECT_EQ(k["steps"][0]["params"]["order"], 2);
}

TEST_F(SurfaceCommandsTest, FilterMlsUsageErrorsAreExit2) {
  ASSERT_TRUE(WritePlyBinary(Ball(100), Path("ball.ply")).ok());
  const std::string out = Path("o.ply");
  for (const std::vector<std::string>& flags : {std::vector<std::string>{"--mls", "0"},
                                                {"--mls", "-1"},
                                                {"--mls", "nan"},
                                                {"--mls", "0.1", "--mls-order", "6"},
                                                {"--mls", "0.1", "--mls-order", "1.5"},
                                                {"--mls", "0.1", "--mls-order", "-1"},
                                                {"--mls-order", "2"}}) {
    std::vector<std::string> args = {"--cloud", Path("ball.ply"), "--out", out};
    args.insert(args.end(), flags.begin(), flags.end());
    EXPECT_EQ(Filter(args), 2) << flags[0] << " " << flags[1];
    EXPECT_EQ(err_.rfind("gtbench filter: --mls", 0), 0u) << err_;
    EXPECT_FALSE(fs::exists(out));
  }
  // A radius far below the spacing: no point has 3 neighbours -> exit 3, named.
  EXPECT_EQ(Filter({"--cloud", Path("ball.ply"), "--out", out, "--mls", "0.001"}), 3);
  EXPECT_NE(err_.find("mls"), std::string::npos) << err_;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace gtbench::registration
