// KITTI odometry poses: 12 numbers per line, the 3x4 [R|t] row-major, no
// stamps (row i pairs with row i of the other file).
#include <array>
#include <cstddef>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "common/trajectory/formats_internal.h"
#include "common/trajectory/pose_checks.h"
#include "common/trajectory/pose_sink.h"
#include "common/text/text_fields.h"
#include "common/trajectory/trajectory.h"

namespace gtbench::internal {
namespace {

constexpr size_t kKittiColumnCount = 12;
constexpr std::array<std::string_view, kKittiColumnCount> kKittiColumns = {
    "r11", "r12", "r13", "tx", "r21", "r22", "r23", "ty", "r31", "r32", "r33", "tz"};
constexpr LineLayout kKittiLayout = {Separator::kWhitespace, kKittiColumns, FieldType::kDouble,
                                     /*extra_columns_allowed=*/false};
constexpr size_t kMinKittiLineBytes = 2 * kKittiColumnCount;
constexpr size_t kMaxKittiLineBytes = kKittiColumnCount * 25;

absl::Status ParseKittiLine(const SourceLine& at, std::string_view line, PoseSink* sink) {
  FieldCursor fields(line, kKittiLayout.separator);
  Eigen::Matrix<double, 3, 4, Eigen::RowMajor> T;
  bool ok = true;
  for (size_t c = 0; c < kKittiColumnCount && ok; ++c) ok = fields.NextDouble(T.data() + c);
  if (!ok || !fields.AtEnd()) return DiagnoseLine(at, line, kKittiLayout);
  // Kept unprojected, as evo and the devkit keep it; only a gross error fails.
  const Eigen::Matrix3d R = T.leftCols<3>();
  if (!IsNearRotation(R)) return LineError(at, absl::StrCat("rotation is ", RotationProblem(R)));
  sink->trajectory.positions.push_back(T.col(3));
  sink->trajectory.rotations.push_back(R);
  return absl::OkStatus();
}

}  // namespace

const FormatReader kKittiReader = {ParseKittiLine, kMinKittiLineBytes, /*stamped=*/false};

std::string FormatKitti(const Trajectory& trajectory) {
  std::string out;
  out.reserve(trajectory.size() * kMaxKittiLineBytes);
  for (size_t i = 0; i < trajectory.size(); ++i) {
    const Eigen::Matrix3d& R = trajectory.rotations[i];
    const Eigen::Vector3d& t = trajectory.positions[i];
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col) {
        AppendDouble(R(row, col), &out);
        out += ' ';
      }
      AppendDouble(t[row], &out);
      out += row < 2 ? ' ' : '\n';
    }
  }
  return out;
}

}  // namespace gtbench::internal
