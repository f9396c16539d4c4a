#include "common/trajectory/align.h"

#include <algorithm>
#include <span>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "common/geometry/umeyama.h"
#include "common/trajectory/fresh_memory.h"

namespace gtbench {
namespace {

// evo's align_origin on est already moved by T_prior: T = P_ref0 *
// se3_inverse(T_prior * P_est0), the inverse taken as the transpose even when
// the rotation is not quite orthonormal, as evo takes it.
Sim3 OriginAlignment(const Trajectory& ref, const Trajectory& est, const Sim3& T_prior) {
  const Eigen::Matrix3d R0 = T_prior.rotation * est.rotations[0];
  const Eigen::Vector3d p0 = T_prior * est.positions[0];
  Sim3 T;
  T.rotation = ref.rotations[0] * R0.transpose();
  T.translation = ref.rotations[0] * (-(R0.transpose() * p0)) + ref.positions[0];
  return T;
}

}  // namespace

void TransformTrajectory(const Sim3& T, Trajectory* trajectory) {
  for (size_t i = 0; i < trajectory->size(); ++i) {
    trajectory->positions[i] = T * trajectory->positions[i];
    trajectory->rotations[i] = T.rotation * trajectory->rotations[i];
  }
}

Trajectory TransformedTrajectory(const Sim3& T, const Trajectory& trajectory) {
  Trajectory out;
  // Fresh buffers of up to ~100 MB: advised before the first write (fresh_memory.h).
  out.Reserve(trajectory.size(), trajectory.has_stamps());
  internal::AdviseFreshBuffer(out.stamps_ns);
  internal::AdviseFreshBuffer(out.positions);
  internal::AdviseFreshBuffer(out.rotations);
  out.stamps_ns.assign(trajectory.stamps_ns.begin(), trajectory.stamps_ns.end());
  out.positions.resize(trajectory.size());
  out.rotations.resize(trajectory.size());
  for (size_t i = 0; i < trajectory.size(); ++i) {
    out.positions[i] = T * trajectory.positions[i];
    out.rotations[i] = T.rotation * trajectory.rotations[i];
  }
  return out;
}

// evo applies the Umeyama transform and then the origin transform; their
// product is applied here in one step, which differs only by rounding.
absl::StatusOr<Sim3> ComputeAlignment(const Trajectory& ref, const Trajectory& est,
                                      const AlignmentOptions& options) {
  if (ref.size() != est.size()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "alignment needs associated trajectories: reference has %d poses, estimate has %d",
        ref.size(), est.size()));
  }
  if (options.n_to_align == 0 || options.n_to_align < -1) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "n_to_align must be -1 (all poses) or positive, got %d", options.n_to_align));
  }

  Sim3 total;
  if (options.mode != AlignmentMode::kNone) {
    // As evo's positions_xyz[:n]: a count past the end means all poses.
    const size_t n = options.n_to_align == -1
                         ? est.size()
                         : std::min(est.size(), static_cast<size_t>(options.n_to_align));
    const std::span<const Eigen::Vector3d> src(est.positions.data(), n);
    const std::span<const Eigen::Vector3d> dst(ref.positions.data(), n);
    absl::StatusOr<Sim3> T = options.mode == AlignmentMode::kPosYaw
                                 ? AlignPositionYaw(src, dst)
                                 : AlignUmeyama(src, dst, options.mode == AlignmentMode::kSim3);
    if (!T.ok()) return T.status();
    total = *T;
  }
  if (options.align_origin) {
    if (est.empty()) {
      return absl::FailedPreconditionError("origin alignment needs at least one pose");
    }
    total = OriginAlignment(ref, est, total) * total;
  }
  return total;
}

absl::StatusOr<Sim3> AlignTrajectory(const Trajectory& ref, const AlignmentOptions& options,
                                     Trajectory* est) {
  absl::StatusOr<Sim3> T = ComputeAlignment(ref, *est, options);
  if (!T.ok()) return T.status();
  if (options.mode != AlignmentMode::kNone || options.align_origin) TransformTrajectory(*T, est);
  return T;
}

}  // namespace gtbench
