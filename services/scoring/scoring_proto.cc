#include "services/scoring/scoring_proto.h"

#include <charconv>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "common/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "common/server/resource_name.h"
#include "common/status/status_macros.h"
#include "common/strings/text_safety.h"

namespace gtbench {
namespace {

absl::Status FieldError(const std::string& field, std::string_view message) {
  return absl::InvalidArgumentError(StrCat(field, ": ", message));
}

absl::Status Prefixed(const std::string& field, const absl::Status& status) {
  return absl::Status(status.code(), StrCat(field, ": ", status.message()));
}

}  // namespace

absl::StatusOr<TrajectoryFormat> FormatFromProto(v1::TrajectoryFormat format) {
  return kTrajectoryFormats.FromProto(format, "format");
}

absl::StatusOr<MetricDefinition> MetricFromProto(const v1::MetricDefinition& p,
                                                 const std::string& field) {
  MetricDefinition m;
  m.name = p.name();
  MetricSpec& s = m.spec;
  GTB_ASSIGN_OR_RETURN(s.metric, kMetricKinds.FromProto(p.metric(), field + ".metric"));
  GTB_ASSIGN_OR_RETURN(s.relation, kPoseRelations.FromProto(p.relation(), field + ".relation"));
  GTB_ASSIGN_OR_RETURN(s.alignment.mode,
                       kAlignmentModes.FromProto(p.alignment(), field + ".alignment"));
  if (p.n_to_align() < 0) return FieldError(field + ".n_to_align", "must not be negative");
  s.alignment.n_to_align = p.n_to_align() == 0 ? -1 : p.n_to_align();
  s.alignment.align_origin = p.align_origin();
  s.rpe.delta = p.delta() == 0 ? 1.0 : p.delta();
  GTB_ASSIGN_OR_RETURN(s.rpe.delta_unit,
                       kDeltaUnits.FromProto(p.delta_unit(), field + ".delta_unit"));
  s.rpe.all_pairs = p.all_pairs();
  if (p.t_max_diff_s() < 0) return FieldError(field + ".t_max_diff_s", "must not be negative");
  s.association.t_max_diff_s = p.t_max_diff_s() == 0 ? 0.01 : p.t_max_diff_s();
  s.association.t_offset_s = p.t_offset_s();
  if (p.statistic() == v1::STATISTIC_UNSPECIFIED) {
    m.statistic = DefaultStatistic(s.metric);
  } else {
    GTB_ASSIGN_OR_RETURN(m.statistic, kStatistics.FromProto(p.statistic(), field + ".statistic"));
  }
  m.higher_is_better = p.direction() == v1::DIRECTION_HIGHER_IS_BETTER;
  if (auto status = ValidateMetricDefinition(m); !status.ok()) return Prefixed(field, status);
  return m;
}

v1::MetricDefinition MetricToProto(const MetricDefinition& m) {
  v1::MetricDefinition p;
  const MetricSpec& s = m.spec;
  p.set_name(m.name);
  p.set_metric(static_cast<v1::Metric>(kMetricKinds.ToProto(s.metric)));
  p.set_relation(static_cast<v1::PoseRelation>(kPoseRelations.ToProto(s.relation)));
  p.set_alignment(static_cast<v1::Alignment>(kAlignmentModes.ToProto(s.alignment.mode)));
  p.set_n_to_align(s.alignment.n_to_align < 0 ? 0 : s.alignment.n_to_align);
  p.set_align_origin(s.alignment.align_origin);
  p.set_delta(s.rpe.delta);
  p.set_delta_unit(static_cast<v1::DeltaUnit>(kDeltaUnits.ToProto(s.rpe.delta_unit)));
  p.set_all_pairs(s.rpe.all_pairs);
  p.set_t_max_diff_s(s.association.t_max_diff_s);
  p.set_t_offset_s(s.association.t_offset_s);
  p.set_statistic(static_cast<v1::Statistic>(kStatistics.ToProto(m.statistic)));
  p.set_direction(m.higher_is_better ? v1::DIRECTION_HIGHER_IS_BETTER
                                     : v1::DIRECTION_LOWER_IS_BETTER);
  return p;
}

absl::StatusOr<Benchmark> BenchmarkFromProto(const std::string& id, const v1::Benchmark& p) {
  Benchmark b;
  if (auto status = ValidateBenchmarkId(id); !status.ok()) return Prefixed("benchmark_id", status);
  b.id = id;
  b.display_name = p.display_name().empty() ? id : p.display_name();
  b.description = p.description();
  if (p.metrics().empty()) return FieldError("benchmark.metrics", "at least one metric is needed");
  for (int i = 0; i < p.metrics_size(); ++i) {
    const std::string field = StrCat("benchmark.metrics[", i, "]");
    GTB_ASSIGN_OR_RETURN(MetricDefinition m, MetricFromProto(p.metrics(i), field));
    if (b.FindMetric(m.name) != nullptr) {
      return FieldError(field + ".name", StrCat("duplicate metric \"", m.name, "\""));
    }
    b.metrics.push_back(std::move(m));
  }
  b.primary_metric = p.primary_metric().empty() ? b.metrics.front().name : p.primary_metric();
  if (b.FindMetric(b.primary_metric) == nullptr) {
    return FieldError("benchmark.primary_metric",
                      StrCat("\"", b.primary_metric, "\" is not one of the metrics"));
  }
  GTB_ASSIGN_OR_RETURN(b.row_policy,
                       kRowPolicies.FromProto(p.row_policy(), "benchmark.row_policy"));
  b.open = true;
  if (p.submission_quota_per_24h() < 0) {
    return FieldError("benchmark.submission_quota_per_24h", "must not be negative");
  }
  b.quota_per_24h = p.submission_quota_per_24h();
  if (p.has_min_hidden_pose_share()) b.min_hidden_pose_share = p.min_hidden_pose_share();
  if (p.has_min_hidden_duration_share()) b.min_hidden_duration_share = p.min_hidden_duration_share();
  b.failed_quota_per_24h = p.failed_quota_per_24h();
  GTB_RETURN_IF_ERROR(ValidateBenchmarkSettings(b, "benchmark"));
  return b;
}

v1::Benchmark BenchmarkToProto(const Benchmark& b) {
  v1::Benchmark p;
  p.set_name(BenchmarkName(b.id));
  p.set_display_name(b.display_name);
  p.set_description(b.description);
  for (const auto& m : b.metrics) *p.add_metrics() = MetricToProto(m);
  p.set_primary_metric(b.primary_metric);
  p.set_row_policy(static_cast<v1::RowPolicy>(kRowPolicies.ToProto(b.row_policy)));
  p.set_open(b.open);
  p.set_submission_quota_per_24h(b.quota_per_24h);
  p.set_create_time_ns(b.create_time_ns);
  p.set_min_hidden_pose_share(b.min_hidden_pose_share);
  p.set_min_hidden_duration_share(b.min_hidden_duration_share);
  p.set_failed_quota_per_24h(b.failed_quota_per_24h);
  return p;
}

v1::Sequence SequenceToProto(const Sequence& s) {
  v1::Sequence p;
  p.set_name(SequenceName(s.benchmark_id, s.id));
  p.set_description(s.description);
  p.set_hidden(s.hidden);
  p.set_ground_truth_version(s.gt_version);
  p.set_ground_truth_poses(s.gt_poses);
  p.set_ground_truth_sha256(s.gt_sha256);
  p.set_create_time_ns(s.create_time_ns);
  p.set_ground_truth_has_covariance(!s.gt_covariance_sha256.empty());
  return p;
}

void Sim3ToProto(const Sim3& T, v1::Sim3* p) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) p->add_rotation(T.rotation(r, c));
  }
  for (int i = 0; i < 3; ++i) p->add_translation(T.translation(i));
  p->set_scale(T.scale);
}

