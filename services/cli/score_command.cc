#include "services/cli/score_command.h"

#include <cstdio>
#include <iostream>
#include <memory>

#include "absl/strings/str_format.h"
#include "common/trajectory/formats.h"
#include "services/cli/exit_codes.h"
#include "services/cli/evaluation_json.h"
#include "services/scoring/model.h"

namespace gtbench::cli {
namespace {

struct ScoreFlags {
  std::string ref, est, ref_format = "auto", est_format = "auto";
  std::string align = "none", relation = "trans", delta_unit = "frames";
  int n_to_align = -1;
  bool align_origin = false, all_pairs = false, json = false, series = false;
  bool allow_repeated_stamps = false;  // the default now; kept for old scripts
  bool strict_stamps = false;
  double t_max_diff_s = 0.01, t_offset_s = 0, delta = 1;
};

void PrintTable(const Evaluation& e) {
  const ErrorStats& s = e.series.stats;
  std::printf("%s (%s), %zu matched poses, %zu errors\n", std::string(MetricKindName(e.metric)).c_str(),
              std::string(PoseRelationName(e.relation)).c_str(), e.matched_poses,
              e.series.errors.size());
  if (e.alignment) {
    const Sim3& T = *e.alignment;
    std::printf("alignment: scale %.9g, translation [%.6f %.6f %.6f]\n", T.scale, T.translation.x(),
                T.translation.y(), T.translation.z());
    for (int r = 0; r < 3; ++r) {
      std::printf("  rotation  [%.9f %.9f %.9f]\n", T.rotation(r, 0), T.rotation(r, 1),
                  T.rotation(r, 2));
    }
  }
  if (e.kitti) {
    std::printf("translation error  %.6f %%\nrotation error     %.6f deg/100m\n",
                e.kitti->translation_error_percent, e.kitti->rotation_error_deg_per_100m);
    std::printf("%10s %8s %14s %18s\n", "length_m", "segments", "trans_err_%", "rot_err_deg/100m");
    for (const auto& l : e.kitti->per_length) {
      std::printf("%10.0f %8zu %14.6f %18.6f\n", l.length_m, l.segment_count,
                  l.translation_error_percent, l.rotation_error_deg_per_100m);
    }
    return;
  }
  const std::pair<const char*, double> rows[] = {{"rmse", s.rmse}, {"mean", s.mean},
                                                 {"median", s.median}, {"std", s.std},
                                                 {"min", s.min}, {"max", s.max}, {"sse", s.sse}};
  for (const auto& [name, value] : rows) std::printf("  %-7s %.9g\n", name, value);
}

// One stderr line per kept repeat (file:line), the first few only.
void WarnRepeatedStamps(const std::string& path, const ReadReport& report) {
  constexpr size_t kShown = 5;
  for (size_t i = 0; i < report.repeated_stamps.size() && i < kShown; ++i) {
    std::cerr << "gtbench score: warning: "
              << RepeatedStampWarning(path, report.format, report.repeated_stamps[i]) << "\n";
  }
  if (report.repeated_stamp_count > kShown) {
    std::cerr << "gtbench score: warning: " << path << ": " << report.repeated_stamp_count - kShown
              << " more repeated stamps kept\n";
  }
  if (report.repeated_stamp_count > 0) {
    std::cerr << "gtbench score: warning: --strict-stamps refuses such files\n";
  }
}

int RunScore(MetricKind metric, const ScoreFlags& f) {
  auto fail = [](int code, auto message) {
    std::cerr << "gtbench score: " << message << "\n";
    return code;
  };
  MetricSpec spec;
  spec.metric = metric;
  auto ref_format = ParseTrajectoryFormat(f.ref_format);
  auto est_format = ParseTrajectoryFormat(f.est_format);
  auto align = ParseAlignmentMode(f.align);
  auto relation = ParsePoseRelation(f.relation);
  auto unit = ParseDeltaUnit(f.delta_unit);
  for (const absl::Status& s : {ref_format.status(), est_format.status(), align.status(),
                                relation.status(), unit.status()}) {
    if (!s.ok()) return fail(kExitUsage, s.message());
  }
  spec.relation = *relation;
  spec.alignment = {*align, f.n_to_align, f.align_origin};
  spec.association = {f.t_max_diff_s, f.t_offset_s};
  spec.rpe.delta = f.delta;
  spec.rpe.delta_unit = *unit;
  spec.rpe.all_pairs = f.all_pairs;
  MetricDefinition definition{"cli", spec,
                              metric == MetricKind::kKitti ? Statistic::kKittiTranslationPercent
                                                           : Statistic::kRmse};
  if (auto valid = ValidateMetricDefinition(definition); !valid.ok()) {
    return fail(kExitUsage, valid.message());
  }

  // As evo does, repeated stamps are kept (with a warning) unless asked not to.
  const ReadOptions read_options{.allow_repeated_stamps = !f.strict_stamps || f.allow_repeated_stamps};
  ReadReport ref_report, est_report;
  auto ref = ReadTrajectoryFile(f.ref, *ref_format, read_options, &ref_report);
  if (!ref.ok()) return fail(kExitBadInput, ref.status().message());
  auto est = ReadTrajectoryFile(f.est, *est_format, read_options, &est_report);
  if (!est.ok()) return fail(kExitBadInput, est.status().message());
  WarnRepeatedStamps(f.ref, ref_report);
  WarnRepeatedStamps(f.est, est_report);
  auto evaluation = Evaluate(*ref, *est, spec);
  // The options were checked above, so what fails here is the data.
  if (!evaluation.ok()) return fail(kExitBadInput, evaluation.status().message());
  if (f.json) {
    std::cout << EvaluationToJson(*evaluation, f.series).dump(2) << "\n";
  } else {
    PrintTable(*evaluation);
  }
  return kExitOk;
}

}  // namespace

void AddScoreCommand(CLI::App& app, int* exit_code, bool full) {
  CLI::App* score = app.add_subcommand("score", "score an estimate against a reference, offline");
  if (!full) return;
  score->require_subcommand(1);
  auto flags = std::make_shared<ScoreFlags>();
  for (const auto& [name, kind, help] :
       {std::tuple{"ape", MetricKind::kApe, "absolute pose error"},
        std::tuple{"rpe", MetricKind::kRpe, "relative pose error"},
        std::tuple{"kitti", MetricKind::kKitti, "KITTI odometry segment errors"}}) {
    CLI::App* sub = score->add_subcommand(name, help);
    ScoreFlags& f = *flags;
    sub->add_option("--ref", f.ref, "reference (ground-truth) file")->required()->check(CLI::ExistingFile);
    sub->add_option("--est", f.est, "estimate file")->required()->check(CLI::ExistingFile);
    sub->add_option("--ref-format", f.ref_format, "tum|kitti|euroc|auto")->capture_default_str();
    sub->add_option("--est-format", f.est_format, "tum|kitti|euroc|auto")->capture_default_str();
    sub->add_option("--align", f.align, "none|se3|sim3|posyaw")->capture_default_str();
    sub->add_option("--n-to-align", f.n_to_align, "align on the first N matched poses (-1: all)");
    sub->add_flag("--align-origin", f.align_origin, "T = P_ref0 * P_est0^-1");
    sub->add_option("--t-max-diff", f.t_max_diff_s, "association tolerance, s")->capture_default_str();
    sub->add_option("--t-offset", f.t_offset_s, "added to the estimate's stamps, s")->capture_default_str();
    sub->add_flag("--allow-repeated-stamps", f.allow_repeated_stamps,
                                       "keep poses whose stamp repeats the previous one, with a "
                                       "warning (the default, as evo does)");
    sub->add_flag("--strict-stamps", f.strict_stamps,
                  "refuse a file whose stamps repeat (exit 3, naming file:line); "
                  "--allow-repeated-stamps overrides it");
    sub->add_flag("--json", f.json, "print one JSON object");
    sub->add_flag("--series", f.series, "with --json: include the error series");
    if (kind != MetricKind::kKitti) {
      sub->add_option("--relation", f.relation,
                      "trans|rot|full|angle_deg|angle_rad|point_distance|point_distance_error_ratio")
          ->capture_default_str();
    }
    if (kind == MetricKind::kRpe) {
      sub->add_option("--delta", f.delta, "pair distance")->capture_default_str();
      sub->add_option("--delta-unit", f.delta_unit, "frames|m|deg|rad")->capture_default_str();
      sub->add_flag("--all-pairs", f.all_pairs, "every pair at the delta, not consecutive ones");
    }
    sub->callback([flags, exit_code, kind = kind] { *exit_code = RunScore(kind, *flags); });
  }
}

}  // namespace gtbench::cli
