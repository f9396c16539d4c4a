// Where the line parsers of every format put the poses they read, with the
// checks that need the previous pose (stamps that go back or repeat). The
// accepting path is inline: it runs once per line.
#pragma once

#include <cstddef>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "absl/status/status.h"
#include "common/trajectory/formats.h"
#include "common/trajectory/pose_checks.h"
#include "common/text/text_fields.h"
#include "common/trajectory/trajectory.h"

namespace gtbench::internal {

// The readers are written in common/text's terms.
using text::AppendDouble;
using text::AsAbsl;
using text::DiagnoseLine;
using text::FieldCursor;
using text::FieldType;
using text::IsBlankOrComment;
using text::LineError;
using text::LineLayout;
using text::NoPosesError;
using text::QuoteToken;
using text::Separator;
using text::SourceLine;
using text::SplitCommas;
using text::SplitWhitespace;
using text::EstimateLineCount;
using text::FormatDouble;
using text::IsSpace;
using text::kUtf8Bom;

struct PoseSink {
  Trajectory trajectory;
  bool allow_repeated_stamps = false;
  size_t previous_line = 0;  // of the last pose
  ReadReport report;
};

// How stamps print in errors and warnings.
enum class StampUnit { kSeconds, kNanoseconds };

// The error for a stamp before the previous one, or equal to it when repeats
// are not allowed (that message says how to keep them).
absl::Status StampOrderError(const SourceLine& at, int64_t stamp_ns, StampUnit unit,
                             const PoseSink& sink);
// Lists a kept repeat in the report.
void NoteRepeatedStamp(const SourceLine& at, int64_t stamp_ns, PoseSink* sink);

// Appends one pose of a stamped format (TUM, EuRoC) after the stamp-order and
// quaternion-norm checks.
inline absl::Status AppendStampedPose(const SourceLine& at, int64_t stamp_ns,
                                      const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                                      StampUnit unit, PoseSink* sink) {
  Trajectory& t = sink->trajectory;
  if (!t.stamps_ns.empty() && stamp_ns <= t.stamps_ns.back()) {
    if (stamp_ns < t.stamps_ns.back() || !sink->allow_repeated_stamps) {
      return StampOrderError(at, stamp_ns, unit, *sink);
    }
    NoteRepeatedStamp(at, stamp_ns, sink);
  }
  if (!HasNearUnitNorm(q)) return LineError(at, QuaternionNormProblem(q));
  t.stamps_ns.push_back(stamp_ns);
  t.positions.push_back(p);
  t.rotations.push_back(RotationFromQuaternion(q));
  sink->previous_line = at.number;
  return absl::OkStatus();
}

}  // namespace gtbench::internal
