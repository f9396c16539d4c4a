#include "services/registration/control_points.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <unordered_map>

#include <Eigen/Eigenvalues>

#include "common/geometry/umeyama.h"
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "common/strings/text_safety.h"

namespace gtbench::registration {
namespace {

constexpr size_t kMaxLineBytes = 4096;

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsBlank(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> SplitFields(std::string_view line, bool commas) {
  std::vector<std::string_view> fields;
  if (commas) {
    size_t start = 0;
    while (true) {
      const size_t comma = line.find(',', start);
      fields.push_back(Trim(line.substr(start, comma == line.npos ? line.npos : comma - start)));
      if (comma == line.npos) return fields;
      start = comma + 1;
    }
  }
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsBlank(line[i])) ++i;
    const size_t start = i;
    while (i < line.size() && !IsBlank(line[i])) ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
  return fields;
}

std::string Lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

absl::StatusOr<double> ParseCoordinate(std::string_view field, std::string_view where,
                                       std::string_view column) {
  const std::string text(field);
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size()) {
    return absl::InvalidArgumentError(
        StrCat(where, ": ", column, " ", QuoteForMessage(field), " is not a number"));
  }
  if (!std::isfinite(v)) {
    return absl::InvalidArgumentError(
        StrCat(where, ": ", column, " ", QuoteForMessage(field), " is not finite"));
  }
  return v;
}

// True when the points span less than a plane: the rotation about their line
// (or point) would be arbitrary.
bool Collinear(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) scatter += (p - mean) * (p - mean).transpose();
  const Eigen::Vector3d eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues();
  return !(eig[1] > 1e-12 * eig[2]);  // ascending; also true for all-zero scatter
}

}  // namespace

absl::StatusOr<std::vector<ControlPoint>> ParseControlPoints(std::string_view content,
                                                             std::string_view name) {
  if (content.substr(0, 3) == "\xEF\xBB\xBF") content.remove_prefix(3);
  std::vector<ControlPoint> points;
  std::unordered_map<std::string, int> line_of_id;
  bool have_header = false;
  bool commas = false;
  size_t columns = 0;
  size_t id_col = 0;
  size_t xyz_col[3] = {0, 0, 0};
  int line_no = 0;
  size_t pos = 0;
  while (pos < content.size()) {
    const size_t newline = content.find('\n', pos);
    const std::string_view raw =
        content.substr(pos, newline == content.npos ? content.npos : newline - pos);
    pos = newline == content.npos ? content.size() : newline + 1;
    ++line_no;
    const std::string where = StrCat(name, ":", line_no);
    if (raw.size() > kMaxLineBytes) {
      return absl::InvalidArgumentError(
          StrCat(where, ": line of ", raw.size(), " bytes exceeds ", kMaxLineBytes));
    }
    const std::string_view line = Trim(raw);
    if (line.empty() || line.front() == '#') continue;
    if (!have_header) {
      have_header = true;
      commas = line.find(',') != line.npos;
      const std::vector<std::string_view> names = SplitFields(line, commas);
      columns = names.size();
      const char* wanted[4] = {"id", "x", "y", "z"};
      size_t* slot[4] = {&id_col, &xyz_col[0], &xyz_col[1], &xyz_col[2]};
      for (int w = 0; w < 4; ++w) {
        int found = 0;
        for (size_t c = 0; c < names.size(); ++c) {
          if (Lower(names[c]) != wanted[w]) continue;
          if (++found > 1) {
            return absl::InvalidArgumentError(
                StrCat(where, ": column \"", wanted[w], "\" appears twice in the header"));
          }
          *slot[w] = c;
        }
        if (found == 0) {
          return absl::InvalidArgumentError(StrCat(where, ": the header ", QuoteForMessage(line),
                                                   " has no column \"", wanted[w],
                                                   "\" (needs id, x, y, z)"));
        }
      }
      continue;
    }
    const std::vector<std::string_view> fields = SplitFields(line, commas);
    if (fields.size() != columns) {
      return absl::InvalidArgumentError(
          StrCat(where, ": expected ", columns, " fields as in the header, found ", fields.size()));
    }
    ControlPoint point;
    point.id = std::string(fields[id_col]);
    point.line = line_no;
    if (point.id.empty()) return absl::InvalidArgumentError(StrCat(where, ": empty id"));
    if (const absl::Status text = CheckText(point.id, "id", TextRule{}); !text.ok()) {
      return absl::InvalidArgumentError(
          StrCat(where, ": id ", QuoteForMessage(point.id), ": ", text.message()));
    }
    const char* axis_name[3] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) {
      GTB_ASSIGN_OR_RETURN(point.position[a],
                           ParseCoordinate(fields[xyz_col[a]], where, axis_name[a]));
    }
    const auto [it, inserted] = line_of_id.emplace(point.id, line_no);
    if (!inserted) {
      return absl::InvalidArgumentError(StrCat(where, ": duplicate id ", QuoteForMessage(point.id),
                                               " (first on line ", it->second, ")"));
    }
    points.push_back(std::move(point));
  }
  if (!have_header) {
    return absl::InvalidArgumentError(StrCat(name, ": no header line (needs id, x, y, z)"));
  }
  if (points.empty()) {
    return absl::InvalidArgumentError(StrCat(name, ": no control points after the header"));
  }
  return points;
}

