#include "services/registration/rotating_table.h"

#include <cmath>
#include <cstdlib>

#include <Eigen/Geometry>

#include "common/strings/str_cat.h"
#include "common/strings/text_safety.h"

namespace gtbench::registration {

Eigen::Matrix4d TableFromScanner(const Eigen::Vector3d& table_center_scanner, double angle_deg) {
  // Exact quarter turns: cos(pi / 2) is 6e-17 in double, which would leave
  // a 1e-16 smear on faces scanned at 90/180/270 degrees.
  double c = 0;
  double s = 0;
  const double turns = angle_deg / 90.0;
  if (turns == std::floor(turns) && std::abs(turns) < 1e9) {
    const long quarter = ((static_cast<long>(turns) % 4) + 4) % 4;
    constexpr double kCos[4] = {1, 0, -1, 0};
    constexpr double kSin[4] = {0, 1, 0, -1};
    c = kCos[quarter];
    s = kSin[quarter];
  } else {
    const double rad = angle_deg * M_PI / 180.0;
    c = std::cos(rad);
    s = std::sin(rad);
  }
  Eigen::Matrix3d R_scanner_table;
  R_scanner_table << c, -s, 0, s, c, 0, 0, 0, 1;
  Eigen::Matrix4d T_table_scanner = Eigen::Matrix4d::Identity();
  T_table_scanner.topLeftCorner<3, 3>() = R_scanner_table.transpose();
  T_table_scanner.topRightCorner<3, 1>() = -R_scanner_table.transpose() * table_center_scanner;
  return T_table_scanner;
}

absl::StatusOr<PointCloud> AssembleTableFaces(const std::vector<TableFace>& faces,
                                              const Eigen::Vector3d& table_center_scanner) {
  if (faces.empty()) return absl::InvalidArgumentError("no faces to assemble");
  if (!table_center_scanner.allFinite()) {
    return absl::InvalidArgumentError("the table centre is not finite");
  }
  PointCloud assembled;
  for (size_t i = 0; i < faces.size(); ++i) {
    if (!std::isfinite(faces[i].angle_deg)) {
      return absl::InvalidArgumentError(StrCat("face ", i, ": the angle is not finite"));
    }
    const PointCloud face_table = TransformPointCloud(
        faces[i].cloud_scanner, TableFromScanner(table_center_scanner, faces[i].angle_deg));
    if (i == 0) {
      assembled = face_table;
    } else {
      AppendPointCloud(face_table, &assembled);
    }
  }
  return assembled;
}

absl::StatusOr<FaceSpec> ParseFaceSpec(std::string_view text) {
  const size_t colon = text.rfind(':');
  if (colon == std::string_view::npos || colon == 0 || colon + 1 == text.size()) {
    return absl::InvalidArgumentError(
        StrCat("--face ", QuoteForMessage(text), ": expected FILE:ANGLE_DEG"));
  }
  FaceSpec spec;
  spec.path = std::string(text.substr(0, colon));
  const std::string angle(text.substr(colon + 1));
  char* end = nullptr;
  spec.angle_deg = std::strtod(angle.c_str(), &end);
  if (end != angle.c_str() + angle.size() || !std::isfinite(spec.angle_deg)) {
    return absl::InvalidArgumentError(StrCat("--face ", QuoteForMessage(text), ": angle ",
                                             QuoteForMessage(angle),
                                             " is not a finite number of degrees"));
  }
  return spec;
}

}  // namespace gtbench::registration
