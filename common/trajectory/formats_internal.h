// One line parser and one writer per file format, behind the dispatch in
// formats.cc and stream_parser.cc. Line parsers take a line that is neither
// blank nor a comment, without its terminator; writers take a trajectory
// that formats.cc has checked (consistent sizes, finite values, rotations,
// increasing stamps, and stamps present for TUM and EuRoC).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/trajectory/formats.h"
#include "common/trajectory/pose_sink.h"
#include "common/text/text_fields.h"
#include "common/trajectory/trajectory.h"

namespace gtbench::internal {

struct FormatReader {
  // Appends the line's pose to `sink`, or says why the line is wrong.
  absl::Status (*parse_line)(const SourceLine& at, std::string_view line, PoseSink* sink);
  // The shortest data line with its newline ("0 0 0 0 0 0 0 1\n"): caps
  // how many poses a text of some size can hold, for reservations.
  size_t min_line_bytes;
  bool stamped;
};

extern const FormatReader kTumReader;
extern const FormatReader kKittiReader;
extern const FormatReader kEurocReader;

// The reader of TUM, KITTI or EuRoC; nullptr for kAuto.
const FormatReader* ReaderFor(TrajectoryFormat format);

// The format of a file whose first data line is `line` (DetectTrajectoryFormat).
absl::StatusOr<TrajectoryFormat> DetectFormatOfLine(const SourceLine& at, std::string_view line);

std::string FormatTum(const Trajectory& trajectory);
std::string FormatKitti(const Trajectory& trajectory);
std::string FormatEuroc(const Trajectory& trajectory);

}  // namespace gtbench::internal
