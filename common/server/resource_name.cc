#include "common/server/resource_name.h"

#include <charconv>

#include "common/strings/str_cat.h"
#include "common/strings/text_safety.h"

namespace gtbench {
namespace {

std::vector<std::string_view> Segments(std::string_view text) {
  std::vector<std::string_view> out;
  size_t begin = 0;
  while (true) {
    const size_t slash = text.find('/', begin);
    out.push_back(text.substr(begin, slash == std::string_view::npos ? slash : slash - begin));
    if (slash == std::string_view::npos) return out;
    begin = slash + 1;
  }
}

bool IsPlaceholder(std::string_view segment) {
  return segment.size() >= 2 && segment.front() == '{' && segment.back() == '}';
}

absl::Status NotA(std::string_view name, std::string_view pattern, std::string_view field) {
  return absl::InvalidArgumentError(
      StrCat(field, ": ", QuoteForMessage(name), " is not ", pattern));
}

}  // namespace

absl::StatusOr<std::vector<std::string>> ParseResourceName(std::string_view name,
                                                           std::string_view pattern,
                                                           std::string_view field) {
  const std::vector<std::string_view> want = Segments(pattern);
  const std::vector<std::string_view> got = Segments(name);
  if (got.size() != want.size()) return NotA(name, pattern, field);
  std::vector<std::string> ids;
  for (size_t i = 0; i < want.size(); ++i) {
    if (IsPlaceholder(want[i])) {
      if (got[i].empty()) return NotA(name, pattern, field);
      ids.emplace_back(got[i]);
    } else if (got[i] != want[i]) {
      return NotA(name, pattern, field);
    }
  }
  return ids;
}

absl::StatusOr<int64_t> ParseNumericResourceName(std::string_view name, std::string_view pattern,
                                                 std::string_view field) {
  auto ids = ParseResourceName(name, pattern, field);
  if (!ids.ok()) return ids.status();
  if (ids->size() != 1) return absl::InternalError("a numeric name has exactly one id");
  const std::string& digits = ids->front();
  int64_t id = 0;
  auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), id);
  if (ec != std::errc() || end != digits.data() + digits.size() || id <= 0 || digits[0] == '0') {
    return NotA(name, pattern, field);
  }
  return id;
}

}  // namespace gtbench
