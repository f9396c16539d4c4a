#include "services/registration/register_sequence_command.h"

#include <chrono>
#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "common/pointcloud/formats.h"
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "common/trajectory/formats.h"
#include "services/registration/filters.h"
#include "services/registration/pose_graph.h"
#include "services/registration/register_pair_command.h"

namespace gtbench::registration {
namespace {

absl::StatusOr<std::vector<Eigen::Matrix4d>> InitialPoses(const RegisterSequenceOptions& o) {
  const size_t n = o.scan_paths.size();
  std::vector<Eigen::Matrix4d> poses(n, Eigen::Matrix4d::Identity());
  if (!o.init_path.empty()) {
    GTB_ASSIGN_OR_RETURN(const Trajectory init,
                         ReadTrajectoryFile(o.init_path, TrajectoryFormat::kAuto, {}));
    if (init.size() != n) {
      return absl::InvalidArgumentError(StrCat("--init ", o.init_path, ": ", init.size(),
                                               " poses for ", n, " scans (one per scan)"));
    }
    for (size_t i = 0; i < n; ++i) poses[i] = init.Pose(i).matrix();
  }
  if (o.init_3dtk) {
    for (size_t i = 0; i < n; ++i) {
      const std::filesystem::path pose_path =
          std::filesystem::path(o.scan_paths[i]).replace_extension(".pose");
      GTB_ASSIGN_OR_RETURN(const std::string text, ReadFileBytes(pose_path));
      GTB_ASSIGN_OR_RETURN(const Eigen::Matrix4d T, ParseThreeDtkPose(text, pose_path.string()));
      poses[i] = ThreeDtkPoseToRightHanded(T);
    }
  }
  return poses;
}

nlohmann::json Matrix(const Eigen::Matrix4d& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c) row.push_back(T(r, c));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

absl::StatusOr<RegisterSequenceReport> RegisterSequenceFiles(const RegisterSequenceOptions& o) {
  if (o.scan_paths.size() < 2) {
    return absl::InvalidArgumentError("--scan: a sequence needs at least two scans");
  }
  if (!o.init_path.empty() && o.init_3dtk) {
    return absl::InvalidArgumentError("--init and --init-3dtk: give one of them");
  }
  GTB_ASSIGN_OR_RETURN(const RegistrationMethod method, ParseMethod(o.method));
  if (o.threads < 1) return absl::InvalidArgumentError("--threads must be >= 1");
  if (!(o.voxel_m >= 0) || !std::isfinite(o.voxel_m)) {
    return absl::InvalidArgumentError("--voxel must be >= 0");
  }
  if (!(o.pair_distance_m >= 0) || !std::isfinite(o.pair_distance_m)) {
    return absl::InvalidArgumentError("--pair-distance must be >= 0");
  }
  GTB_ASSIGN_OR_RETURN(const std::vector<Eigen::Matrix4d> init, InitialPoses(o));
  std::vector<PointCloud> scans;
  for (const std::string& path : o.scan_paths) {
    GTB_ASSIGN_OR_RETURN(PointCloud scan, ReadPointCloudFile(path));
    // 3DTK scans are left-handed centimetres, like their poses.
    if (std::filesystem::path(path).extension() == ".3d") {
      scan = ThreeDtkCloudToRightHanded(scan);
    }
    scans.push_back(std::move(scan));
  }

  RegisterSequenceReport report;
  const auto start = std::chrono::steady_clock::now();
  for (PointCloud& scan : scans) {
    if (o.voxel_m > 0) {
      GTB_ASSIGN_OR_RETURN(scan, VoxelGridDownsample(scan, o.voxel_m));
    }
    scan.normals.clear();  // estimated again at the resolution registered with
    report.points.push_back(scan.size());
  }
  SequenceOptions options;
  options.icp.method = method;
  options.icp.max_corr_dist_m = o.max_corr_dist_m;
  options.icp.max_iterations = o.max_iterations;
  options.icp.threads = o.threads;
  options.pair_distance_m = o.pair_distance_m;
  options.min_fitness = o.min_fitness;
  GTB_ASSIGN_OR_RETURN(report.result, RegisterSequence(std::move(scans), init, options));
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!o.out_path.empty()) {
    Trajectory out;
    for (const Eigen::Matrix4d& T : report.result.optimized) {
      out.positions.push_back(T.topRightCorner<3, 1>());
      out.rotations.push_back(T.topLeftCorner<3, 3>());
    }
    GTB_RETURN_IF_ERROR(WriteTrajectoryFile(o.out_path, out, TrajectoryFormat::kKitti));
  }
  return report;
}

std::string RegisterSequenceReportToJson(const RegisterSequenceReport& report) {
  nlohmann::json out;
  out["scans"] = report.points.size();
  out["points"] = report.points;
  out["seconds"] = report.seconds;
  nlohmann::json edges = nlohmann::json::array();
  // How far each edge's measurement is from the poses, before and after the
  // optimisation (|Log(T_i_j^-1 T_i^-1 T_j)|): the loop closing shows here.
  for (const PoseEdge& e : report.result.edges) {
    edges.push_back({{"i", e.i},
                     {"j", e.j},
                     {"residual_sequential", EdgeResidual(report.result.sequential, e).norm()},
                     {"residual_optimized", EdgeResidual(report.result.optimized, e).norm()}});
  }
  out["edges"] = edges;
  // Every pair tried (those below min_fitness are not edges), as the
  // server's per-pair report gives them.
  nlohmann::json pairs = nlohmann::json::array();
  for (const PairOutcome& p : report.result.pairs) {
    pairs.push_back({{"i", p.i},
                     {"j", p.j},
                     {"consecutive", p.consecutive},
                     {"converged", p.converged},
                     {"iterations", p.iterations},
                     {"fitness", p.fitness},
                     {"inlier_rmse", p.inlier_rmse},
                     {"used", p.used}});
  }
  out["pairs"] = pairs;
  nlohmann::json sequential = nlohmann::json::array(), optimized = nlohmann::json::array();
  for (const auto& T : report.result.sequential) sequential.push_back(Matrix(T));
  for (const auto& T : report.result.optimized) optimized.push_back(Matrix(T));
  out["sequential"] = sequential;
  out["optimized"] = optimized;
  return out.dump(2);
}

}  // namespace gtbench::registration
