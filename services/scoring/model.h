// The scoring domain's resources as plain values: benchmarks with their
// metric columns, sequences, submissions and their scores, principals.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "common/auth/principal.h"
#include "common/geometry/sim3.h"
#include "common/strings/vocabulary.h"
#include "common/trajectory/pose_covariances.h"
#include "services/scoring/error_stats.h"
#include "services/scoring/evaluate.h"

namespace gtbench {

// The number a metric contributes to a leaderboard column.
enum class Statistic {
  kRmse, kMean, kMedian, kStd, kMin, kMax, kSse,
  kKittiTranslationPercent, kKittiRotationDegPer100m,
};
// Proto numbers: gtbench.v1.Statistic. Its UNSPECIFIED depends on the metric
// (DefaultStatistic), so the vocabulary has no default of its own.
inline constexpr Vocabulary<Statistic, 9> kStatistics{
    "statistic",
    {{{Statistic::kRmse, "rmse", 1},
      {Statistic::kMean, "mean", 2},
      {Statistic::kMedian, "median", 3},
      {Statistic::kStd, "std", 4},
      {Statistic::kMin, "min", 5},
      {Statistic::kMax, "max", 6},
      {Statistic::kSse, "sse", 7},
      {Statistic::kKittiTranslationPercent, "kitti_translation_percent", 8},
      {Statistic::kKittiRotationDegPer100m, "kitti_rotation_deg_per_100m", 9}}}};
inline std::string_view StatisticName(Statistic statistic) { return kStatistics.Name(statistic); }
inline absl::StatusOr<Statistic> ParseStatistic(std::string_view name) {
  return kStatistics.Parse(name);
}
// What a column shows when the definition names no statistic.
inline Statistic DefaultStatistic(MetricKind metric) {
  return metric == MetricKind::kKitti ? Statistic::kKittiTranslationPercent : Statistic::kRmse;
}

struct MetricDefinition {
  std::string name;  // column id
  MetricSpec spec;
  Statistic statistic = Statistic::kRmse;
  bool higher_is_better = false;
};

// Checks names, the statistic against the metric kind, RPE deltas.
absl::Status ValidateMetricDefinition(const MetricDefinition& definition);

enum class RowPolicy { kBest, kLatest };
// Proto numbers: gtbench.v1.RowPolicy (UNSPECIFIED means best).
inline constexpr Vocabulary<RowPolicy, 2> kRowPolicies{
    "row policy", {{{RowPolicy::kBest, "best", 1}, {RowPolicy::kLatest, "latest", 2}}},
    RowPolicy::kBest};

inline constexpr double kDefaultMinHiddenShare = 0.5;

struct Benchmark {
  std::string id;
  std::string display_name;
  std::string description;
  std::vector<MetricDefinition> metrics;
  std::string primary_metric;
  RowPolicy row_policy = RowPolicy::kBest;
  bool open = true;
  int quota_per_24h = 0;  // 0: the server default
  int64_t create_time_ns = 0;
  // Coverage a submission needs on a hidden sequence to be scored there.
  double min_hidden_pose_share = kDefaultMinHiddenShare;
  double min_hidden_duration_share = kDefaultMinHiddenShare;
  int failed_quota_per_24h = 0;  // 0: the server default

  const MetricDefinition* FindMetric(std::string_view name) const;
};

struct Sequence {
  std::string benchmark_id;
  std::string id;
  std::string description;
  bool hidden = false;
  int64_t gt_version = 0;
  int64_t gt_poses = 0;
  std::string gt_sha256;  // blob of the packed trajectory
  // Blob of the GT version's packed PoseCovariances; empty: none.
  std::string gt_covariance_sha256;
  int64_t create_time_ns = 0;
};

enum class SubmissionState { kQueued, kRunning, kSucceeded, kFailed };
// Proto numbers: gtbench.v1.SubmissionState.
inline constexpr Vocabulary<SubmissionState, 4> kSubmissionStates{
    "submission state",
    {{{SubmissionState::kQueued, "queued", 1},
      {SubmissionState::kRunning, "running", 2},
      {SubmissionState::kSucceeded, "succeeded", 3},
      {SubmissionState::kFailed, "failed", 4}}}};
inline std::string_view SubmissionStateName(SubmissionState state) {
  return kSubmissionStates.Name(state);
}

// The range of a score the GT's own uncertainty allows (score_interval.h).
struct ScoreInterval {
  double low = 0;
  double high = 0;
};

struct Score {
  std::string sequence_id;
  std::string metric;
  int64_t gt_version = 0;
  int64_t matched_poses = 0;
  int64_t error_count = 0;
  double value = 0;  // the metric definition's statistic
  ErrorStats stats;
  double kitti_translation_percent = 0;
  double kitti_rotation_deg_per_100m = 0;
  std::optional<Sim3> alignment;
  std::string series_sha256;  // blob: packed errors + stamps; empty if none
  // Set when the GT version has covariances: `value` under GT draws.
  std::optional<ScoreInterval> interval;
};

struct SubmittedTrajectory {
  std::string sequence_id;
  std::string sha256;  // blob of the packed trajectory
  int64_t poses = 0;
};

struct Submission {
  int64_t id = 0;
  std::string benchmark_id;
  int64_t submitter_id = 0;
  std::string submitter_name;
  std::string method_name;
  std::string description;
  std::string paper_url;
  std::string code_url;
  std::map<std::string, std::string> metadata;
  std::string idempotency_key;  // empty: none given
  bool baseline = false;
  std::vector<SubmittedTrajectory> trajectories;
  SubmissionState state = SubmissionState::kQueued;
  std::string failure_reason;
  int64_t create_time_ns = 0;
  int64_t update_time_ns = 0;
  std::vector<Score> scores;
};

// Identifier rules (they become parts of resource names).
absl::Status ValidateBenchmarkId(std::string_view id);
absl::Status ValidateSequenceId(std::string_view id);
absl::Status ValidateMetricName(std::string_view name);
absl::Status ValidateIdempotencyKey(std::string_view key);

// Bounds on what users write, so no field can make a reply exceed what a
// default client accepts (4 MiB) or a name print as something else.
inline constexpr size_t kMaxNameBytes = 128;          // method, display names
inline constexpr size_t kMaxDescriptionBytes = 8192;
inline constexpr size_t kMaxUrlBytes = 512;
inline constexpr size_t kMaxMetadataEntries = 32;
inline constexpr size_t kMaxMetadataKeyBytes = 64;
inline constexpr size_t kMaxMetadataValueBytes = 256;
inline constexpr size_t kMaxMetricsPerBenchmark = 16;

// Method name, description, URLs, metadata: lengths, counts, no control or
// bidi characters (descriptions may hold newlines). Fields named as in the
// proto under `field` (e.g. "header.submission").
absl::Status ValidateSubmissionText(const Submission& submission, std::string_view field);
// Display name, description, metric count, coverage shares, failed quota.
absl::Status ValidateBenchmarkSettings(const Benchmark& benchmark, std::string_view field);
absl::Status ValidateSequenceText(const Sequence& sequence, std::string_view field);

}  // namespace gtbench
