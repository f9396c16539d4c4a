// `gtbench register sequence`: read a sequence of scans (in order), take
// their initial poses from a trajectory file, from 3DTK .pose files beside
// .3d scans, or none, register each scan to the previous one and then the
// pairs that overlap, optimise the pose graph, and report both pose sets
// (the JSON contract below); optionally write the optimised poses.
#pragma once

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/registration/sequence_registration.h"

namespace gtbench::registration {

struct RegisterSequenceOptions {
  std::vector<std::string> scan_paths;  // --scan (repeat), in order
  std::string init_path;  // --init: TUM/KITTI/EuRoC trajectory, one pose per scan
  bool init_3dtk = false;  // --init-3dtk: <scan stem>.pose beside each .3d scan
  std::string method = "gicp";
  std::vector<double> max_corr_dist_m = {1.0};
  int max_iterations = 64;
  double voxel_m = 0;
  double pair_distance_m = 0;  // --pair-distance: 0, the complete graph
  double min_fitness = 0.3;
  int threads = 1;
  std::string out_path;  // --out: the optimised poses as a KITTI file
};

struct RegisterSequenceReport {
  SequenceResult result;
  std::vector<size_t> points;  // per scan, after the voxel grid
  double seconds = 0;          // registration and optimisation; reading excluded
};

// INVALID_ARGUMENT naming the flag or file: fewer than two scans, an init
// with another pose count, both inits, a bad method or voxel.
absl::StatusOr<RegisterSequenceReport> RegisterSequenceFiles(const RegisterSequenceOptions& options);

// {"scans", "points": [...], "seconds", "edges": [{"i", "j",
//  "residual_sequential", "residual_optimized"}],
//  "sequential": [4x4 ...], "optimized": [4x4 ...]} (T_world_scan, row-major rows).
std::string RegisterSequenceReportToJson(const RegisterSequenceReport& report);

}  // namespace gtbench::registration
