// One scoring run: associate, align, compute the metric. The single path
// both the CLI and the scoring service take through the data.
#pragma once

#include <optional>
#include <string_view>

#include "absl/status/statusor.h"
#include "common/geometry/sim3.h"
#include "common/strings/vocabulary.h"
#include "common/trajectory/align.h"
#include "common/trajectory/associate.h"
#include "services/scoring/kitti_odometry.h"
#include "services/scoring/metrics.h"

namespace gtbench {

enum class MetricKind { kApe, kRpe, kKitti };
inline constexpr Vocabulary<MetricKind, 3> kMetricKinds{
    "metric", {{{MetricKind::kApe, "ape", 1}, {MetricKind::kRpe, "rpe", 2},
                {MetricKind::kKitti, "kitti", 3}}}};
inline absl::StatusOr<MetricKind> ParseMetricKind(std::string_view name) {
  return kMetricKinds.Parse(name);
}
inline std::string_view MetricKindName(MetricKind kind) { return kMetricKinds.Name(kind); }
inline absl::StatusOr<AlignmentMode> ParseAlignmentMode(std::string_view name) {
  return kAlignmentModes.Parse(name);
}
inline std::string_view AlignmentModeName(AlignmentMode mode) { return kAlignmentModes.Name(mode); }

struct MetricSpec {
  MetricKind metric = MetricKind::kApe;
  PoseRelation relation = PoseRelation::kTranslation;
  AssociationOptions association;
  AlignmentOptions alignment;
  RpeOptions rpe;
};

struct Evaluation {
  MetricKind metric = MetricKind::kApe;
  PoseRelation relation = PoseRelation::kTranslation;
  size_t matched_poses = 0;
  ErrorSeries series;                  // APE/RPE errors; KITTI: per-segment translation errors
  std::optional<Sim3> alignment;       // set when any alignment was applied
  std::optional<KittiErrors> kitti;    // set for MetricKind::kKitti
};

// The estimate is aligned onto the reference; ref is never modified.
absl::StatusOr<Evaluation> Evaluate(const Trajectory& ref, const Trajectory& est,
                                    const MetricSpec& spec);

}  // namespace gtbench
