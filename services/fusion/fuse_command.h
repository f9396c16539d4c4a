// `gtbench fuse`: reads the source files, fuses them, writes the trajectory
// (TUM, exact stamps) and its covariances beside it, and reports. The CLI
// fills FuseOptions from its flags and prints FuseReportJson.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/fusion/clock_estimation.h"
#include "common/trajectory/pose_covariances.h"
#include "common/trajectory/trajectory.h"
#include "services/fusion/fuse.h"

namespace gtbench::fusion {

struct FuseOptions {
  std::vector<std::string> pose3_files;    // --pose3 (repeatable)
  std::vector<std::string> pose6_files;    // --pose6
  std::vector<std::string> odometry_files; // --odometry: wheel ticks
  std::vector<std::string> twist_files;    // --twist
  std::string validation_file;             // --validation (optional)
  std::string at_file;                     // --at (optional)
  std::string out_file;                    // --out: TUM; covariances go to <out>.cov.csv
  bool planar = false;                     // --planar
  bool estimate_clocks = false;            // --estimate-clocks
  // Latency per input file path (ns); files not named have none.
  std::map<std::string, int64_t> latency_ns;
  FuseSettings settings;                   // `planar` above overrides settings.planar
  ClockEstimationOptions clock_estimation;
};

struct FuseResult {
  FuseOutput output;
  std::string trajectory_path;
  std::string covariance_path;
};

// INVALID_ARGUMENT naming file and line for bad input, FAILED_PRECONDITION
// without any pose source, INTERNAL when an output cannot be written.
absl::StatusOr<FuseResult> RunFuse(const FuseOptions& options);

// {"sources": [{"name", "kind", "rows", "rows_used", "rows_gated",
// "clock_offset_ns", "clock_drift_ppm", "latency_ns", "nis_mean",
// "residual_rms", "validation": {...}}], "filter": {...}, "smoother": {...},
// "nodes", "bytes_per_node", "wheel_scale", "wheel_base_factor", ...};
// validation objects hold count, linear_mean_mm, linear_std_mm,
// angular_mean_deg, angular_std_deg.
std::string FuseReportJson(const FuseResult& result);

// The fused poses as a trajectory (stamps exact).
Trajectory FusedTrajectory(const FuseOutput& output);

// The fused covariances in the form GT versions keep them (and the
// `<out>.cov.csv` file, common/trajectory/pose_covariances.h, is written).
PoseCovariances FusedCovariances(const FuseOutput& output);

}  // namespace gtbench::fusion
