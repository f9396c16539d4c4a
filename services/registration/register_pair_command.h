// `gtbench register pair`: read two clouds, optionally voxel-filter them,
// optionally align globally, run ICP / point-to-plane / GICP, and report
// the result as the CLI's JSON contract. The CLI parses flags into
// RegisterPairOptions and prints the string; nothing here exits or prints.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include <Eigen/Core>

#include "services/registration/registration.h"

namespace gtbench::registration {

struct RegisterPairOptions {
  std::string source_path;  // --source
  std::string target_path;  // --target
  std::string init_path;    // --init, empty: identity (or the global result)
  std::string method = "gicp";                  // --method icp|plane|gicp
  std::vector<double> max_corr_dist_m = {1.0};  // --max-corr D[,D...], phases
  int max_iterations = 64;                      // --max-iterations, per phase
  double voxel_m = 0;                           // --voxel, 0: no voxel grid
  bool global = false;                          // --global: FPFH + RANSAC first
  int threads = 1;                              // --threads
};

struct RegisterPairReport {
  IcpResult result;
  bool global_found = false;  // the global search seeded the ICP
  double seconds = 0;  // voxel grid, features, global and ICP; reading excluded
  size_t source_points = 0;  // after the voxel grid
  size_t target_points = 0;
};

// "icp" | "plane" | "gicp".
absl::StatusOr<RegistrationMethod> ParseMethod(std::string_view name);

// "2.5,1.0" -> {2.5, 1.0}; every entry a positive number.
absl::StatusOr<std::vector<double>> ParseDistanceSchedule(std::string_view text);

// 16 numbers, row-major, separated by whitespace and/or commas, forming a
// rigid transform (orthonormal rotation within 1e-6, det +1, last row 0 0 0 1).
absl::StatusOr<Eigen::Matrix4d> ParseInitTransform(std::string_view content,
                                                   std::string_view name);

absl::StatusOr<RegisterPairReport> RegisterPair(const RegisterPairOptions& options);

// The pair path the command and the service share, on clouds already read.
struct PairSettings {
  IcpOptions icp;
  double voxel_m = 0;   // 0: no voxel grid
  bool global = false;  // FPFH + RANSAC seeds the ICP (replacing T_init when found)
};
absl::StatusOr<RegisterPairReport> RegisterClouds(PointCloud source, PointCloud target,
                                                  Eigen::Matrix4d T_init,
                                                  const PairSettings& settings);

// The contract: {"transform": [[4],[4],[4],[4]], "converged", "iterations",
// "fitness", "inlier_rmse", "seconds", "source_points", "target_points"}.
std::string RegisterPairReportToJson(const RegisterPairReport& report);

// RegisterPair then RegisterPairReportToJson.
absl::StatusOr<std::string> RunRegisterPair(const RegisterPairOptions& options);

}  // namespace gtbench::registration
