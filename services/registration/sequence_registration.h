// Sequence registration: each scan registered to the previous one (the
// first anchored at its initial pose), then every pair whose scans lie
// within `pair_distance_m` (all pairs when 0) registered too and the pose
// graph optimised over them, so the loop error is spread over the scans.
#pragma once

#include <functional>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include <Eigen/Core>

#include "common/pointcloud/point_cloud.h"
#include "services/registration/pose_graph.h"
#include "services/registration/registration.h"

namespace gtbench::registration {

struct SequenceOptions {
  IcpOptions icp;
  double pair_distance_m = 0;  // 0: the complete graph
  // A consecutive pair below it fails the sequence; other pairs below it
  // are left out of the graph.
  double min_fitness = 0.3;
  // Called before each pair with the share of the pairs done (the loop
  // pairs' count is known only after the sequential pass, so each pass is
  // half); a non-OK answer stops the run with it (a cancelled operation).
  std::function<absl::Status(double done, std::string_view stage)> progress;
};

// One registered pair, target i and source j, as its ICP ended.
struct PairOutcome {
  size_t i = 0;
  size_t j = 0;
  bool consecutive = false;
  Eigen::Matrix4d T_i_j = Eigen::Matrix4d::Identity();
  bool converged = false;
  int iterations = 0;
  double fitness = 0;
  double inlier_rmse = 0;
  bool used = false;  // an edge of the graph
};

struct SequenceResult {
  std::vector<Eigen::Matrix4d> sequential;  // T_world_scan, chained pairwise
  std::vector<Eigen::Matrix4d> optimized;   // after the pose graph
  std::vector<PoseEdge> edges;              // consecutive first
  std::vector<PairOutcome> pairs;           // every pair tried, consecutive first
};

// `T_world_scan_init` (odometry, GT, or identities) seeds each pair's ICP.
// Each scan takes part in several pairs, so what the method needs of it
// (point-to-plane: normals; GICP: covariances) is estimated once, here, on
// the scans taken by value, when they lack it; the answers are those of
// estimating it per pair.
absl::StatusOr<SequenceResult> RegisterSequence(std::vector<PointCloud> scans,
                                                const std::vector<Eigen::Matrix4d>& T_world_scan_init,
                                                const SequenceOptions& options);

}  // namespace gtbench::registration
