#include "services/scoring/evaluate.h"

#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "common/status/status_macros.h"

namespace gtbench {

absl::StatusOr<Evaluation> Evaluate(const Trajectory& ref, const Trajectory& est,
                                    const MetricSpec& spec) {
  // Associate, but copy only what must be copied: the reference when the
  // match drops or repeats some of its poses, the estimate when it does or
  // when it is aligned (then copied already transformed, in one pass). At
  // 10^6 poses each copy is ~100 MB.
  GTB_ASSIGN_OR_RETURN(const PoseMatches matches, MatchPoses(ref, est, spec.association));
  const bool aligns =
      spec.alignment.mode != AlignmentMode::kNone || spec.alignment.align_origin;

  Trajectory ref_copy;
  const Trajectory* matched_ref = &ref;
  if (!IsIdentitySelection(matches.ref_ids, ref.size())) {
    ref_copy = SelectPoses(ref, matches.ref_ids);
    matched_ref = &ref_copy;
  }
  Trajectory est_copy;
  const Trajectory* matched_est = &est;
  if (!IsIdentitySelection(matches.est_ids, est.size())) {
    est_copy = SelectPoses(est, matches.est_ids);
    matched_est = &est_copy;
  }

  Evaluation evaluation;
  evaluation.metric = spec.metric;
  evaluation.relation = spec.relation;
  evaluation.matched_poses = matches.ref_ids.size();
  if (aligns) {
    GTB_ASSIGN_OR_RETURN(const Sim3 T_ref_est,
                         ComputeAlignment(*matched_ref, *matched_est, spec.alignment));
    evaluation.alignment = T_ref_est;
    // APE moves each pose as it goes; the others need the moved trajectory.
    if (spec.metric != MetricKind::kApe) {
      if (matched_est == &est_copy) {
        TransformTrajectory(T_ref_est, &est_copy);
      } else {
        est_copy = TransformedTrajectory(T_ref_est, est);
        matched_est = &est_copy;
      }
    }
  }

  switch (spec.metric) {
    case MetricKind::kApe: {
      GTB_ASSIGN_OR_RETURN(evaluation.series,
                           evaluation.alignment
                               ? ComputeApe(*matched_ref, *matched_est, spec.relation,
                                            *evaluation.alignment)
                               : ComputeApe(*matched_ref, *matched_est, spec.relation));
      break;
    }
    case MetricKind::kRpe: {
      GTB_ASSIGN_OR_RETURN(evaluation.series,
                           ComputeRpe(*matched_ref, *matched_est, spec.relation, spec.rpe));
      break;
    }
    case MetricKind::kKitti: {
      GTB_ASSIGN_OR_RETURN(KittiErrors kitti, ComputeKittiErrors(*matched_ref, *matched_est));
      // The series is the translation error of each segment, in percent.
      evaluation.relation = PoseRelation::kTranslation;
      evaluation.series.errors.reserve(kitti.segments.size());
      for (const KittiSegmentError& s : kitti.segments) {
        evaluation.series.errors.push_back(s.translation_error * 100.0);
      }
      evaluation.series.stats = ComputeErrorStats(evaluation.series.errors);
      evaluation.kitti = std::move(kitti);
      break;
    }
  }
  return evaluation;
}

}  // namespace gtbench
