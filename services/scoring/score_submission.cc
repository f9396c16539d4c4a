#include "services/scoring/score_submission.h"

#include <cmath>
#include <span>

#include "absl/strings/cord.h"
#include "common/strings/str_cat.h"
#include "common/status/status_macros.h"

namespace gtbench {
namespace {

double PickStatistic(const Evaluation& evaluation, Statistic statistic) {
  const ErrorStats& s = evaluation.series.stats;
  switch (statistic) {
    case Statistic::kRmse: return s.rmse;
    case Statistic::kMean: return s.mean;
    case Statistic::kMedian: return s.median;
    case Statistic::kStd: return s.std;
    case Statistic::kMin: return s.min;
    case Statistic::kMax: return s.max;
    case Statistic::kSse: return s.sse;
    case Statistic::kKittiTranslationPercent:
      return evaluation.kitti ? evaluation.kitti->translation_error_percent : 0;
    case Statistic::kKittiRotationDegPer100m:
      return evaluation.kitti ? evaluation.kitti->rotation_error_deg_per_100m : 0;
  }
  return 0;
}

constexpr char kSubmissionFault[] = "type.gtbench.dev/submission-fault";

absl::Status AsSubmissionFault(const absl::Status& status, std::string_view sequence_id,
                               std::string_view metric) {
  absl::Status out(status.code(), StrCat("sequence ", sequence_id, ", metric ", metric, ": ",
                                         status.message()));
  out.SetPayload(kSubmissionFault, absl::Cord("1"));
  return out;
}

// Each metric's values on the GT draws, then the scores' intervals.
absl::Status AddIntervals(const Trajectory& gt, const PoseCovariances& covariances,
                          const Trajectory& est, const Benchmark& benchmark, uint64_t seed,
                          const ScoreIntervalOptions& options, std::span<Score> scores) {
  const int draws = DrawCount(gt.size(), options);
  if (draws == 0) return absl::OkStatus();
  const GroundTruthSampler sampler(gt, covariances);
  std::vector<std::vector<double>> values(benchmark.metrics.size());
  for (int k = 0; k < draws; ++k) {
    const Trajectory drawn = sampler.Draw(seed, k);
    for (size_t m = 0; m < benchmark.metrics.size(); ++m) {
      auto evaluation = Evaluate(drawn, est, benchmark.metrics[m].spec);
      if (!evaluation.ok()) continue;
      const double value = PickStatistic(*evaluation, benchmark.metrics[m].statistic);
      if (std::isfinite(value)) values[m].push_back(value);
    }
  }
  for (size_t m = 0; m < scores.size(); ++m) {
    scores[m].interval = BootstrapInterval(std::move(values[m]), scores[m].value, options);
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::vector<Score>> ScoreSubmission(ScoringStore& store, const Benchmark& benchmark,
                                                   const Submission& submission,
                                                   const ScoreIntervalOptions& intervals) {
  std::vector<Score> scores;
  for (const SubmittedTrajectory& submitted : submission.trajectories) {
    GTB_ASSIGN_OR_RETURN(Sequence sequence,
                         store.GetSequence(benchmark.id, submitted.sequence_id));
    GTB_ASSIGN_OR_RETURN(Trajectory gt, store.LoadTrajectory(sequence.gt_sha256));
    GTB_ASSIGN_OR_RETURN(Trajectory est, store.LoadTrajectory(submitted.sha256));
    for (const MetricDefinition& metric : benchmark.metrics) {
      auto evaluation = Evaluate(gt, est, metric.spec);
      if (!evaluation.ok()) {
        return AsSubmissionFault(evaluation.status(), sequence.id, metric.name);
      }
      Score score;
      score.sequence_id = sequence.id;
      score.metric = metric.name;
      score.gt_version = sequence.gt_version;
      score.matched_poses = static_cast<int64_t>(evaluation->matched_poses);
      score.error_count = static_cast<int64_t>(evaluation->series.errors.size());
      score.value = PickStatistic(*evaluation, metric.statistic);
      score.stats = evaluation->series.stats;
      if (evaluation->kitti) {
        score.kitti_translation_percent = evaluation->kitti->translation_error_percent;
        score.kitti_rotation_deg_per_100m = evaluation->kitti->rotation_error_deg_per_100m;
      }
      score.alignment = evaluation->alignment;
      GTB_ASSIGN_OR_RETURN(score.series_sha256, store.PutSeries(evaluation->series));
      scores.push_back(std::move(score));
    }
    if (sequence.gt_covariance_sha256.empty()) continue;
    GTB_ASSIGN_OR_RETURN(PoseCovariances covariances,
                         store.LoadPoseCovariances(sequence.gt_covariance_sha256));
    if (covariances.poses() != gt.size()) {
      return absl::DataLossError(StrCat("sequence ", sequence.id, ": ", covariances.poses(),
                                        " covariance blocks for ", gt.size(), " GT poses"));
    }
    const size_t first = scores.size() - benchmark.metrics.size();
    GTB_RETURN_IF_ERROR(AddIntervals(
        gt, covariances, est, benchmark,
        IntervalSeed(submission.id, sequence.id, sequence.gt_version), intervals,
        std::span<Score>(scores).subspan(first)));
  }
  return scores;
}

bool IsSubmissionFault(const absl::Status& status) {
  return !status.ok() && status.GetPayload(kSubmissionFault).has_value();
}

}  // namespace gtbench
