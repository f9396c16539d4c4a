#include "common/trajectory/stream_parser.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"
#include "common/trajectory/formats_internal.h"
#include "common/trajectory/fresh_memory.h"
#include "common/trajectory/pose_sink.h"
#include "common/text/text_fields.h"

namespace gtbench {
namespace {

using text::IsSpace;
using text::LineError;
using text::SourceLine;

// A partial line longer than this is surely longer than kMaxLineBytes once
// its byte order mark (line 1) and the "\r" of a "\r\n" are taken off.
constexpr size_t kMaxHeldLineBytes = kMaxLineBytes + text::kUtf8Bom.size() + 1;

absl::Status LongLineError(std::string_view source_name, size_t line_number) {
  return LineError(SourceLine{source_name, line_number},
                   absl::StrCat("line is longer than ", kMaxLineBytes,
                                " bytes and is not a comment"));
}

const char* FindNewline(const char* begin, const char* end) {
  return static_cast<const char*>(std::memchr(begin, '\n', static_cast<size_t>(end - begin)));
}

}  // namespace

TrajectoryStreamParser::TrajectoryStreamParser(TrajectoryFormat format,
                                               std::string_view source_name,
                                               const ReadOptions& options,
                                               uint64_t expected_bytes)
    : format_(format), source_name_(source_name), expected_bytes_(expected_bytes) {
  sink_.allow_repeated_stamps = options.allow_repeated_stamps;
  sink_.report.format = format;
  switch (format) {
    case TrajectoryFormat::kAuto:
      break;
    case TrajectoryFormat::kTum:
    case TrajectoryFormat::kKitti:
    case TrajectoryFormat::kEuroc:
      reader_ = internal::ReaderFor(format);
      break;
    default:
      error_ = absl::InvalidArgumentError("invalid trajectory format");
  }
}

absl::Status TrajectoryStreamParser::Feed(std::string_view bytes) {
  if (finished_) return absl::FailedPreconditionError("trajectory parser fed after Finish");
  if (!error_.ok()) return error_;
  if (absl::Status status = FeedUnlessFailed(bytes); !status.ok()) {
    error_ = status;
    sink_.trajectory = Trajectory();  // nothing of a refused file is kept
    partial_line_ = std::string();
  }
  return error_;
}

absl::Status TrajectoryStreamParser::FeedUnlessFailed(std::string_view bytes) {
  Sample(bytes);
  if (long_line_ != LongLine::kNone) {
    GTB_RETURN_IF_ERROR(ContinueLongLine(&bytes));
    if (long_line_ != LongLine::kNone) return absl::OkStatus();
  }
  if (!partial_line_.empty()) {
    const char* const newline = FindNewline(bytes.data(), bytes.data() + bytes.size());
    if (newline == nullptr) return HoldPartialLine(bytes);
    const auto head = static_cast<size_t>(newline - bytes.data());
    partial_line_.append(bytes.data(), head);
    bytes.remove_prefix(head + 1);
    const absl::Status status = ParseLine(partial_line_);
    partial_line_.clear();
    GTB_RETURN_IF_ERROR(status);
  }
  std::string_view rest;
  GTB_RETURN_IF_ERROR(ParseCompleteLines(bytes, &rest));
  return HoldPartialLine(rest);
}

absl::StatusOr<Trajectory> TrajectoryStreamParser::Finish() {
  if (finished_) return absl::FailedPreconditionError("trajectory parser finished twice");
  finished_ = true;
  if (!error_.ok()) return error_;
  // A long line left open is blank or a comment: nothing to read.
  if (long_line_ == LongLine::kNone && !partial_line_.empty()) {
    absl::Status status = ParseLine(partial_line_);
    partial_line_ = std::string();
    if (!status.ok()) {
      error_ = status;
      sink_.trajectory = Trajectory();
      return status;
    }
  }
  if (sink_.trajectory.empty()) return text::NoPosesError(source_name_);
  return std::move(sink_.trajectory);
}

absl::Status TrajectoryStreamParser::ParseCompleteLines(std::string_view text,
                                                        std::string_view* rest) {
  const char* p = text.data();
  const char* const end = p + text.size();
  for (const char* newline; (newline = FindNewline(p, end)) != nullptr; p = newline + 1) {
    GTB_RETURN_IF_ERROR(ParseLine(std::string_view(p, static_cast<size_t>(newline - p))));
  }
  *rest = std::string_view(p, static_cast<size_t>(end - p));
  return absl::OkStatus();
}

absl::Status TrajectoryStreamParser::ParseLine(std::string_view line) {
  ++line_number_;
  if (line_number_ == 1 && line.substr(0, text::kUtf8Bom.size()) == text::kUtf8Bom) {
    line.remove_prefix(text::kUtf8Bom.size());
  }
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (text::IsBlankOrComment(line)) return absl::OkStatus();
  const SourceLine at{source_name_, line_number_};
  if (line.size() > kMaxLineBytes) return LongLineError(source_name_, line_number_);
  if (reader_ == nullptr) {
    GTB_ASSIGN_OR_RETURN(format_, internal::DetectFormatOfLine(at, line));
    reader_ = internal::ReaderFor(format_);
    sink_.report.format = format_;
    MaybeReserve();
  }
  return reader_->parse_line(at, line, &sink_);
}

absl::Status TrajectoryStreamParser::HoldPartialLine(std::string_view bytes) {
  partial_line_.append(bytes.data(), bytes.size());
  if (partial_line_.size() <= kMaxHeldLineBytes) return absl::OkStatus();
  std::string_view held = partial_line_;
  if (line_number_ == 0 && held.substr(0, text::kUtf8Bom.size()) == text::kUtf8Bom) {
    held.remove_prefix(text::kUtf8Bom.size());
  }
  const auto first = std::find_if(held.begin(), held.end(), [](char c) { return !IsSpace(c); });
  if (first != held.end() && *first != '#') return LongLineError(source_name_, line_number_ + 1);
  long_line_ = first == held.end() ? LongLine::kBlankSoFar : LongLine::kComment;
  partial_line_ = std::string();
  return absl::OkStatus();
}

absl::Status TrajectoryStreamParser::ContinueLongLine(std::string_view* bytes) {
  const char* p = bytes->data();
  const char* const end = p + bytes->size();
  if (long_line_ == LongLine::kBlankSoFar) {
    while (p != end && IsSpace(*p)) ++p;
    if (p != end && *p != '\n') {
      if (*p != '#') return LongLineError(source_name_, line_number_ + 1);
      long_line_ = LongLine::kComment;
    }
  }
  const char* const newline = FindNewline(p, end);
  if (newline == nullptr) {
    bytes->remove_prefix(bytes->size());
    return absl::OkStatus();
  }
  ++line_number_;
  long_line_ = LongLine::kNone;
  bytes->remove_prefix(static_cast<size_t>(newline + 1 - bytes->data()));
  return absl::OkStatus();
}

void TrajectoryStreamParser::Sample(std::string_view bytes) {
  if (reserved_ || expected_bytes_ == 0 || sample_bytes_ >= text::kLineCountSampleBytes) {
    return;
  }
  const std::string_view sample =
      bytes.substr(0, text::kLineCountSampleBytes - sample_bytes_);
  sample_newlines_ += static_cast<size_t>(std::count(sample.begin(), sample.end(), '\n'));
  sample_bytes_ += sample.size();
  MaybeReserve();
}

void TrajectoryStreamParser::MaybeReserve() {
  if (reserved_ || reader_ == nullptr || expected_bytes_ == 0) return;
  const uint64_t full_sample = std::min<uint64_t>(text::kLineCountSampleBytes, expected_bytes_);
  if (sample_bytes_ < full_sample) return;
  reserved_ = true;
  Trajectory& t = sink_.trajectory;
  t.Reserve(text::EstimateLineCount(sample_bytes_, sample_newlines_, expected_bytes_,
                                        reader_->min_line_bytes),
            reader_->stamped);
  internal::AdviseFreshBuffer(t.stamps_ns);
  internal::AdviseFreshBuffer(t.positions);
  internal::AdviseFreshBuffer(t.rotations);
}

}  // namespace gtbench
