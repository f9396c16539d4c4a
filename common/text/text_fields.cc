#include "common/text/text_fields.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "common/text/decimal_stamp.h"

namespace gtbench::text {
namespace {

constexpr size_t kMaxQuotedTokenBytes = 40;

std::string_view TrimSpaces(std::string_view text) {
  size_t begin = 0;
  size_t end = text.size();
  while (begin < end && IsSpace(text[begin])) ++begin;
  while (end > begin && IsSpace(text[end - 1])) --end;
  return text.substr(begin, end - begin);
}

// Why `field` is not one value of `type` ("is not a number"); empty when it is.
// The same rules as FieldCursor's, applied to a whole field.
std::string_view FieldProblem(std::string_view field, FieldType type) {
  const char* const end = field.data() + field.size();
  switch (type) {
    case FieldType::kDouble: {
      double value;
      const ParsedNumber parsed = ParseDoublePrefix(field.data(), end, &value);
      if (parsed.error == NumberError::kNotANumber || parsed.next != end) return "is not a number";
      if (parsed.error == NumberError::kNotFinite) return "is not finite";
      if (parsed.error == NumberError::kOutOfRange) return "is out of range";
      return {};
    }
    case FieldType::kInt64: {
      int64_t value;
      const auto [next, ec] = std::from_chars(SkipPlus(field.data(), end), end, value);
      if (ec == std::errc::result_out_of_range) return "is out of int64 range";
      if (ec != std::errc() || next != end) return "is not an integer";
      return {};
    }
    case FieldType::kSecondsToNs: {
      const absl::StatusOr<int64_t> parsed = ParseDecimalSecondsToNs(field);
      if (parsed.ok()) return {};
      if (parsed.status().code() == absl::StatusCode::kOutOfRange) {
        return "does not fit int64 nanoseconds";
      }
      // Tell "nan" and "inf" from plain garbage.
      double value;
      const ParsedNumber as_double = ParseDoublePrefix(field.data(), end, &value);
      if (as_double.error == NumberError::kNotFinite && as_double.next == end) {
        return "is not finite";
      }
      return "is not a number";
    }
  }
  return "is not a number";
}

}  // namespace

absl::StatusOr<std::vector<double>> ParseNumberList(std::string_view text) {
  auto separator = [](char c) { return c == ',' || c == '\n' || IsSpace(c); };
  std::vector<double> out;
  size_t i = 0;
  while (i < text.size()) {
    if (separator(text[i])) {
      ++i;
      continue;
    }
    size_t j = i;
    while (j < text.size() && !separator(text[j])) ++j;
    const std::string_view token = text.substr(i, j - i);
    double value;
    const ParsedNumber parsed = ParseDoublePrefix(token.data(), token.data() + token.size(), &value);
    if (parsed.error != NumberError::kNone || parsed.next != token.data() + token.size()) {
      return absl::InvalidArgumentError(absl::StrCat(QuoteToken(token), " is not a finite number"));
    }
    out.push_back(value);
    i = j;
  }
  return out;
}

absl::Status LineError(const SourceLine& at, std::string_view reason) {
  return absl::InvalidArgumentError(
      absl::StrCat(AsAbsl(at.source_name), ":", at.number, ": ", AsAbsl(reason)));
}

absl::Status NoPosesError(std::string_view source_name) {
  return absl::InvalidArgumentError(absl::StrCat(AsAbsl(source_name), ": no poses"));
}

std::string QuoteToken(std::string_view token) {
  const bool cut = token.size() > kMaxQuotedTokenBytes;
  return absl::StrCat("\"", absl::CHexEscape(AsAbsl(token.substr(0, kMaxQuotedTokenBytes))),
                      cut ? "...\"" : "\"");
}

LineReader::LineReader(std::string_view content) : rest_(content) {
  if (rest_.substr(0, kUtf8Bom.size()) == kUtf8Bom) rest_.remove_prefix(kUtf8Bom.size());
}

bool LineReader::Next(std::string_view* line) {
  if (rest_.empty()) return false;
  ++line_number_;
  const void* newline = std::memchr(rest_.data(), '\n', rest_.size());
  size_t length = rest_.size();
  size_t consumed = rest_.size();
  if (newline != nullptr) {
    length = static_cast<size_t>(static_cast<const char*>(newline) - rest_.data());
    consumed = length + 1;
  }
  if (length > 0 && rest_[length - 1] == '\r') --length;
  *line = rest_.substr(0, length);
  rest_.remove_prefix(consumed);
  return true;
}

bool IsBlankOrComment(std::string_view line) {
  for (const char c : line) {
    if (!IsSpace(c)) return c == '#';
  }
  return true;
}

size_t EstimateLineCount(size_t sample_bytes, size_t sample_newlines, uint64_t total_bytes,
                         size_t min_line_bytes) {
  if (sample_bytes == 0 || total_bytes == 0) return 0;
  const auto sample_lines = static_cast<double>(sample_newlines + 1);
  // A little over the sample's rate, so that a homogeneous file needs no regrowth.
  const double estimate = 1.0625 * sample_lines / static_cast<double>(sample_bytes) *
                          static_cast<double>(total_bytes);
  const uint64_t cap = total_bytes / min_line_bytes + 1;
  return static_cast<size_t>(std::min<double>(estimate + 16, static_cast<double>(cap)));
}

size_t SplitWhitespace(std::string_view line, std::span<std::string_view> tokens) {
  size_t count = 0;
  size_t i = 0;
  const size_t n = line.size();
  while (true) {
    while (i < n && IsSpace(line[i])) ++i;
    if (i == n) return count;
    const size_t begin = i;
    while (i < n && !IsSpace(line[i])) ++i;
    if (count < tokens.size()) tokens[count] = line.substr(begin, i - begin);
    ++count;
  }
}

size_t SplitCommas(std::string_view line, std::span<std::string_view> fields) {
  size_t count = 0;
  while (true) {
    const size_t comma = line.find(',');
    if (count < fields.size()) fields[count] = TrimSpaces(line.substr(0, comma));
    ++count;
    if (comma == std::string_view::npos) return count;
    line.remove_prefix(comma + 1);
  }
}

ParsedNumber ParseDoublePrefix(const char* begin, const char* end, double* value) {
  begin = SkipPlus(begin, end);
  const auto [next, ec] = std::from_chars(begin, end, *value);
  if (ec == std::errc::result_out_of_range) {
    // from_chars reports underflow like overflow; tell them apart.
    long double wide = 0;
    const auto [wide_next, wide_ec] = std::from_chars(begin, next, wide);
    if (wide_ec != std::errc() || wide_next != next || !(std::fabs(wide) < 1)) {
      return {NumberError::kOutOfRange, next};
    }
    *value = static_cast<double>(wide);
    return {NumberError::kNone, next};
  }
  if (ec != std::errc()) return {NumberError::kNotANumber, next};
  if (!std::isfinite(*value)) return {NumberError::kNotFinite, next};
  return {NumberError::kNone, next};
}

absl::Status DiagnoseLine(const SourceLine& at, std::string_view line, const LineLayout& layout) {
  constexpr size_t kMaxColumns = 16;
  const size_t expected = layout.column_names.size();
  std::string_view fields[kMaxColumns];
  const std::span<std::string_view> stored(fields, std::min(expected, kMaxColumns));
  const size_t found = layout.separator == Separator::kComma ? SplitCommas(line, stored)
                                                             : SplitWhitespace(line, stored);
  if (found < expected || (found > expected && !layout.extra_columns_allowed)) {
    return LineError(at, absl::StrCat("expected ", layout.extra_columns_allowed ? "at least " : "",
                                      expected, " columns, found ", found));
  }
  for (size_t c = 0; c < stored.size(); ++c) {
    const FieldType type = c == 0 ? layout.first_column : FieldType::kDouble;
    const std::string_view problem = FieldProblem(fields[c], type);
    if (problem.empty()) continue;
    return LineError(at, absl::StrCat("column ", c + 1, " (", AsAbsl(layout.column_names[c]),
                                      "): ", QuoteToken(fields[c]), " ", AsAbsl(problem)));
  }
  // Unreachable while FieldProblem and FieldCursor agree; never report success.
  return LineError(at, "malformed line");
}

void AppendDouble(double value, std::string* out) {
  char buffer[32];  // the shortest form of any double takes at most 24
  const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out->append(buffer, ptr);
}

std::string FormatDouble(double value) {
  std::string text;
  AppendDouble(value, &text);
  return text;
}

}  // namespace gtbench::text
