// TUM RGB-D trajectories: "t tx ty tz qx qy qz qw" per line, t in decimal
// seconds, the Hamilton quaternion with w last, '#' comments.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "absl/status/status.h"
#include "common/text/decimal_stamp.h"
#include "common/trajectory/formats_internal.h"
#include "common/trajectory/pose_sink.h"
#include "common/text/text_fields.h"
#include "common/trajectory/trajectory.h"

namespace gtbench::internal {
namespace {

constexpr std::array<std::string_view, 8> kTumColumns = {"t",  "tx", "ty", "tz",
                                                         "qx", "qy", "qz", "qw"};
constexpr LineLayout kTumLayout = {Separator::kWhitespace, kTumColumns, FieldType::kSecondsToNs,
                                   /*extra_columns_allowed=*/false};
constexpr size_t kMinTumLineBytes = 2 * kTumColumns.size();  // "0 0 0 0 0 0 0 1\n"
// "1305031102.175304000 " + 7 shortest doubles of up to 24 chars + spaces.
constexpr size_t kMaxTumLineBytes = 32 + 7 * 25;

absl::Status ParseTumLine(const SourceLine& at, std::string_view line, PoseSink* sink) {
  FieldCursor fields(line, kTumLayout.separator);
  int64_t stamp_ns;
  double t[3], q[4];  // q as the file orders it: x y z w
  if (!(fields.NextSecondsToNs(&stamp_ns) && fields.NextDouble(&t[0]) &&
        fields.NextDouble(&t[1]) && fields.NextDouble(&t[2]) && fields.NextDouble(&q[0]) &&
        fields.NextDouble(&q[1]) && fields.NextDouble(&q[2]) && fields.NextDouble(&q[3]) &&
        fields.AtEnd())) {
    return DiagnoseLine(at, line, kTumLayout);
  }
  // Eigen's constructor takes w first.
  return AppendStampedPose(at, stamp_ns, Eigen::Vector3d(t[0], t[1], t[2]),
                           Eigen::Quaterniond(q[3], q[0], q[1], q[2]), StampUnit::kSeconds, sink);
}

}  // namespace

const FormatReader kTumReader = {ParseTumLine, kMinTumLineBytes, /*stamped=*/true};

std::string FormatTum(const Trajectory& trajectory) {
  std::string out;
  out.reserve(trajectory.size() * kMaxTumLineBytes);
  for (size_t i = 0; i < trajectory.size(); ++i) {
    AppendDecimalSeconds(trajectory.stamps_ns[i], &out);
    for (const double v : trajectory.positions[i]) {
      out += ' ';
      AppendDouble(v, &out);
    }
    const Eigen::Quaterniond q(trajectory.rotations[i]);
    for (const double v : {q.x(), q.y(), q.z(), q.w()}) {
      out += ' ';
      AppendDouble(v, &out);
    }
    out += '\n';
  }
  return out;
}

}  // namespace gtbench::internal
