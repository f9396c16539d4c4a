#include "common/trajectory/pose_sink.h"

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "common/text/decimal_stamp.h"
#include "common/text/text_fields.h"

namespace gtbench::internal {
namespace {

std::string StampText(int64_t stamp_ns, StampUnit unit) {
  return unit == StampUnit::kSeconds ? FormatDecimalSeconds(stamp_ns) + " s"
                                     : std::to_string(stamp_ns) + " ns";
}

}  // namespace

absl::Status StampOrderError(const SourceLine& at, int64_t stamp_ns, StampUnit unit,
                             const PoseSink& sink) {
  const int64_t previous = sink.trajectory.stamps_ns.back();
  std::string message =
      absl::StrCat("timestamp ", StampText(stamp_ns, unit), " is not after the previous one, ",
                   StampText(previous, unit), " (line ", sink.previous_line, ")");
  if (stamp_ns == previous) {
    // The one case a caller can choose to accept: say how.
    message +=
        ": a repeated stamp; pass --allow-repeated-stamps (CLI) or allow_repeated_stamps "
        "(upload) to keep such poses as evo does";
  }
  return LineError(at, message);
}

void NoteRepeatedStamp(const SourceLine& at, int64_t stamp_ns, PoseSink* sink) {
  ReadReport& report = sink->report;
  if (report.repeated_stamps.size() < kMaxListedRepeatedStamps) {
    report.repeated_stamps.push_back({at.number, sink->previous_line, stamp_ns});
  }
  ++report.repeated_stamp_count;
}

}  // namespace gtbench::internal
