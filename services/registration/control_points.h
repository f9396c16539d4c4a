// The control-point error of a registered map against surveyed points (the
// Irma3D evaluation): the same named targets measured in the map and by a
// total station, matched by id, optionally after a rigid (Umeyama SE(3))
// alignment of the map onto the survey, since the two frames differ.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include <Eigen/Core>

namespace gtbench::registration {

struct ControlPoint {
  std::string id;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m
  int line = 0;                                        // in its file, for messages
};

// Text with a header line naming at least id, x, y, z (any order, case-
// insensitive; other columns ignored), then one point per line. Fields are
// separated by commas when the header holds one, else by blanks. Blank lines
// and lines starting with `#` are skipped; CRLF and a UTF-8 BOM are accepted.
// INVALID_ARGUMENT naming `name` and the line: a missing or repeated column,
// a row with a different field count, an empty or non-printable id, a
// duplicate id (both lines named), a non-finite or malformed number, a line
// over 4096 bytes.
absl::StatusOr<std::vector<ControlPoint>> ParseControlPoints(std::string_view content,
                                                             std::string_view name);

enum class ControlPointAlign { kNone, kRigid };

struct ControlPointResidual {
  std::string id;
  Eigen::Vector3d delta_m = Eigen::Vector3d::Zero();  // T_survey_map * measured - surveyed
  double error_m = 0;                                 // |delta_m|
};

struct ControlPointReport {
  std::vector<ControlPointResidual> residuals;  // matched points, in surveyed order
  std::vector<std::string> unmatched_measured;  // in file order
  std::vector<std::string> unmatched_surveyed;
  double rmse_m = 0;
  double mean_m = 0;
  double median_m = 0;  // the mean of the two middle errors for an even count
  double max_m = 0;
  std::string max_id;  // the first of equal maxima, in surveyed order
  // Identity for kNone; for kRigid the rotation and translation minimising
  // sum |surveyed - T * measured|^2.
  Eigen::Matrix4d T_survey_map = Eigen::Matrix4d::Identity();
};

// Matches by id (exact, case-sensitive). FAILED_PRECONDITION when fewer than
// 1 (none) or 3 (rigid) ids match, or the matched points are collinear
// (rigid). Points whose id is in one list only are reported, not an error.
absl::StatusOr<ControlPointReport> CompareControlPoints(const std::vector<ControlPoint>& measured,
                                                        const std::vector<ControlPoint>& surveyed,
                                                        ControlPointAlign align);

}  // namespace gtbench::registration
