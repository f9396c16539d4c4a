// The JSON form of one evaluation, printed by `gtbench score --json`, and the
// pieces of it that `gtbench submission get --json` prints for a server score,
// so that both describe statistics and alignments in one shape (doc/json.md).
#pragma once

#include <nlohmann/json.hpp>

#include "common/geometry/sim3.h"
#include "services/scoring/error_stats.h"
#include "services/scoring/evaluate.h"

namespace gtbench {

// {"rmse", "mean", "median", "std", "min", "max", "sse"}: one flat object.
nlohmann::json ErrorStatsToJson(const ErrorStats& stats);

// {"rotation": [[3], [3], [3]] (rows), "translation": [3], "scale": s}.
nlohmann::json Sim3ToJson(const Sim3& T);

// metric, relation, matched_poses, error_count, stats;
// alignment when aligned; KITTI: translation_error_percent,
// rotation_error_deg_per_100m, segments (per length). With `with_series`,
// errors and stamps_ns too.
nlohmann::json EvaluationToJson(const Evaluation& evaluation, bool with_series);

}  // namespace gtbench
