#include "common/text/decimal_stamp.h"

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace gtbench {
namespace {

constexpr int64_t kDecimalsPerSecond = 9;  // ns
// Exponents beyond this cannot change the outcome (0, or overflow), and the
// cap keeps the arithmetic below far from int64 limits.
constexpr int64_t kMaxExponentMagnitude = 100'000'000;

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

absl::Status SyntaxError() { return absl::InvalidArgumentError("not a decimal number"); }

absl::Status RangeError() { return absl::OutOfRangeError("does not fit int64 nanoseconds"); }

struct NsScales {
  uint64_t factor[kDecimalsPerSecond + 1];        // 10^(9 - decimals)
  uint64_t max_mantissa[kDecimalsPerSecond + 1];  // INT64_MAX / factor
};

constexpr NsScales kNsScales = [] {
  NsScales scales{};
  uint64_t factor = 1;
  for (int64_t decimals = kDecimalsPerSecond; decimals >= 0; --decimals, factor *= 10) {
    scales.factor[decimals] = factor;
    scales.max_mantissa[decimals] = ((uint64_t{1} << 63) - 1) / factor;
  }
  return scales;
}();

// [+-]digits[.digits][(e|E)[+-]digits], split up.
struct DecimalParts {
  bool negative = false;
  std::string_view int_digits;
  std::string_view frac_digits;
  int64_t exponent = 0;
  // All mantissa digits as one integer; wrapped (meaningless) past 19 digits.
  uint64_t mantissa = 0;
};

const char* ScanDigits(const char* p, const char* end, uint64_t* mantissa) {
  uint64_t m = *mantissa;  // a local: stores through *mantissa could alias *p
  for (; p != end && IsDigit(*p); ++p) m = m * 10 + static_cast<uint64_t>(*p - '0');
  *mantissa = m;
  return p;
}

// Reads the longest number at the start of [p, end); returns where it stops,
// or nullptr when there is no mantissa digit. An 'e' without exponent digits
// is not part of the number.
const char* SplitDecimal(const char* p, const char* end, DecimalParts* parts) {
  if (p != end && (*p == '+' || *p == '-')) parts->negative = *p++ == '-';
  const char* const int_begin = p;
  p = ScanDigits(p, end, &parts->mantissa);
  parts->int_digits = std::string_view(int_begin, static_cast<size_t>(p - int_begin));
  if (p != end && *p == '.') {
    const char* const frac_begin = ++p;
    p = ScanDigits(p, end, &parts->mantissa);
    parts->frac_digits = std::string_view(frac_begin, static_cast<size_t>(p - frac_begin));
  }
  if (parts->int_digits.empty() && parts->frac_digits.empty()) return nullptr;
  if (p != end && (*p == 'e' || *p == 'E')) {
    const char* e = p + 1;
    bool negative_exponent = false;
    if (e != end && (*e == '+' || *e == '-')) negative_exponent = *e++ == '-';
    if (e == end || !IsDigit(*e)) return p;
    int64_t exponent = 0;
    for (; e != end && IsDigit(*e); ++e) {
      if (exponent < kMaxExponentMagnitude) exponent = exponent * 10 + (*e - '0');
    }
    parts->exponent = negative_exponent ? -exponent : exponent;
    p = e;
  }
  return p;
}

}  // namespace

absl::StatusOr<int64_t> ParseDecimalSecondsToNs(std::string_view text) {
  const char* const end = text.data() + text.size();
  const char* next;
  absl::StatusOr<int64_t> stamp_ns = ParseDecimalSecondsPrefix(text.data(), end, &next);
  if (stamp_ns.ok() && next != end) return SyntaxError();
  return stamp_ns;
}

absl::StatusOr<int64_t> ParseDecimalSecondsPrefix(const char* begin, const char* end,
                                                  const char** next) {
  DecimalParts parts;
  *next = SplitDecimal(begin, end, &parts);
  if (*next == nullptr) {
    *next = begin;
    return SyntaxError();
  }
  const int64_t num_int = static_cast<int64_t>(parts.int_digits.size());
  const int64_t num_frac = static_cast<int64_t>(parts.frac_digits.size());
  const int64_t num_digits = num_int + num_frac;

  // Stamps as trajectory files write them, "1305031102.175304" or
  // "1.403715529112143517e+09": at most 19 digits and no digit below the
  // nanosecond. No rounding then, and one multiplication.
  const int64_t decimals = num_frac - parts.exponent;  // after the point, once shifted
  if (num_digits <= 19 && decimals >= 0 && decimals <= kDecimalsPerSecond &&
      parts.mantissa <= kNsScales.max_mantissa[decimals]) {
    const auto magnitude = static_cast<int64_t>(parts.mantissa * kNsScales.factor[decimals]);
    return parts.negative ? -magnitude : magnitude;
  }

  // The mantissa digits d_0 d_1 ... (integer then fraction digits) weigh
  // 10^(k-1-j) ns each: the first k of them form the integer nanoseconds and
  // d_k decides the rounding.
  const int64_t k = num_int + parts.exponent + kDecimalsPerSecond;
  const int64_t taken = std::clamp<int64_t>(k, 0, num_digits);
  auto digit = [&](int64_t j) {
    const char c = j < num_int ? parts.int_digits[j] : parts.frac_digits[j - num_int];
    return static_cast<uint64_t>(c - '0');
  };

  const uint64_t limit = parts.negative ? uint64_t{1} << 63 : (uint64_t{1} << 63) - 1;
  uint64_t magnitude = 0;
  auto push_digit = [&](uint64_t d) {
    if (magnitude > (limit - d) / 10) return false;
    magnitude = magnitude * 10 + d;
    return true;
  };
  for (int64_t j = 0; j < taken; ++j) {
    if (!push_digit(digit(j))) return RangeError();
  }
  // Zeros implied by the exponent; a nonzero value overflows within 19 of them.
  for (int64_t j = taken; j < k && magnitude != 0; ++j) {
    if (!push_digit(0)) return RangeError();
  }
  if (k >= 0 && k < num_digits && digit(k) >= 5) {
    if (magnitude == limit) return RangeError();
    ++magnitude;
  }
  // Modular negation is exact for every magnitude up to 2^63.
  return static_cast<int64_t>(parts.negative ? ~magnitude + 1 : magnitude);
}

void AppendDecimalSeconds(int64_t stamp_ns, std::string* out) {
  constexpr uint64_t kNsPerSecond = 1'000'000'000;
  // Unsigned negation keeps INT64_MIN exact.
  const uint64_t magnitude =
      stamp_ns < 0 ? ~static_cast<uint64_t>(stamp_ns) + 1 : static_cast<uint64_t>(stamp_ns);
  char buffer[32];
  char* p = buffer;
  if (stamp_ns < 0) *p++ = '-';
  p = std::to_chars(p, buffer + sizeof(buffer), magnitude / kNsPerSecond).ptr;
  *p++ = '.';
  uint64_t fraction = magnitude % kNsPerSecond;
  for (int j = kDecimalsPerSecond - 1; j >= 0; --j) {
    p[j] = static_cast<char>('0' + fraction % 10);
    fraction /= 10;
  }
  p += kDecimalsPerSecond;
  out->append(buffer, p);
}

std::string FormatDecimalSeconds(int64_t stamp_ns) {
  std::string text;
  AppendDecimalSeconds(stamp_ns, &text);
  return text;
}

}  // namespace gtbench
