#include "services/registration/register_pair_command.h"

#include <chrono>
#include <cmath>

#include <nlohmann/json.hpp>

#include "common/pointcloud/formats.h"
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "common/text/text_fields.h"
#include "services/registration/filters.h"
#include "services/registration/global_registration.h"

namespace gtbench::registration {
namespace {

// Numbers separated by whitespace and commas, the error naming the flag.
absl::StatusOr<std::vector<double>> ParseNumbers(std::string_view text, std::string_view name) {
  auto values = text::ParseNumberList(text);
  if (!values.ok()) return absl::InvalidArgumentError(StrCat(name, ": ", values.status().message()));
  return values;
}

}  // namespace

absl::StatusOr<RegistrationMethod> ParseMethod(std::string_view name) {
  if (name == "icp") return RegistrationMethod::kPointToPoint;
  if (name == "plane") return RegistrationMethod::kPointToPlane;
  if (name == "gicp") return RegistrationMethod::kGicp;
  return absl::InvalidArgumentError(
      StrCat("--method: \"", name, "\" is not one of icp, plane, gicp"));
}

absl::StatusOr<std::vector<double>> ParseDistanceSchedule(std::string_view text) {
  GTB_ASSIGN_OR_RETURN(std::vector<double> values, ParseNumbers(text, "--max-corr"));
  if (values.empty()) return absl::InvalidArgumentError("--max-corr: no distance given");
  for (double v : values) {
    if (!(v > 0)) {
      return absl::InvalidArgumentError(StrCat("--max-corr: distance ", v, " is not positive"));
    }
  }
  return values;
}

absl::StatusOr<Eigen::Matrix4d> ParseInitTransform(std::string_view content,
                                                   std::string_view name) {
  GTB_ASSIGN_OR_RETURN(const std::vector<double> values, ParseNumbers(content, name));
  if (values.size() != 16) {
    return absl::InvalidArgumentError(
        StrCat(name, ": expected 16 numbers (a 4x4 matrix, row-major), found ", values.size()));
  }
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) T(r, c) = values[4 * r + c];
  }
  const absl::Status rigid = CheckRigidTransform(T, 1e-6);
  if (!rigid.ok()) {
    return absl::InvalidArgumentError(
        StrCat(name, ": not a rigid transform: ", rigid.message()));
  }
  return T;
}

absl::StatusOr<RegisterPairReport> RegisterPair(const RegisterPairOptions& options) {
  GTB_ASSIGN_OR_RETURN(const RegistrationMethod method, ParseMethod(options.method));
  if (options.threads < 1) return absl::InvalidArgumentError("--threads must be >= 1");
  if (options.voxel_m < 0 || !std::isfinite(options.voxel_m)) {
    return absl::InvalidArgumentError("--voxel must be >= 0");
  }
  Eigen::Matrix4d T_init = Eigen::Matrix4d::Identity();
  if (!options.init_path.empty()) {
    GTB_ASSIGN_OR_RETURN(const std::string bytes, ReadFileBytes(options.init_path));
    GTB_ASSIGN_OR_RETURN(T_init, ParseInitTransform(bytes, options.init_path));
  }
  GTB_ASSIGN_OR_RETURN(PointCloud source, ReadPointCloudFile(options.source_path));
  GTB_ASSIGN_OR_RETURN(PointCloud target, ReadPointCloudFile(options.target_path));
  PairSettings settings;
  settings.icp.method = method;
  settings.icp.max_corr_dist_m = options.max_corr_dist_m;
  settings.icp.max_iterations = options.max_iterations;
  settings.icp.threads = options.threads;
  settings.voxel_m = options.voxel_m;
  settings.global = options.global;
  return RegisterClouds(std::move(source), std::move(target), T_init, settings);
}

absl::StatusOr<RegisterPairReport> RegisterClouds(PointCloud source, PointCloud target,
                                                  Eigen::Matrix4d T_init,
                                                  const PairSettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  if (settings.voxel_m > 0) {
    GTB_ASSIGN_OR_RETURN(source, VoxelGridDownsample(source, settings.voxel_m));
    GTB_ASSIGN_OR_RETURN(target, VoxelGridDownsample(target, settings.voxel_m));
  }
  // Normals read from a file were estimated on the full cloud; estimate
  // them again at the resolution we register with.
  source.normals.clear();
  target.normals.clear();
  RegisterPairReport report;
  if (settings.global) {
    GlobalOptions global;
    global.threads = settings.icp.threads;
    GTB_ASSIGN_OR_RETURN(const GlobalResult found, AlignGlobal(source, target, global));
    // An --init is a prior the global search replaces when it finds one.
    if (found.found) T_init = found.T_target_source;
    report.global_found = found.found;
  }
  GTB_ASSIGN_OR_RETURN(report.result, Align(source, target, T_init, settings.icp));
  report.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report.source_points = source.size();
  report.target_points = target.size();
  return report;
}

std::string RegisterPairReportToJson(const RegisterPairReport& report) {
  nlohmann::json transform = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c) row.push_back(report.result.T_target_source(r, c));
    transform.push_back(row);
  }
  nlohmann::json out;
  out["transform"] = transform;
  out["converged"] = report.result.converged;
  out["iterations"] = report.result.iterations;
  out["fitness"] = report.result.fitness;
  out["inlier_rmse"] = report.result.inlier_rmse;
  out["seconds"] = report.seconds;
  out["source_points"] = report.source_points;
  out["target_points"] = report.target_points;
  return out.dump();
}

absl::StatusOr<std::string> RunRegisterPair(const RegisterPairOptions& options) {
  try {
    GTB_ASSIGN_OR_RETURN(const RegisterPairReport report, RegisterPair(options));
    return RegisterPairReportToJson(report);
  } catch (const std::exception& e) {
    return absl::InternalError(StrCat("register pair: ", e.what()));
  }
}

}  // namespace gtbench::registration
