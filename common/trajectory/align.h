// Aligns an estimated trajectory onto its reference (whole poses: rotation
// too, translation scaled for Sim(3)); the applied transform is reported.
#pragma once

#include "absl/status/statusor.h"
#include "common/geometry/sim3.h"
#include "common/strings/vocabulary.h"
#include "common/trajectory/trajectory.h"

namespace gtbench {

enum class AlignmentMode { kNone, kSe3, kSim3, kPosYaw };
// Proto numbers: gtbench.v1.Alignment (UNSPECIFIED means none).
inline constexpr Vocabulary<AlignmentMode, 4> kAlignmentModes{
    "alignment",
    {{{AlignmentMode::kNone, "none", 1}, {AlignmentMode::kSe3, "se3", 2},
      {AlignmentMode::kSim3, "sim3", 3}, {AlignmentMode::kPosYaw, "posyaw", 4}}},
    AlignmentMode::kNone};

struct AlignmentOptions {
  AlignmentMode mode = AlignmentMode::kNone;
  int n_to_align = -1;        // first N matched poses only; -1 = all
  bool align_origin = false;  // then T = P_ref0 * P_est0^-1 (after `mode`)
};

// Applies T to every pose: p' = T * p, R' = R_T * R.
void TransformTrajectory(const Sim3& T, Trajectory* trajectory);

// The same as a copy, in one pass over memory (stamps copied as they are).
Trajectory TransformedTrajectory(const Sim3& T, const Trajectory& trajectory);

// Precondition: ref and est are associated (equal size). Returns the total
// transform applied to est (identity for kNone without origin alignment).
absl::StatusOr<Sim3> AlignTrajectory(const Trajectory& ref, const AlignmentOptions& options,
                                     Trajectory* est);

// The total transform AlignTrajectory would apply, leaving est untouched.
absl::StatusOr<Sim3> ComputeAlignment(const Trajectory& ref, const Trajectory& est,
                                      const AlignmentOptions& options);

}  // namespace gtbench
