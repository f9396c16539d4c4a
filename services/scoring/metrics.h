// Absolute and relative pose errors (APE, RPE) on associated trajectories,
// with evo's pose relations and pair selection.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "common/geometry/sim3.h"
#include "common/strings/vocabulary.h"
#include "common/trajectory/trajectory.h"
#include "services/scoring/error_stats.h"

namespace gtbench {

enum class PoseRelation {
  kTranslation,               // |t(E)|
  kRotationPart,              // |R(E) - I|_F
  kFull,                      // |E - I|_F (4x4)
  kAngleDeg,                  // rotation angle of E
  kAngleRad,
  kPointDistance,             // APE: |t_est - t_ref|; RPE: ||q_i-q_j| - |p_i-p_j||
  kPointDistanceErrorRatio,   // RPE only: point distance / |q_i-q_j| in percent
};
enum class DeltaUnit { kFrames, kMeters, kDegrees, kRadians };

// evo's names; proto numbers: gtbench.v1.PoseRelation (UNSPECIFIED means
// translation) and gtbench.v1.DeltaUnit (UNSPECIFIED means frames).
inline constexpr Vocabulary<PoseRelation, 7> kPoseRelations{
    "pose relation",
    {{{PoseRelation::kTranslation, "trans", 1},
      {PoseRelation::kRotationPart, "rot", 2},
      {PoseRelation::kFull, "full", 3},
      {PoseRelation::kAngleDeg, "angle_deg", 4},
      {PoseRelation::kAngleRad, "angle_rad", 5},
      {PoseRelation::kPointDistance, "point_distance", 6},
      {PoseRelation::kPointDistanceErrorRatio, "point_distance_error_ratio", 7}}},
    PoseRelation::kTranslation};
inline constexpr Vocabulary<DeltaUnit, 4> kDeltaUnits{
    "delta unit",
    {{{DeltaUnit::kFrames, "frames", 1}, {DeltaUnit::kMeters, "m", 2},
      {DeltaUnit::kDegrees, "deg", 3}, {DeltaUnit::kRadians, "rad", 4}}},
    DeltaUnit::kFrames};

inline absl::StatusOr<PoseRelation> ParsePoseRelation(std::string_view name) {
  return kPoseRelations.Parse(name);
}
inline std::string_view PoseRelationName(PoseRelation relation) {
  return kPoseRelations.Name(relation);
}
inline absl::StatusOr<DeltaUnit> ParseDeltaUnit(std::string_view name) {
  return kDeltaUnits.Parse(name);
}
inline std::string_view DeltaUnitName(DeltaUnit unit) { return kDeltaUnits.Name(unit); }

struct ErrorSeries {
  std::vector<double> errors;
  // Stamp of the pose each error belongs to (APE: the matched pose; RPE: the
  // pair's first pose). Empty when the trajectories have no stamps.
  std::vector<int64_t> stamps_ns;
  ErrorStats stats;
};

// E = P_est^-1 * P_ref per matched pose. Precondition: equal sizes (checked).
absl::StatusOr<ErrorSeries> ComputeApe(const Trajectory& ref, const Trajectory& est,
                                       PoseRelation relation);
// The same on the estimate moved by T_ref_est (R' = R_T R, p' = T * p),
// without materialising the moved trajectory.
absl::StatusOr<ErrorSeries> ComputeApe(const Trajectory& ref, const Trajectory& est,
                                       PoseRelation relation, const Sim3& T_ref_est);

struct RpeOptions {
  double delta = 1.0;
  DeltaUnit delta_unit = DeltaUnit::kFrames;
  bool all_pairs = false;
  double rel_delta_tol = 0.1;  // all-pairs by path or angle: keep within 10 % of delta
};

// Pose-index pairs (i, j) chosen on the estimate, as evo's id_pairs_from_delta.
absl::StatusOr<std::vector<std::pair<size_t, size_t>>> SelectRpePairs(const Trajectory& est,
                                                                      const RpeOptions& options);

// E_ij = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j), Q reference, P estimate.
absl::StatusOr<ErrorSeries> ComputeRpe(const Trajectory& ref, const Trajectory& est,
                                       PoseRelation relation, const RpeOptions& options);

}  // namespace gtbench