std::string BenchmarkName(const std::string& id) { return "benchmarks/" + id; }
std::string SequenceName(const std::string& b, const std::string& s) {
  return StrCat("benchmarks/", b, "/sequences/", s);
}
std::string SubmissionName(int64_t id) { return StrCat("submissions/", id); }

// An id that fails its rule gets the same message as a malformed name: the
// name as a whole is what the caller sent.
absl::StatusOr<std::string> ParseBenchmarkName(const std::string& name, const std::string& field) {
  constexpr std::string_view kPattern = "benchmarks/{benchmark}";
  GTB_ASSIGN_OR_RETURN(auto ids, ParseResourceName(name, kPattern, field));
  if (!ValidateBenchmarkId(ids[0]).ok()) {
    return FieldError(field, StrCat(QuoteForMessage(name), " is not ", kPattern));
  }
  return ids[0];
}

absl::StatusOr<std::pair<std::string, std::string>> ParseSequenceName(const std::string& name,
                                                                      const std::string& field) {
  constexpr std::string_view kPattern = "benchmarks/{benchmark}/sequences/{sequence}";
  GTB_ASSIGN_OR_RETURN(auto ids, ParseResourceName(name, kPattern, field));
  if (!ValidateBenchmarkId(ids[0]).ok() || !ValidateSequenceId(ids[1]).ok()) {
    return FieldError(field, StrCat(QuoteForMessage(name), " is not ", kPattern));
  }
  return std::make_pair(ids[0], ids[1]);
}

absl::StatusOr<int64_t> ParseSubmissionName(const std::string& name, const std::string& field) {
  return ParseNumericResourceName(name, "submissions/{id}", field);
}

v1::Leaderboard LeaderboardToProto(const Benchmark& benchmark,
                                   const std::vector<Sequence>& sequences,
                                   const Leaderboard& board) {
  v1::Leaderboard p;
  p.set_benchmark(BenchmarkName(benchmark.id));
  p.set_row_policy(static_cast<v1::RowPolicy>(kRowPolicies.ToProto(benchmark.row_policy)));
  for (const auto& column : board.columns) {
    auto* c = p.add_columns();
    c->set_metric(column.metric);
    c->set_statistic(static_cast<v1::Statistic>(kStatistics.ToProto(column.statistic)));
    c->set_direction(column.higher_is_better ? v1::DIRECTION_HIGHER_IS_BETTER
                                             : v1::DIRECTION_LOWER_IS_BETTER);
    c->set_primary(column.primary);
  }
  for (const auto& s : sequences) {
    auto* v = p.add_ranked_against();
    v->set_sequence(SequenceName(s.benchmark_id, s.id));
    v->set_ground_truth_version(s.gt_version);
    v->set_hidden(s.hidden);
  }
  for (const auto& row : board.rows) {
    auto* r = p.add_rows();
    r->set_rank(row.rank);
    r->set_method_name(row.method_name);
    r->set_submission(SubmissionName(row.submission_id));
    r->set_submitter(row.submitter_name);
    r->set_baseline(row.baseline);
    r->set_complete(row.complete);
    for (double v : row.values) r->add_values(v);
    for (const auto& m : row.missing_sequences) r->add_missing_sequences(m);
    r->set_create_time_ns(row.create_time_ns);
    if (row.interval) {
      r->set_value_low(row.interval->low);
      r->set_value_high(row.interval->high);
    }
    r->set_tie_group(row.tie_group);
    r->set_tied_with_previous(row.tied_with_previous);
  }
  p.set_total_rows(static_cast<int>(board.rows.size()));
  return p;
}

}  // namespace gtbench
