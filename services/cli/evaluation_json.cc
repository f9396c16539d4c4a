#include "services/cli/evaluation_json.h"

namespace gtbench {

nlohmann::json ErrorStatsToJson(const ErrorStats& s) {
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"std", s.std},
          {"min", s.min},   {"max", s.max},   {"sse", s.sse}};
}

nlohmann::json Sim3ToJson(const Sim3& T) {
  nlohmann::json rotation = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rotation.push_back({T.rotation(r, 0), T.rotation(r, 1), T.rotation(r, 2)});
  return {{"rotation", rotation},
          {"translation", {T.translation.x(), T.translation.y(), T.translation.z()}},
          {"scale", T.scale}};
}

nlohmann::json EvaluationToJson(const Evaluation& e, bool with_series) {
  using nlohmann::json;
  json out = {
      {"metric", MetricKindName(e.metric)},
      {"relation", e.metric == MetricKind::kKitti ? "trans" : PoseRelationName(e.relation)},
      {"matched_poses", e.matched_poses},
      {"error_count", e.series.errors.size()},
      {"stats", ErrorStatsToJson(e.series.stats)},
  };
  if (e.alignment) out["alignment"] = Sim3ToJson(*e.alignment);
  if (e.kitti) {
    out["translation_error_percent"] = e.kitti->translation_error_percent;
    out["rotation_error_deg_per_100m"] = e.kitti->rotation_error_deg_per_100m;
    json segments = json::array();
    for (const KittiLengthError& l : e.kitti->per_length) {
      segments.push_back({{"length_m", l.length_m},
                          {"count", l.segment_count},
                          {"translation_error_percent", l.translation_error_percent},
                          {"rotation_error_deg_per_100m", l.rotation_error_deg_per_100m}});
    }
    out["segments"] = segments;
  }
  if (with_series) {
    out["errors"] = e.series.errors;
    out["stamps_ns"] = e.series.stamps_ns;
  }
  return out;
}

}  // namespace gtbench
