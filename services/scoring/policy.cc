#include "services/scoring/policy.h"

#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"

namespace gtbench {

Quotas QuotasFor(const Principal& caller, const Benchmark& benchmark,
                 const QuotaDefaults& defaults) {
  if (caller.role == Role::kCurator) return {};
  return {benchmark.quota_per_24h > 0 ? benchmark.quota_per_24h : defaults.submissions_per_24h,
          benchmark.failed_quota_per_24h > 0 ? benchmark.failed_quota_per_24h
                                             : defaults.failed_per_24h};
}

absl::Status MaySubmit(const Principal& caller, const Benchmark& benchmark,
                       const Submission& submission, std::string_view benchmark_name) {
  if (submission.baseline && caller.role != Role::kCurator) {
    return absl::PermissionDeniedError("header.submission.baseline: only curators mark baselines");
  }
  if (!benchmark.open) {
    return absl::FailedPreconditionError(StrCat(benchmark_name, " is closed for submissions"));
  }
  return absl::OkStatus();
}

bool MaySeeGroundTruth(const std::optional<Principal>& caller, const Sequence& sequence) {
  return !sequence.hidden || IsCurator(caller);
}

ReasonView FailureReasonView(const std::optional<Principal>& caller, const Submission& submission) {
  if (IsCurator(caller)) return ReasonView::kFull;
  if (caller && caller->id == submission.submitter_id) return ReasonView::kOwner;
  return ReasonView::kNone;
}

bool MaySeeScoreDetail(const std::optional<Principal>& caller, const Submission& submission,
                       const Sequence& sequence) {
  if (IsCurator(caller)) return true;
  return caller && caller->id == submission.submitter_id && !sequence.hidden;
}

absl::Status MayReadErrorSeries(const Principal& caller, const Submission& submission) {
  if (caller.role != Role::kCurator && caller.id != submission.submitter_id) {
    return absl::PermissionDeniedError(
        "per-pose errors are for the submission's submitter and curators");
  }
  return absl::OkStatus();
}

absl::Status MayReadErrorSeriesOn(const Principal& caller, const Submission& submission,
                                  const Sequence& sequence, std::string_view sequence_name) {
  GTB_RETURN_IF_ERROR(MayReadErrorSeries(caller, submission));
  if (!MaySeeScoreDetail(caller, submission, sequence)) {
    return absl::PermissionDeniedError(
        StrCat(sequence_name, " is hidden: its per-pose errors are for curators only"));
  }
  return absl::OkStatus();
}

}  // namespace gtbench
