#include "common/trajectory/formats.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"
#include "common/text/decimal_stamp.h"
#include "common/trajectory/formats_internal.h"
#include "common/trajectory/pose_checks.h"
#include "common/trajectory/stream_parser.h"
#include "common/text/text_fields.h"
#include "common/trajectory/trajectory.h"

namespace gtbench {
namespace {

using text::LineError;
using text::SourceLine;

// Files are read and parsed this much at a time: large enough that the
// syscalls do not show, small enough to stay in cache.
constexpr size_t kReadBlockBytes = 64 * 1024;

struct FileCloser {
  void operator()(std::FILE* file) const { std::fclose(file); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

absl::Status FileError(int error_number, const std::string& path, std::string_view action) {
  return absl::ErrnoToStatus(error_number,
                             absl::StrCat(path, ": cannot ", text::AsAbsl(action)));
}

// What FormatTrajectory promises the writers (formats_internal.h).
absl::Status CheckWritable(const Trajectory& trajectory, TrajectoryFormat format) {
  const size_t n = trajectory.size();
  if (n == 0) return absl::InvalidArgumentError("trajectory has no poses to write");
  if (trajectory.rotations.size() != n) {
    return absl::InvalidArgumentError(absl::StrCat("trajectory has ", n, " positions but ",
                                                   trajectory.rotations.size(), " rotations"));
  }
  if (trajectory.has_stamps() && trajectory.stamps_ns.size() != n) {
    return absl::InvalidArgumentError(
        absl::StrCat("trajectory has ", n, " poses but ", trajectory.stamps_ns.size(), " stamps"));
  }
  if (format != TrajectoryFormat::kKitti && !trajectory.has_stamps()) {
    return absl::InvalidArgumentError(absl::StrCat(text::AsAbsl(TrajectoryFormatName(format)),
                                                   " needs stamps; the trajectory has none"));
  }
  for (size_t i = 0; i < n; ++i) {
    if (!trajectory.positions[i].allFinite() || !trajectory.rotations[i].allFinite()) {
      return absl::InvalidArgumentError(absl::StrCat("pose ", i, " is not finite"));
    }
    if (!internal::IsNearRotation(trajectory.rotations[i])) {
      return absl::InvalidArgumentError(absl::StrCat(
          "pose ", i, ": rotation is ", internal::RotationProblem(trajectory.rotations[i])));
    }
    if (i > 0 && trajectory.has_stamps() &&
        trajectory.stamps_ns[i] < trajectory.stamps_ns[i - 1]) {
      return absl::InvalidArgumentError(absl::StrCat("stamp ", i, " (", trajectory.stamps_ns[i],
                                                     " ns) is before the previous one (",
                                                     trajectory.stamps_ns[i - 1], " ns)"));
    }
  }
  return absl::OkStatus();
}

}  // namespace

namespace internal {

const FormatReader* ReaderFor(TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kTum:
      return &kTumReader;
    case TrajectoryFormat::kKitti:
      return &kKittiReader;
    case TrajectoryFormat::kEuroc:
      return &kEurocReader;
    case TrajectoryFormat::kAuto:
      break;
  }
  return nullptr;
}

absl::StatusOr<TrajectoryFormat> DetectFormatOfLine(const SourceLine& at, std::string_view line) {
  if (line.find(',') != std::string_view::npos) return TrajectoryFormat::kEuroc;
  const size_t columns = SplitWhitespace(line, {});
  if (columns == 12) return TrajectoryFormat::kKitti;
  if (columns == 8) return TrajectoryFormat::kTum;
  return LineError(at, absl::StrCat("cannot tell the format: found ", columns,
                                    " columns, expected 8 (TUM), 12 (KITTI) or a "
                                    "comma-separated EuRoC line"));
}

}  // namespace internal

absl::StatusOr<TrajectoryFormat> DetectTrajectoryFormat(std::string_view content,
                                                        std::string_view source_name) {
  text::LineReader lines(content);
  std::string_view line;
  while (lines.Next(&line)) {
    if (text::IsBlankOrComment(line)) continue;
    return internal::DetectFormatOfLine(SourceLine{source_name, lines.line_number()}, line);
  }
  return text::NoPosesError(source_name);
}

std::string RepeatedStampWarning(std::string_view source_name, TrajectoryFormat format,
                                 const RepeatedStamp& repeat) {
  const std::string stamp = format == TrajectoryFormat::kEuroc
                                ? absl::StrCat(repeat.stamp_ns, " ns")
                                : FormatDecimalSeconds(repeat.stamp_ns) + " s";
  return absl::StrCat(text::AsAbsl(source_name), ":", repeat.line, ": stamp ", stamp,
                      " repeats line ", repeat.previous_line,
                      "'s; both poses kept, as evo keeps them");
}

absl::StatusOr<Trajectory> ParseTrajectory(std::string_view content, TrajectoryFormat format,
                                           std::string_view source_name,
                                           const ReadOptions& options, ReadReport* report) {
  TrajectoryStreamParser parser(format, source_name, options, content.size());
  GTB_RETURN_IF_ERROR(parser.Feed(content));
  GTB_ASSIGN_OR_RETURN(Trajectory trajectory, parser.Finish());
  if (report != nullptr) *report = parser.report();
  return trajectory;
}

absl::StatusOr<Trajectory> ReadTrajectoryFile(const std::string& path, TrajectoryFormat format,
                                              const ReadOptions& options, ReadReport* report) {
  File file(std::fopen(path.c_str(), "rb"));
  if (file == nullptr) {
    if (errno == ENOENT) return absl::NotFoundError(absl::StrCat(path, ": no such file"));
    return FileError(errno, path, "open");
  }
  uint64_t size = 0;
  struct stat info;
  if (fstat(fileno(file.get()), &info) == 0 && S_ISREG(info.st_mode)) {
    size = static_cast<uint64_t>(info.st_size);
  }
  TrajectoryStreamParser parser(format, path, options, size);
  std::vector<char> buffer(kReadBlockBytes);
  size_t read;
  while ((read = std::fread(buffer.data(), 1, buffer.size(), file.get())) > 0) {
    GTB_RETURN_IF_ERROR(parser.Feed(std::string_view(buffer.data(), read)));
  }
  if (std::ferror(file.get())) return FileError(errno, path, "read");
  GTB_ASSIGN_OR_RETURN(Trajectory trajectory, parser.Finish());
  if (report != nullptr) *report = parser.report();
  return trajectory;
}

absl::StatusOr<std::string> FormatTrajectory(const Trajectory& trajectory,
                                             TrajectoryFormat format) {
  if (format == TrajectoryFormat::kAuto) {
    format = trajectory.has_stamps() ? TrajectoryFormat::kTum : TrajectoryFormat::kKitti;
  }
  GTB_RETURN_IF_ERROR(CheckWritable(trajectory, format));
  switch (format) {
    case TrajectoryFormat::kTum:
      return internal::FormatTum(trajectory);
    case TrajectoryFormat::kKitti:
      return internal::FormatKitti(trajectory);
    case TrajectoryFormat::kEuroc:
      return internal::FormatEuroc(trajectory);
    case TrajectoryFormat::kAuto:
      break;
  }
  return absl::InvalidArgumentError("invalid trajectory format");
}

absl::Status WriteTrajectoryFile(const std::string& path, const Trajectory& trajectory,
                                 TrajectoryFormat format) {
  GTB_ASSIGN_OR_RETURN(const std::string content, FormatTrajectory(trajectory, format));
  File file(std::fopen(path.c_str(), "wb"));
  if (file == nullptr) return FileError(errno, path, "open for writing");
  if (std::fwrite(content.data(), 1, content.size(), file.get()) != content.size()) {
    return FileError(errno, path, "write");
  }
  // fclose flushes: its failure is a failed write.
  if (std::fclose(file.release()) != 0) return FileError(errno, path, "write");
  return absl::OkStatus();
}

}  // namespace gtbench
