#include "services/fusion/fuse_command.h"

#include <fstream>

#include <nlohmann/json.hpp>

#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "common/trajectory/formats.h"
#include "services/fusion/fusion_csv.h"

namespace gtbench::fusion {
namespace {

int64_t LatencyOf(const FuseOptions& options, const std::string& path) {
  const auto it = options.latency_ns.find(path);
  return it == options.latency_ns.end() ? 0 : it->second;
}

absl::Status WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return absl::InternalError(StrCat(path, ": cannot open for writing"));
  out << text;
  out.close();
  if (!out) return absl::InternalError(StrCat(path, ": write failed"));
  return absl::OkStatus();
}

nlohmann::json StatsJson(const ValidationStats& s) {
  return {{"count", s.count},
          {"linear_mean_mm", s.linear_mean_mm},
          {"linear_std_mm", s.linear_std_mm},
          {"angular_mean_deg", s.angular_mean_deg},
          {"angular_std_deg", s.angular_std_deg}};
}

}  // namespace

Trajectory FusedTrajectory(const FuseOutput& output) {
  Trajectory trajectory;
  trajectory.Reserve(output.poses.size(), /*with_stamps=*/true);
  for (size_t i = 0; i < output.poses.size(); ++i) {
    trajectory.stamps_ns.push_back(output.stamps_ns[i]);
    trajectory.positions.push_back(output.poses[i].t);
    trajectory.rotations.push_back(output.poses[i].R);
  }
  return trajectory;
}

PoseCovariances FusedCovariances(const FuseOutput& output) {
  return PoseCovariances{output.covariance_dim, output.covariances};
}

absl::StatusOr<FuseResult> RunFuse(const FuseOptions& options) {
  if (options.out_file.empty()) return absl::InvalidArgumentError("--out is required");
  FuseInputs inputs;
  for (const std::string& path : options.pose3_files) {
    GTB_ASSIGN_OR_RETURN(auto rows, ReadPose3Csv(path));
    inputs.pose3.push_back({path, std::move(rows), {}});
    inputs.pose3.back().clock.latency_ns = LatencyOf(options, path);
  }
  for (const std::string& path : options.pose6_files) {
    GTB_ASSIGN_OR_RETURN(auto rows, ReadPose6Csv(path));
    inputs.pose6.push_back({path, std::move(rows), {}});
    inputs.pose6.back().clock.latency_ns = LatencyOf(options, path);
  }
  for (const std::string& path : options.odometry_files) {
    GTB_ASSIGN_OR_RETURN(WheelOdometry odometry, ReadWheelCsv(path));
    inputs.wheels.push_back({path, odometry.geometry, std::move(odometry.rows), {}});
    inputs.wheels.back().clock.latency_ns = LatencyOf(options, path);
  }
  for (const std::string& path : options.twist_files) {
    GTB_ASSIGN_OR_RETURN(auto rows, ReadTwistCsv(path));
    inputs.twists.push_back({path, std::move(rows), {}});
    inputs.twists.back().clock.latency_ns = LatencyOf(options, path);
  }
  if (!options.validation_file.empty()) {
    GTB_ASSIGN_OR_RETURN(inputs.validation, ReadValidationCsv(options.validation_file));
  }
  if (!options.at_file.empty()) {
    GTB_ASSIGN_OR_RETURN(inputs.output_stamps_ns, ReadStampsFile(options.at_file));
  }
  FuseSettings settings = options.settings;
  settings.planar = options.planar;
  if (options.estimate_clocks) {
    GTB_RETURN_IF_ERROR(EstimateClocks(&inputs, settings, options.clock_estimation));
  }
  FuseResult result;
  GTB_ASSIGN_OR_RETURN(result.output, FuseSources(inputs, settings));

  const Trajectory trajectory = FusedTrajectory(result.output);
  result.trajectory_path = options.out_file;
  result.covariance_path = options.out_file + ".cov.csv";
  GTB_RETURN_IF_ERROR(WriteTrajectoryFile(result.trajectory_path, trajectory, TrajectoryFormat::kTum));
  GTB_RETURN_IF_ERROR(WriteText(result.covariance_path,
                                FormatCovarianceCsv(result.output.stamps_ns,
                                                    FusedCovariances(result.output))));
  return result;
}

std::string FuseReportJson(const FuseResult& result) {
  const FuseReport& report = result.output.report;
  nlohmann::json sources = nlohmann::json::array();
  for (const SourceReport& s : report.sources) {
    nlohmann::json j = {{"name", s.name},
                        {"kind", s.kind},
                        {"rows", s.rows},
                        {"rows_used", s.rows_used},
                        {"rows_gated", s.rows_gated},
                        {"clock_offset_ns", s.clock.offset_ns},
                        {"clock_drift_ppm", s.clock.drift_ppm},
                        {"latency_ns", s.clock.latency_ns},
                        {"nis_mean", s.nis_mean},
                        {"residual_rms", s.residual_rms}};
    if (s.validation) j["validation"] = StatsJson(*s.validation);
    sources.push_back(std::move(j));
  }
  nlohmann::json j = {{"trajectory", result.trajectory_path},
                      {"covariances", result.covariance_path},
                      {"poses", result.output.poses.size()},
                      {"output_stamps_skipped", report.output_stamps_skipped},
                      {"nodes", report.nodes},
                      {"bytes_per_node", report.bytes_per_node},
                      {"wheel_scale", report.wheel_scale_and_base.x()},
                      {"wheel_base_factor", report.wheel_scale_and_base.y()},
                      {"sources", std::move(sources)}};
  if (report.filter) j["filter"] = StatsJson(*report.filter);
  if (report.smoother) j["smoother"] = StatsJson(*report.smoother);
  return j.dump(2);
}

}  // namespace gtbench::fusion
