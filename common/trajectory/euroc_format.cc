// EuRoC MAV ground-truth CSV: "timestamp [ns],p_x,p_y,p_z,q_w,q_x,q_y,q_z,..."
// with integer nanoseconds, the quaternion w first, '#' header lines; the
// columns after the pose (velocities, biases) are not read.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "common/trajectory/formats_internal.h"
#include "common/trajectory/pose_sink.h"
#include "common/text/text_fields.h"
#include "common/trajectory/trajectory.h"

namespace gtbench::internal {
namespace {

constexpr std::array<std::string_view, 8> kEurocPoseColumns = {"timestamp", "p_x", "p_y", "p_z",
                                                               "q_w",       "q_x", "q_y", "q_z"};
constexpr LineLayout kEurocLayout = {Separator::kComma, kEurocPoseColumns, FieldType::kInt64,
                                     /*extra_columns_allowed=*/true};
constexpr std::string_view kEurocHeader =
    "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],"
    "q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []\n";
constexpr size_t kMinEurocLineBytes = 2 * kEurocPoseColumns.size();  // "0,0,0,0,1,0,0,0\n"
constexpr size_t kMaxEurocLineBytes = 21 + 7 * 25;

absl::Status ParseEurocLine(const SourceLine& at, std::string_view line, PoseSink* sink) {
  FieldCursor fields(line, kEurocLayout.separator);
  int64_t stamp_ns;
  double p[3], q[4];  // q as the file orders it: w x y z
  // The columns after q_z are not read.
  if (!(fields.NextInt64(&stamp_ns) && fields.NextDouble(&p[0]) && fields.NextDouble(&p[1]) &&
        fields.NextDouble(&p[2]) && fields.NextDouble(&q[0]) && fields.NextDouble(&q[1]) &&
        fields.NextDouble(&q[2]) && fields.NextDouble(&q[3]))) {
    return DiagnoseLine(at, line, kEurocLayout);
  }
  return AppendStampedPose(at, stamp_ns, Eigen::Vector3d(p[0], p[1], p[2]),
                           Eigen::Quaterniond(q[0], q[1], q[2], q[3]), StampUnit::kNanoseconds,
                           sink);
}

}  // namespace

const FormatReader kEurocReader = {ParseEurocLine, kMinEurocLineBytes, /*stamped=*/true};

std::string FormatEuroc(const Trajectory& trajectory) {
  std::string out(kEurocHeader);
  out.reserve(kEurocHeader.size() + trajectory.size() * kMaxEurocLineBytes);
  for (size_t i = 0; i < trajectory.size(); ++i) {
    absl::StrAppend(&out, trajectory.stamps_ns[i]);
    for (const double v : trajectory.positions[i]) {
      out += ',';
      AppendDouble(v, &out);
    }
    const Eigen::Quaterniond q(trajectory.rotations[i]);
    for (const double v : {q.w(), q.x(), q.y(), q.z()}) {
      out += ',';
      AppendDouble(v, &out);
    }
    out += '\n';
  }
  return out;
}

}  // namespace gtbench::internal
