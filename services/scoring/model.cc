#include "services/scoring/model.h"

#include <array>
#include <cmath>
#include <utility>

#include "absl/status/status.h"
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "common/strings/identifier.h"
#include "common/strings/text_safety.h"

namespace gtbench {
namespace {


}  // namespace

const MetricDefinition* Benchmark::FindMetric(std::string_view name) const {
  for (const auto& metric : metrics) {
    if (metric.name == name) return &metric;
  }
  return nullptr;
}

absl::Status ValidateBenchmarkId(std::string_view id) {
  return CheckIdentifier("benchmark id", id,
                         {63, [](char c) { return c >= 'a' && c <= 'z'; },
                          [](char c) { return IsLowerAlnum(c) || c == '-'; },
                          "[a-z][a-z0-9-]{0,62}"});
}

absl::Status ValidateSequenceId(std::string_view id) {
  return CheckIdentifier(
      "sequence id", id,
      {63, [](char c) { return IsLowerAlnum(c); },
       [](char c) { return IsLowerAlnum(c) || c == '_' || c == '.' || c == '-'; },
       "[a-z0-9][a-z0-9_.-]{0,62}"});
}

absl::Status ValidateMetricName(std::string_view name) {
  return CheckIdentifier("metric name", name,
                         {40, [](char c) { return IsLowerAlnum(c); },
                          [](char c) { return IsLowerAlnum(c) || c == '_'; },
                          "[a-z0-9][a-z0-9_]{0,39}"});
}

absl::Status ValidateMetricDefinition(const MetricDefinition& definition) {
  if (auto status = ValidateMetricName(definition.name); !status.ok()) return status;
  const MetricSpec& spec = definition.spec;
  const bool kitti_statistic = definition.statistic == Statistic::kKittiTranslationPercent ||
                               definition.statistic == Statistic::kKittiRotationDegPer100m;
  const auto where = StrCat("metric \"", definition.name, "\": ");
  if ((spec.metric == MetricKind::kKitti) != kitti_statistic) {
    return absl::InvalidArgumentError(StrCat(
        where, "statistic ", StatisticName(definition.statistic), " does not fit metric ",
        MetricKindName(spec.metric)));
  }
  if (spec.metric == MetricKind::kApe &&
      spec.relation == PoseRelation::kPointDistanceErrorRatio) {
    return absl::InvalidArgumentError(
        StrCat(where, "point_distance_error_ratio is defined for rpe only"));
  }
  if (spec.metric == MetricKind::kRpe) {
    const double delta = spec.rpe.delta;
    if (!(delta > 0) || !std::isfinite(delta) ||
        (spec.rpe.delta_unit == DeltaUnit::kFrames && delta != std::floor(delta))) {
      return absl::InvalidArgumentError(
          StrCat(where, "delta must be positive (a whole number of frames)"));
    }
    // An angle past a half turn selects no pair of any trajectory, and a
    // delta past these bounds none of a real one: refuse it now rather than
    // fail every submission later.
    double max_delta = 0;
    std::string_view unit;
    switch (spec.rpe.delta_unit) {
      case DeltaUnit::kFrames: max_delta = 1e6; unit = "frames"; break;
      case DeltaUnit::kMeters: max_delta = 1e5; unit = "m"; break;
      case DeltaUnit::kDegrees: max_delta = 180; unit = "deg"; break;
      case DeltaUnit::kRadians: max_delta = M_PI; unit = "rad"; break;
    }
    if (delta > max_delta) {
      return absl::InvalidArgumentError(
          StrCat(where, "delta must be at most ", max_delta, " ", unit));
    }
  }
  // 10 s is far past any sensible association window; inf would be stored
  // as JSON null and break every later read of the benchmark.
  if (!(spec.association.t_max_diff_s >= 0 && spec.association.t_max_diff_s <= 10)) {
    return absl::InvalidArgumentError(StrCat(where, "t_max_diff_s must be in [0, 10]"));
  }
  if (!(std::abs(spec.association.t_offset_s) <= 1e6)) {
    return absl::InvalidArgumentError(StrCat(where, "t_offset_s must be finite, |t| <= 1e6 s"));
  }
  if (spec.alignment.n_to_align == 0 || spec.alignment.n_to_align < -1) {
    return absl::InvalidArgumentError(StrCat(where, "n_to_align must be positive or -1"));
  }
  return absl::OkStatus();
}

absl::Status ValidateIdempotencyKey(std::string_view key) {
  constexpr auto allowed = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
           c == '_' || c == '.' || c == ':' || c == '-';
  };
  return CheckIdentifier("idempotency key", key, {64, allowed, allowed, "[A-Za-z0-9_.:-]{1,64}"});
}

