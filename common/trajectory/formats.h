// Reading and writing trajectory files: TUM, KITTI odometry and EuRoC
// ground-truth CSV. Readers reject a bad file whole, naming file, line and
// reason; they never return a partial trajectory.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "common/strings/vocabulary.h"
#include "common/trajectory/trajectory.h"

namespace gtbench {

enum class TrajectoryFormat { kAuto, kTum, kKitti, kEuroc };
// Case-sensitive names; proto numbers: gtbench.v1.TrajectoryFormat, whose
// UNSPECIFIED means detect (auto).
inline constexpr Vocabulary<TrajectoryFormat, 4> kTrajectoryFormats{
    "trajectory format",
    {{{TrajectoryFormat::kTum, "tum", 1},
      {TrajectoryFormat::kKitti, "kitti", 2},
      {TrajectoryFormat::kEuroc, "euroc", 3},
      {TrajectoryFormat::kAuto, "auto", 0}}},
    TrajectoryFormat::kAuto};
inline absl::StatusOr<TrajectoryFormat> ParseTrajectoryFormat(std::string_view name) {
  return kTrajectoryFormats.Parse(name);
}
inline std::string_view TrajectoryFormatName(TrajectoryFormat format) {
  return kTrajectoryFormats.Name(format);
}

// Guesses the format from the first data line: 12 numbers -> KITTI, commas
// -> EuRoC, 8 numbers -> TUM.
absl::StatusOr<TrajectoryFormat> DetectTrajectoryFormat(std::string_view content,
                                                        std::string_view source_name);

struct ReadOptions {
  // Real recordings repeat a stamp now and then (TUM fr2/desk ground truth,
  // the EuRoC V1_02 estimate); evo keeps such poses. Off by default: the
  // server wants clean files, `gtbench score --allow-repeated-stamps` matches
  // evo on them. Where they were kept, ReadReport says.
  bool allow_repeated_stamps = false;
};

// A pose kept although its stamp equals the previous pose's.
struct RepeatedStamp {
  size_t line = 0;           // 1-based, of the repeating pose
  size_t previous_line = 0;  // of the pose it repeats
  int64_t stamp_ns = 0;
};

// What a reader accepted but a caller may want to warn about.
struct ReadReport {
  // The format read: the detected one when asked for kAuto.
  TrajectoryFormat format = TrajectoryFormat::kAuto;
  // Every repeat kept under allow_repeated_stamps, in file order; only the
  // first kMaxListedRepeatedStamps are listed, so that a hostile file cannot
  // grow this without bound.
  std::vector<RepeatedStamp> repeated_stamps;
  size_t repeated_stamp_count = 0;  // all of them, listed or not
};
inline constexpr size_t kMaxListedRepeatedStamps = 1000;

// The stderr line for one kept repeat, as "file:line: ...":
// "fr2_desk_gt.txt:10863: stamp 1311868229.576000000 s repeats line 10862's;
// both poses kept, as evo keeps them". Stamps print as the format writes
// them (seconds for TUM, nanoseconds for EuRoC).
std::string RepeatedStampWarning(std::string_view source_name, TrajectoryFormat format,
                                 const RepeatedStamp& repeat);

// `source_name` prefixes every error: "fr1.txt:214: expected 8 columns, found 7".
// Quaternions within kMaxQuaternionNormError of unit norm are normalized;
// farther ones are rejected. Stamps must strictly increase (or not decrease,
// with allow_repeated_stamps). A line longer than kMaxLineBytes is refused
// unless it is a comment. `report`, when given, is filled in on success.
// TrajectoryStreamParser (stream_parser.h) reads the same from chunks.
absl::StatusOr<Trajectory> ParseTrajectory(std::string_view content, TrajectoryFormat format,
                                           std::string_view source_name,
                                           const ReadOptions& options = {},
                                           ReadReport* report = nullptr);
// Reads the file in blocks, never holding its whole text.
absl::StatusOr<Trajectory> ReadTrajectoryFile(const std::string& path, TrajectoryFormat format,
                                              const ReadOptions& options = {},
                                              ReadReport* report = nullptr);

// kAuto writes TUM when the trajectory has stamps, KITTI otherwise. Numbers are
// written to round-trip exactly; stamps as exact decimal seconds (TUM) or
// integer nanoseconds (EuRoC). Stamps may repeat but not decrease.
absl::StatusOr<std::string> FormatTrajectory(const Trajectory& trajectory, TrajectoryFormat format);
absl::Status WriteTrajectoryFile(const std::string& path, const Trajectory& trajectory,
                                 TrajectoryFormat format);

inline constexpr double kMaxQuaternionNormError = 1e-2;
// No real pose line comes near this (TUM's longest is ~210 bytes); the cap
// bounds what a streaming reader holds of a line it has not seen end.
inline constexpr size_t kMaxLineBytes = size_t{1} << 20;

}  // namespace gtbench