absl::StatusOr<ControlPointReport> CompareControlPoints(const std::vector<ControlPoint>& measured,
                                                        const std::vector<ControlPoint>& surveyed,
                                                        ControlPointAlign align) {
  std::unordered_map<std::string_view, size_t> measured_index;
  for (size_t i = 0; i < measured.size(); ++i) measured_index.emplace(measured[i].id, i);
  std::unordered_map<std::string_view, size_t> surveyed_index;
  for (size_t i = 0; i < surveyed.size(); ++i) surveyed_index.emplace(surveyed[i].id, i);

  ControlPointReport report;
  std::vector<Eigen::Vector3d> map_points, survey_points;
  std::vector<const std::string*> ids;
  for (const ControlPoint& s : surveyed) {
    const auto it = measured_index.find(s.id);
    if (it == measured_index.end()) {
      report.unmatched_surveyed.push_back(s.id);
      continue;
    }
    map_points.push_back(measured[it->second].position);
    survey_points.push_back(s.position);
    ids.push_back(&s.id);
  }
  for (const ControlPoint& m : measured) {
    if (!surveyed_index.contains(m.id)) report.unmatched_measured.push_back(m.id);
  }
  const size_t needed = align == ControlPointAlign::kRigid ? 3 : 1;
  if (map_points.size() < needed) {
    return absl::FailedPreconditionError(
        StrCat(map_points.size(), " control point ids match between the two files; ",
               align == ControlPointAlign::kRigid ? "the rigid alignment needs" : "need",
               " at least ", needed));
  }
  if (align == ControlPointAlign::kRigid) {
    if (Collinear(map_points) || Collinear(survey_points)) {
      return absl::FailedPreconditionError(
          StrCat("the ", map_points.size(),
                 " matched control points are collinear: the rigid alignment is undetermined"));
    }
    GTB_ASSIGN_OR_RETURN(const Sim3 T, AlignUmeyama(map_points, survey_points, false));
    report.T_survey_map.topLeftCorner<3, 3>() = T.rotation;
    report.T_survey_map.topRightCorner<3, 1>() = T.translation;
    for (Eigen::Vector3d& p : map_points) p = T * p;
  }
  std::vector<double> errors;
  double sum = 0, sum_sq = 0;
  for (size_t i = 0; i < map_points.size(); ++i) {
    ControlPointResidual r;
    r.id = *ids[i];
    r.delta_m = map_points[i] - survey_points[i];
    r.error_m = r.delta_m.norm();
    if (r.error_m > report.max_m || i == 0) {
      report.max_m = r.error_m;
      report.max_id = r.id;
    }
    sum += r.error_m;
    sum_sq += r.error_m * r.error_m;
    errors.push_back(r.error_m);
    report.residuals.push_back(std::move(r));
  }
  const double n = static_cast<double>(errors.size());
  report.mean_m = sum / n;
  report.rmse_m = std::sqrt(sum_sq / n);
  std::sort(errors.begin(), errors.end());
  const size_t mid = errors.size() / 2;
  report.median_m = errors.size() % 2 == 1 ? errors[mid] : 0.5 * (errors[mid - 1] + errors[mid]);
  return report;
}

}  // namespace gtbench::registration
