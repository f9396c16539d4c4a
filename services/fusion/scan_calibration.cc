#include "services/fusion/scan_calibration.h"

#include <cmath>

#include <Eigen/Dense>

#include "common/geometry/so3.h"
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"

namespace gtbench::fusion {
namespace {

SE3 FromMatrix(const Eigen::Matrix4d& T) { return {T.topLeftCorner<3, 3>(), T.topRightCorner<3, 1>()}; }

Eigen::Matrix4d ToMatrix(const SE3& T) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = T.R;
  M.topRightCorner<3, 1>() = T.t;
  return M;
}

struct Motion {
  SE3 A, B;  // tracked frame and scanner: pose of j in i's frame
};

}  // namespace

absl::StatusOr<ScanCalibrationResult> CalibrateScannerFrame(
    std::span<const PointCloud> scans, std::span<const SE3> T_world_tracked,
    const SE3& T_tracked_scanner_guess, const ScanCalibrationOptions& options) {
  if (scans.size() != T_world_tracked.size()) {
    return absl::InvalidArgumentError(StrCat(scans.size(), " scans but ", T_world_tracked.size(),
                                             " tracked poses: one per scan"));
  }
  for (size_t i = 0; i < T_world_tracked.size(); ++i) {
    if (!T_world_tracked[i].R.allFinite() || !T_world_tracked[i].t.allFinite()) {
      return absl::InvalidArgumentError(StrCat("tracked pose ", i, " is not finite"));
    }
  }
  ScanCalibrationResult result;
  std::vector<Motion> motions;
  const SE3 X0 = T_tracked_scanner_guess;
  for (size_t i = 0; i < scans.size(); ++i) {
    for (size_t j = i + 1; j < scans.size(); ++j) {
      ++result.pairs;
      const SE3 A = T_world_tracked[i].Inverse() * T_world_tracked[j];
      // Scan j onto scan i, from what the tracker and the guess say.
      const SE3 B0 = X0.Inverse() * A * X0;
      auto aligned = registration::Align(scans[j], scans[i], ToMatrix(B0), options.icp);
      if (!aligned.ok()) {
        return absl::Status(aligned.status().code(),
                            StrCat("scans ", j, " onto ", i, ": ", aligned.status().message()));
      }
      if (!aligned->converged || aligned->fitness < options.min_fitness) continue;
      motions.push_back({A, FromMatrix(aligned->T_target_source)});
    }
  }
  // Rotation: the rotation vectors of A and B are the same axis seen in the
  // two frames, alpha = R_X beta; Kabsch over the pairs that rotate.
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  std::vector<Eigen::Vector3d> axes;
  for (const Motion& m : motions) {
    const Eigen::Vector3d alpha = LogSO3(m.A.R), beta = LogSO3(m.B.R);
    if (alpha.norm() < options.min_rotation_rad) continue;
    M += alpha * beta.transpose();
    axes.push_back(alpha.normalized());
    ++result.pairs_for_rotation;
  }
  // Two axes that are not parallel fix the rotation.
  bool determined = false;
  for (size_t a = 0; a < axes.size() && !determined; ++a) {
    for (size_t b = a + 1; b < axes.size() && !determined; ++b) {
      determined = axes[a].cross(axes[b]).norm() > 0.1;
    }
  }
  if (!determined) {
    return absl::FailedPreconditionError(
        StrCat(motions.size(), " of ", result.pairs, " scan pairs registered, ",
               result.pairs_for_rotation,
               " rotating; the rotation needs two pairs rotating about different axes (take "
               "scans with the scanner turned and tilted)"));
  }
  SE3 X;
  X.R = ProjectToSO3(M);
  // Translation: R_A t_X + t_A = R_X t_B + t_X for each pair.
  Eigen::MatrixXd lhs(3 * motions.size(), 3);
  Eigen::VectorXd rhs(3 * motions.size());
  for (size_t k = 0; k < motions.size(); ++k) {
    lhs.block<3, 3>(3 * k, 0) = motions[k].A.R - Eigen::Matrix3d::Identity();
    rhs.segment<3>(3 * k) = X.R * motions[k].B.t - motions[k].A.t;
  }
  X.t = lhs.colPivHouseholderQr().solve(rhs);
  result.T_tracked_scanner = X;
  result.pairs_used = motions.size();
  double rot2 = 0, trans2 = 0;
  for (const Motion& m : motions) {
    const SE3 lhs_pose = m.A * X, rhs_pose = X * m.B;
    rot2 += LogSO3(lhs_pose.R.transpose() * rhs_pose.R).squaredNorm();
    trans2 += (lhs_pose.t - rhs_pose.t).squaredNorm();
  }
  result.rotation_rms_rad = std::sqrt(rot2 / motions.size());
  result.translation_rms_m = std::sqrt(trans2 / motions.size());
  return result;
}

}  // namespace gtbench::fusion
