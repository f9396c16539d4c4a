// The text plumbing shared by the trajectory readers and writers: lines,
// fields, numbers, and errors that name the source, line and column.
// Everything works on string_views into the caller's buffer: no allocation
// per line. The hot path (FieldCursor) only says yes or no; DiagnoseLine then
// works out the message, so a good line never pays for error reporting.
#pragma once

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/text/decimal_stamp.h"
#include "fast_float/fast_float.h"

namespace gtbench::text {

// This Abseil build has its own string_view type, which StrCat and Status
// take; our interfaces use std::string_view.
inline absl::string_view AsAbsl(std::string_view text) { return {text.data(), text.size()}; }

// Where a reader is: "fr1.txt:214".
struct SourceLine {
  std::string_view source_name;
  size_t number = 0;  // 1-based
};

// INVALID_ARGUMENT "<source>:<line>: <reason>".
absl::Status LineError(const SourceLine& at, std::string_view reason);

// INVALID_ARGUMENT "<source>: no poses", for a file without data lines.
absl::Status NoPosesError(std::string_view source_name);

// `token` in quotes for a message: escaped, and cut after 40 bytes so a
// garbage line cannot flood the log.
std::string QuoteToken(std::string_view token);

// Spaces, tabs, and \r \v \f, as Python's str.split() has them.
inline bool IsSpace(char c) { return c == ' ' || (c >= '\t' && c <= '\r' && c != '\n'); }

inline constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";

// Splits text into lines ending in "\n" or "\r\n" (the last may lack it) and
// skips a leading UTF-8 byte order mark.
class LineReader {
 public:
  explicit LineReader(std::string_view content);

  // The next line without its terminator; false after the last one.
  bool Next(std::string_view* line);
  // The 1-based number of the line Next returned last.
  size_t line_number() const { return line_number_; }

 private:
  std::string_view rest_;
  size_t line_number_ = 0;
};

// Blank, or a comment: its first non-space character is '#'.
bool IsBlankOrComment(std::string_view line);

// About how many lines a text of `total_bytes` has, to reserve for:
// extrapolated from a sample of its start (kLineCountSampleBytes, or all of
// it if shorter) holding `sample_newlines`, and capped at what
// `min_line_bytes` per line allows so that a file of empty lines cannot make
// a reader reserve many times its size.
inline constexpr size_t kLineCountSampleBytes = 64 * 1024;
size_t EstimateLineCount(size_t sample_bytes, size_t sample_newlines, uint64_t total_bytes,
                         size_t min_line_bytes);

// Splits on runs of spaces. Stores the first tokens.size() tokens and returns
// how many there are in all.
size_t SplitWhitespace(std::string_view line, std::span<std::string_view> tokens);

// Splits on commas, trimming the spaces around each field. Stores the first
// fields.size() fields and returns how many there are in all.
size_t SplitCommas(std::string_view line, std::span<std::string_view> fields);

enum class Separator { kWhitespace, kComma };
enum class FieldType { kDouble, kInt64, kSecondsToNs };

// How a format lays out one line. Every column after the first holds a double.
struct LineLayout {
  Separator separator;
  std::span<const std::string_view> column_names;  // as in the format's header: "tx"
  FieldType first_column;
  bool extra_columns_allowed;  // and ignored
};

// Reads the fields of one line left to right. Each Next* fails when there is
// no further field or the field is not exactly one value of its type: a
// finite double, an int64, or decimal seconds (decimal_stamp.h).
class FieldCursor {
 public:
  FieldCursor(std::string_view line, Separator separator)
      : p_(line.data()), end_(line.data() + line.size()), separator_(separator) {}

  bool NextDouble(double* value);
  bool NextInt64(int64_t* value);
  bool NextSecondsToNs(int64_t* stamp_ns);
  // Nothing but spaces is left.
  bool AtEnd();

 private:
  // Skips to the field's first character; false when there is no field.
  bool BeginField();
  // Checks that the field ends at `next` and moves past its separator.
  bool EndField(const char* next);