absl::Status ValidateSubmissionText(const Submission& s, std::string_view field) {
  const TextRule name{.max_bytes = kMaxNameBytes};
  const TextRule description{.max_bytes = kMaxDescriptionBytes, .allow_empty = true,
                             .allow_newlines = true};
  const TextRule url{.max_bytes = kMaxUrlBytes, .allow_empty = true};
  GTB_RETURN_IF_ERROR(CheckText(s.method_name, StrCat(field, ".method_name"), name));
  GTB_RETURN_IF_ERROR(CheckText(s.description, StrCat(field, ".description"), description));
  GTB_RETURN_IF_ERROR(CheckText(s.paper_url, StrCat(field, ".paper_url"), url));
  GTB_RETURN_IF_ERROR(CheckText(s.code_url, StrCat(field, ".code_url"), url));
  if (s.metadata.size() > kMaxMetadataEntries) {
    return absl::InvalidArgumentError(StrCat(field, ".metadata: at most ", kMaxMetadataEntries,
                                             " entries, got ", s.metadata.size()));
  }
  for (const auto& [key, value] : s.metadata) {
    GTB_RETURN_IF_ERROR(CheckText(key, StrCat(field, ".metadata key"),
                                  {.max_bytes = kMaxMetadataKeyBytes}));
    GTB_RETURN_IF_ERROR(
        CheckText(value, StrCat(field, ".metadata[", QuoteForMessage(key), "]"),
                  {.max_bytes = kMaxMetadataValueBytes, .allow_empty = true}));
  }
  return absl::OkStatus();
}

absl::Status ValidateBenchmarkSettings(const Benchmark& b, std::string_view field) {
  GTB_RETURN_IF_ERROR(
      CheckText(b.display_name, StrCat(field, ".display_name"), {.max_bytes = kMaxNameBytes}));
  GTB_RETURN_IF_ERROR(CheckText(b.description, StrCat(field, ".description"),
                                {.max_bytes = kMaxDescriptionBytes, .allow_empty = true,
                                 .allow_newlines = true}));
  if (b.metrics.size() > kMaxMetricsPerBenchmark) {
    return absl::InvalidArgumentError(
        StrCat(field, ".metrics: at most ", kMaxMetricsPerBenchmark, " columns"));
  }
  if (!(b.min_hidden_pose_share >= 0 && b.min_hidden_pose_share <= 1)) {
    return absl::InvalidArgumentError(StrCat(field, ".min_hidden_pose_share: must be in [0, 1]"));
  }
  if (!(b.min_hidden_duration_share >= 0 && b.min_hidden_duration_share <= 1)) {
    return absl::InvalidArgumentError(
        StrCat(field, ".min_hidden_duration_share: must be in [0, 1]"));
  }
  if (b.quota_per_24h < 0) {
    return absl::InvalidArgumentError(
        StrCat(field, ".submission_quota_per_24h: must not be negative"));
  }
  if (b.failed_quota_per_24h < 0) {
    return absl::InvalidArgumentError(StrCat(field, ".failed_quota_per_24h: must not be negative"));
  }
  return absl::OkStatus();
}

absl::Status ValidateSequenceText(const Sequence& s, std::string_view field) {
  return CheckText(s.description, StrCat(field, ".description"),
                   {.max_bytes = kMaxDescriptionBytes, .allow_empty = true, .allow_newlines = true});
}

}  // namespace gtbench
