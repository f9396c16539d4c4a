// Per-pose covariances of a trajectory (a fused GT version):
// the checks every upload passes, the covariance file `gtbench fuse` writes
// and scoring reads, and the at-rest blob form.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/trajectory/trajectory.h"

namespace gtbench {

// The per-pose uncertainty of a GT version (the fusion smoother's output),
// one dim x dim block per GT pose, row-major. Planar blocks are over
// (x, y, theta) in the world frame; 6-D blocks over the right SE(3) tangent
// (rho, phi), so a pose draw is Z = T Exp(eps). Checked by
// ValidatePoseCovariances below.
struct PoseCovariances {
  int dim = 0;  // 0: none, 3: planar (x, y, theta) world frame, 6: right SE(3) tangent (rho, phi)
  std::vector<double> values;  // dim*dim per pose, row-major, one block per GT pose

  bool empty() const { return dim == 0; }
  size_t poses() const {
    return dim == 0 ? 0 : values.size() / static_cast<size_t>(dim * dim);
  }
};

// Relative tolerances: |c_ij - c_ji| <= kCovarianceSymmetryTolerance * max|c|,
// smallest eigenvalue >= -kCovariancePsdTolerance * largest |eigenvalue|.
// The smoother writes shortest round-trip decimals, so its blocks are exactly
// symmetric; the slack is for files written by other tools.
inline constexpr double kCovarianceSymmetryTolerance = 1e-9;
inline constexpr double kCovariancePsdTolerance = 1e-9;

// INVALID_ARGUMENT naming the pose index: dim not 0/3/6, a value count that
// is not dim*dim per pose, a count of blocks other than `gt_poses`, a value
// that is not finite, an asymmetric block or one that is not PSD. A `dim` of
// 0 (no covariances) needs an empty `values`.
absl::Status ValidatePoseCovariances(const PoseCovariances& covariances, size_t gt_poses);

// The covariance CSV: header `t,c11,...,c33` (planar) or `t,c11,...,c66`,
// one row per GT pose, t in int64 ns. A GT with stamps must have them one to
// one in the rows (same order); a GT without stamps (KITTI) is matched by row
// index and `t` is only checked to be an integer. Errors name the source and
// line ("gt.cov.csv:14: c23 is nan, not finite"); the result is validated.
absl::StatusOr<PoseCovariances> ParseCovarianceCsv(std::string_view text,
                                                   std::string_view source_name,
                                                   const Trajectory& gt);

// The same file, for `stamps_ns` (one per block; a GT without stamps gets
// its row index as t), with shortest round-trip numbers.
std::string FormatCovarianceCsv(const std::vector<int64_t>& stamps_ns,
                                const PoseCovariances& covariances);

// Layout (little-endian): magic "GTBC", u32 version 1, u32 dim, u64 poses,
// then poses * dim * dim doubles, row-major blocks in pose order.
std::string PackPoseCovariances(const PoseCovariances& covariances);
// DATA_LOSS on a truncated or foreign payload.
absl::StatusOr<PoseCovariances> UnpackPoseCovariances(std::string_view bytes);

}  // namespace gtbench