  const char* p_;
  const char* end_;
  Separator separator_;
  bool exhausted_ = false;  // kComma: the last field has been read
};

// The error for a line FieldCursor refused: a wrong column count first
// ("expected 8 columns, found 7", or "expected at least 8 columns" with
// extra_columns_allowed), else the first column that does not parse:
// `column 3 (ty): "abc" is not a number`.
absl::Status DiagnoseLine(const SourceLine& at, std::string_view line, const LineLayout& layout);

// Numbers separated by commas and/or whitespace, as in a 4x4 matrix file or
// "2.5,1.0": each a whole finite double. INVALID_ARGUMENT naming the first
// token that is not.
absl::StatusOr<std::vector<double>> ParseNumberList(std::string_view text);

// Appends the shortest text that reads back as exactly `value`.
void AppendDouble(double value, std::string* out);
std::string FormatDouble(double value);

// ---------------------------------------------------------------------------
// Implementation details of FieldCursor, inline for the hot loop.

enum class NumberError { kNone, kNotANumber, kNotFinite, kOutOfRange };

// std::from_chars rejects a leading '+', which numpy and Python accept.
inline const char* SkipPlus(const char* begin, const char* end) {
  const bool plus = end - begin >= 2 && begin[0] == '+' && begin[1] != '-' && begin[1] != '+';
  return plus ? begin + 1 : begin;
}

struct ParsedNumber {
  NumberError error;
  const char* next;  // where parsing stopped
};

// The numbers recorded files mostly hold ("-0.1357", "0.999996960"), read
// without the general parser: [-]digits[.digits] with at most 15 digits in
// all and no exponent. Then m / 10^k divides two exactly representable
// doubles, which IEEE rounds correctly (Clinger's fast path): the double
// strtod and fast_float give, at a fraction of their cost. False (nothing
// read) for anything else, which the general parser then takes.
inline bool ParseShortDecimal(const char* p, const char* end, double* value, const char** next) {
  static constexpr double kPowersOfTen[16] = {1e0, 1e1, 1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                              1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15};
  const bool negative = p != end && *p == '-';
  if (negative) ++p;
  const char* const int_begin = p;
  uint64_t mantissa = 0;
  while (p != end && static_cast<unsigned>(*p - '0') < 10) {
    mantissa = mantissa * 10 + static_cast<unsigned>(*p - '0');
    ++p;
  }
  if (p == int_begin) return false;
  ptrdiff_t digits = p - int_begin;
  ptrdiff_t decimals = 0;
  if (p != end && *p == '.') {
    const char* const frac_begin = ++p;
    while (p != end && static_cast<unsigned>(*p - '0') < 10) {
      mantissa = mantissa * 10 + static_cast<unsigned>(*p - '0');
      ++p;
    }
    decimals = p - frac_begin;
    digits += decimals;
  }
  // Past 15 digits the mantissa may exceed 2^53 (or have wrapped).
  if (digits > 15 || (p != end && (*p == 'e' || *p == 'E'))) return false;
  const double magnitude = static_cast<double>(mantissa) / kPowersOfTen[decimals];
  *value = negative ? -magnitude : magnitude;
  *next = p;
  return true;
}

// Stamps as recorded files write them ("1311868163.8697"): digits, then at
// most 9 decimals, no sign or exponent, the whole seconds at most
// 9223372035 (so the nanoseconds fit int64). Exact integer arithmetic; false
// (nothing read) for anything else.
inline bool ParsePlainSecondsToNs(const char* p, const char* end, int64_t* stamp_ns,
                                  const char** next) {
  static constexpr int64_t kScale[10] = {1'000'000'000, 100'000'000, 10'000'000, 1'000'000,
                                         100'000,       10'000,      1'000,      100,
                                         10,            1};
  const char* const int_begin = p;
  uint64_t seconds = 0;
  while (p != end && static_cast<unsigned>(*p - '0') < 10 && p - int_begin < 11) {
    seconds = seconds * 10 + static_cast<unsigned>(*p - '0');
    ++p;
  }
  if (p == int_begin || seconds > 9'223'372'035 ||
      (p != end && static_cast<unsigned>(*p - '0') < 10)) {
    return false;
  }
  int64_t fraction = 0;
  ptrdiff_t decimals = 0;
  if (p != end && *p == '.') {
    const char* const frac_begin = ++p;
    while (p != end && static_cast<unsigned>(*p - '0') < 10 && p - frac_begin < 10) {
      fraction = fraction * 10 + (*p - '0');
      ++p;
    }
    decimals = p - frac_begin;
  }
  if (decimals > 9 || (p != end && (*p == 'e' || *p == 'E'))) return false;
  *stamp_ns = static_cast<int64_t>(seconds) * 1'000'000'000 + fraction * kScale[decimals];
  *next = p;
  return true;
}

// Parses the double at the start of [begin, end) as std::from_chars does,
// after SkipPlus. Values below the double range
// read as zero, as strtod and numpy read them.
ParsedNumber ParseDoublePrefix(const char* begin, const char* end, double* value);

inline bool FieldCursor::BeginField() {
  while (p_ != end_ && IsSpace(*p_)) ++p_;
  return separator_ == Separator::kComma ? !exhausted_ : p_ != end_;
}

inline bool FieldCursor::EndField(const char* next) {
  if (separator_ == Separator::kWhitespace) {
    if (next != end_ && !IsSpace(*next)) return false;
    p_ = next;
    return true;
  }
  while (next != end_ && IsSpace(*next)) ++next;
  if (next == end_) {
    exhausted_ = true;
  } else if (*next == ',') {
    ++next;
  } else {
    return false;
  }
  p_ = next;
  return true;
}

inline bool FieldCursor::NextDouble(double* value) {
  if (!BeginField()) return false;
  // fast_float inline for the common case, a finite value, where it reads
  // exactly what ParseDoublePrefix reads: both round correctly, and both read
  // a value below the double range as (signed) zero. Infinities (maybe an
  // overflow: this fast_float does not tell), NaN and failures go the slow
  // way, which tells them apart.
  const char* const begin = SkipPlus(p_, end_);
  const char* short_end;
  if (ParseShortDecimal(begin, end_, value, &short_end)) return EndField(short_end);
  const fast_float::from_chars_result fast = fast_float::from_chars(begin, end_, *value);
  if (fast.ec == std::errc() && std::isfinite(*value)) return EndField(fast.ptr);
  const ParsedNumber parsed = ParseDoublePrefix(p_, end_, value);
  return parsed.error == NumberError::kNone && EndField(parsed.next);
}

inline bool FieldCursor::NextInt64(int64_t* value) {
  if (!BeginField()) return false;
  const auto [next, ec] = std::from_chars(SkipPlus(p_, end_), end_, *value);
  return ec == std::errc() && EndField(next);
}

inline bool FieldCursor::NextSecondsToNs(int64_t* stamp_ns) {
  if (!BeginField()) return false;
  const char* next;
  if (ParsePlainSecondsToNs(p_, end_, stamp_ns, &next)) return EndField(next);
  const absl::StatusOr<int64_t> parsed = ParseDecimalSecondsPrefix(p_, end_, &next);
  if (!parsed.ok()) return false;
  *stamp_ns = *parsed;
  return EndField(next);
}

inline bool FieldCursor::AtEnd() {
  while (p_ != end_ && IsSpace(*p_)) ++p_;
  return p_ == end_;
}

}  // namespace gtbench::text
