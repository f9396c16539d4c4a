// Exact conversion between decimal seconds text ("1305031102.1753",
// "1.403715529112143517e+09") and int64 nanoseconds. A double holds a
// 1.3e9 s stamp only to ~240 ns, so stamps never pass through floating point.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"

namespace gtbench {

// Accepts [+-]digits[.digits][(e|E)[+-]digits] with at least one mantissa
// digit and nothing around it. Digits beyond the 9th decimal round half away
// from zero. Fails with INVALID_ARGUMENT on bad syntax (including "nan" and
// "inf") and OUT_OF_RANGE when the result does not fit int64. The messages do
// not quote `text`; the caller names the token and where it was.
absl::StatusOr<int64_t> ParseDecimalSecondsToNs(std::string_view text);

// The same for the longest number at the start of [begin, end), as
// std::from_chars reads one: `*next` is set past it ("1.5e" stops before the
// 'e'), or to `begin` when there is none.
absl::StatusOr<int64_t> ParseDecimalSecondsPrefix(const char* begin, const char* end,
                                                  const char** next);

// Appends the stamp as seconds with exactly 9 decimals: 1305031102175304000
// -> "1305031102.175304000", -1 -> "-0.000000001".
void AppendDecimalSeconds(int64_t stamp_ns, std::string* out);
std::string FormatDecimalSeconds(int64_t stamp_ns);

}  // namespace gtbench
