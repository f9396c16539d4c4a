#include "drivers/ispace/ispace_csv.h"

#include <array>
#include <cmath>

#include "common/strings/str_cat.h"
#include "common/text/decimal_stamp.h"
#include "common/text/text_fields.h"

namespace gtbench::drivers {
namespace {

using text::FieldCursor;
using text::LineLayout;
using text::LineReader;
using text::Separator;
using text::SourceLine;

constexpr std::array<std::string_view, 14> kColumns = {
    "time_s", "x_m", "y_m", "z_m", "qw", "qx", "qy", "qz", "sigma_x_m", "sigma_y_m", "sigma_z_m",
    "sigma_rx_rad", "sigma_ry_rad", "sigma_rz_rad"};

}  // namespace

absl::StatusOr<std::vector<ISpacePose>> ParseISpaceCsv(std::string_view text,
                                                        std::string_view source_name) {
  const LineLayout layout{Separator::kComma, kColumns, text::FieldType::kSecondsToNs, false};
  std::vector<ISpacePose> poses;
  LineReader reader(text);
  std::string_view line;
  bool first_data_line = true;
  while (reader.Next(&line)) {
    const SourceLine at{source_name, reader.line_number()};
    if (text::IsBlankOrComment(line)) continue;
    size_t start = 0;
    while (start < line.size() && text::IsSpace(line[start])) ++start;
    if (first_data_line && line.substr(start).starts_with("time")) {
      first_data_line = false;
      continue;  // the header
    }
    first_data_line = false;
    FieldCursor cursor(line, Separator::kComma);
    ISpacePose pose;
    double v[13];
    bool ok = cursor.NextSecondsToNs(&pose.stamp_ns);
    for (int i = 0; ok && i < 13; ++i) ok = cursor.NextDouble(&v[i]);
    if (!ok || !cursor.AtEnd()) return text::DiagnoseLine(at, line, layout);
    pose.position_m = Eigen::Vector3d(v[0], v[1], v[2]);
    Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-3) {
      return text::LineError(at, StrCat("quaternion norm ", q.norm(), " is not 1"));
    }
    pose.rotation = q.normalized();
    for (int i = 0; i < 6; ++i) {
      const double sigma = v[7 + i];
      if (sigma < 0) {
        return text::LineError(at, StrCat("column ", 9 + i, " (", kColumns[8 + i], "): sigma ",
                                              sigma, " is negative"));
      }
      pose.covariance(i, i) = sigma * sigma;
    }
    if (!poses.empty() && pose.stamp_ns <= poses.back().stamp_ns) {
      return text::LineError(at, "time does not increase");
    }
    poses.push_back(pose);
  }
  if (poses.empty()) return absl::InvalidArgumentError(StrCat(source_name, ": no poses"));
  return poses;
}

std::string WriteISpaceCsv(const std::vector<ISpacePose>& poses) {
  std::string out;
  for (size_t i = 0; i < kColumns.size(); ++i) StrAppend(&out, i ? "," : "", kColumns[i]);
  out += "\n";
  for (const ISpacePose& p : poses) {
    out += FormatDecimalSeconds(p.stamp_ns);
    const double values[] = {p.position_m.x(), p.position_m.y(), p.position_m.z(),
                             p.rotation.w(),   p.rotation.x(),   p.rotation.y(),
                             p.rotation.z()};
    for (const double value : values) {
      out += ',';
      text::AppendDouble(value, &out);
    }
    for (int i = 0; i < 6; ++i) {
      out += ',';
      text::AppendDouble(std::sqrt(p.covariance(i, i)), &out);
    }
    out += '\n';
  }
  return out;
}

}  // namespace gtbench::drivers
