// The offline cloud commands beside `register pair`, with its conventions
// (flags, one JSON object on stdout, an error line and exit code otherwise):
//   gtbench cloud-stats --cloud FILE [--voxel V] [--bins N] [--m M] [--r R] --json
//   gtbench filter --cloud FILE --out FILE.{ply,pcd} [steps in order] [--per-axis] --json
//       (steps: --voxel --crop-min/max --range-min/max --sor --iqr --tau --chi2 --mls)
//   gtbench assemble --face FILE:ANGLE_DEG [...] --table-center x,y,z
//       [--voxel V] [--out FILE.{ply,pcd}] --json
// Exit codes as gtbench's: 0 ok, 2 usage (bad flag or value: nothing is read
// or written), 3 an input was rejected (nothing is written).
#pragma once

#include <cmath>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include <Eigen/Core>

#include "services/registration/cloud_entropy.h"
#include "services/registration/rotating_table.h"
#include "services/registration/statistical_filters.h"

namespace gtbench::registration {

struct CloudStatsOptions {
  std::string cloud_path;       // --cloud
  CloudEntropyOptions entropy;  // --voxel --bins --m --r
};

enum class FilterKind { kVoxel, kCrop, kRange, kSor, kIqr, kTau, kChi2, kMls };

// One step of `filter`. Which fields are used depends on kind: voxel (a =
// leaf m), crop (box_min / box_max, inclusive), range (a = min m, b = max m),
// sor (k, b = stddev multiplier), iqr (a = fence factor), tau (a = alpha),
// chi2 (a = probability), mls (a = search radius m, k = polynomial order).
struct FilterStep {
  FilterKind kind = FilterKind::kVoxel;
  double a = 0;
  double b = 0;
  int k = 0;
  Eigen::Vector3d box_min = Eigen::Vector3d::Constant(-INFINITY);
  Eigen::Vector3d box_max = Eigen::Vector3d::Constant(INFINITY);
};

struct FilterCommandOptions {
  std::string cloud_path;                // --cloud
  std::string out_path;                  // --out, .ply or .pcd
  std::vector<FilterStep> steps;         // in command-line order
  FilterAxes axes = FilterAxes::kJoint;  // --per-axis: kPerAxis for iqr, tau, chi2
  CloudEntropyOptions entropy;           // defaults; the grid is fixed on the input cloud
};

struct AssembleOptions {
  std::vector<FaceSpec> faces;  // --face FILE:ANGLE_DEG, repeated
  Eigen::Vector3d table_center_scanner = Eigen::Vector3d::Zero();  // --table-center
  double voxel_m = 0;                                              // --voxel, 0: none
  std::string out_path;                                            // --out, empty: report only
};

// "1,2.5,-3" -> (1, 2.5, -3): exactly three finite numbers.
absl::StatusOr<Eigen::Vector3d> ParseVector3(std::string_view text, std::string_view flag);

// The usage checks, before any file is read: INVALID_ARGUMENT naming the flag.
absl::Status ValidateCloudStatsOptions(const CloudStatsOptions& options);
absl::Status ValidateFilterOptions(const FilterCommandOptions& options);
absl::Status ValidateAssembleOptions(const AssembleOptions& options);

// Each validates, reads, computes, writes --out last (only on success) and
// returns the JSON object (contracts in services/registration/README.md).
absl::StatusOr<std::string> RunCloudStats(const CloudStatsOptions& options);
absl::StatusOr<std::string> RunFilter(const FilterCommandOptions& options);
absl::StatusOr<std::string> RunAssemble(const AssembleOptions& options);

// "cloud-stats", "filter" or "assemble".
bool IsCloudCommand(std::string_view name);

// argv[1] is the command name; parses the flags (CLI11), prints the JSON to
// `out` or "gtbench <command>: <message>" to `err`, returns the exit code.
int RunCloudCommandLine(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace gtbench::registration
