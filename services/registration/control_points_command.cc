#include "services/registration/control_points_command.h"

#include <cstdint>
#include <exception>
#include <filesystem>
#include <ostream>
#include <system_error>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "common/pointcloud/formats.h"
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "common/strings/text_safety.h"
#include "services/registration/command_line.h"

namespace gtbench::registration {
namespace {

constexpr uintmax_t kMaxFileBytes = 64u << 20;  // a survey is kilobytes; refuse a disk image

absl::StatusOr<std::vector<ControlPoint>> ReadControlPointFile(const std::string& path) {
  std::error_code ec;
  const uintmax_t bytes = std::filesystem::file_size(path, ec);
  if (!ec && bytes > kMaxFileBytes) {
    return absl::InvalidArgumentError(StrCat(path, ": ", bytes, " bytes, more than the ",
                                             kMaxFileBytes, " a control-point file may have"));
  }
  GTB_ASSIGN_OR_RETURN(const std::string content, ReadFileBytes(path));
  return ParseControlPoints(content, path);
}

nlohmann::json Vector3Json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

absl::Status ValidateControlPointsOptions(const ControlPointsOptions& options) {
  if (options.measured_path.empty()) return absl::InvalidArgumentError("--measured is required");
  if (options.surveyed_path.empty()) return absl::InvalidArgumentError("--surveyed is required");
  return absl::OkStatus();
}

absl::StatusOr<std::string> RunControlPoints(const ControlPointsOptions& options) {
  GTB_RETURN_IF_ERROR(ValidateControlPointsOptions(options));
  GTB_ASSIGN_OR_RETURN(const std::vector<ControlPoint> measured,
                       ReadControlPointFile(options.measured_path));
  GTB_ASSIGN_OR_RETURN(const std::vector<ControlPoint> surveyed,
                       ReadControlPointFile(options.surveyed_path));
  absl::StatusOr<ControlPointReport> report =
      CompareControlPoints(measured, surveyed, options.align);
  if (!report.ok()) {
    return absl::Status(report.status().code(),
                        StrCat(options.measured_path, " vs ", options.surveyed_path, ": ",
                               report.status().message()));
  }
  const bool rigid = options.align == ControlPointAlign::kRigid;
  nlohmann::json out;
  out["measured"] = options.measured_path;
  out["surveyed"] = options.surveyed_path;
  out["align"] = rigid ? "rigid" : "none";
  out["matched"] = report->residuals.size();
  out["unmatched_measured"] = report->unmatched_measured;
  out["unmatched_surveyed"] = report->unmatched_surveyed;
  nlohmann::json points = nlohmann::json::array();
  for (const ControlPointResidual& r : report->residuals) {
    points.push_back({{"id", r.id},
                      {"dx", r.delta_m.x()},
                      {"dy", r.delta_m.y()},
                      {"dz", r.delta_m.z()},
                      {"error_m", r.error_m}});
  }
  out["points"] = points;
  out["rmse_m"] = report->rmse_m;
  out["mean_m"] = report->mean_m;
  out["median_m"] = report->median_m;
  out["max_m"] = report->max_m;
  out["max_id"] = report->max_id;
  if (rigid) {
    nlohmann::json T = nlohmann::json::array();
    for (int r = 0; r < 4; ++r) {
      T.push_back(Vector3Json(report->T_survey_map.block<1, 3>(r, 0).transpose()));
      T.back().push_back(report->T_survey_map(r, 3));
    }
    out["T_survey_map"] = T;
  }
  // Ids passed CheckText (valid UTF-8), so the dump cannot throw; replace anyway.
  return out.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

int RunControlPointsCommandLine(int argc, const char* const* argv, std::ostream& out,
                                std::ostream& err) {
  CLI::App app{"gtbench control-points: error of a registered map at surveyed control points",
               "gtbench control-points"};
  ControlPointsOptions options;
  std::string align = "none";
  bool json = false;
  app.add_option("--measured", options.measured_path, "id,x,y,z of the targets found in the map")
      ->required();
  app.add_option("--surveyed", options.surveyed_path, "id,x,y,z of the same targets, surveyed")
      ->required();
  app.add_option("--align", align, "none (compare as given) or rigid (Umeyama SE(3) first)")
      ->capture_default_str();
  app.add_flag("--json", json, "print the result as JSON (the only output form)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ParseFailure(app, e, out, err);
  }
  if (align == "none") {
    options.align = ControlPointAlign::kNone;
  } else if (align == "rigid") {
    options.align = ControlPointAlign::kRigid;
  } else {
    err << "gtbench control-points: --align must be none or rigid, got " << QuoteForMessage(align)
        << "\n";
    return kExitUsage;
  }
  return RunValidated("control-points", options, ValidateControlPointsOptions, RunControlPoints,
                      out, err);
}

}  // namespace gtbench::registration
