// List pagination the way every gtbench List call does it: page_size 0 means
// the default, larger sizes are capped, and a page token is the last key of
// the previous page behind a prefix naming the list, so a token of one list
// is refused by another instead of silently skipping rows.
#pragma once

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"

namespace gtbench {

inline constexpr int kDefaultPageSize = 50;
inline constexpr int kMaxPageSize = 1000;

inline absl::StatusOr<int> PageSize(int requested) {
  if (requested < 0) return absl::InvalidArgumentError("page_size: must not be negative");
  return requested == 0 ? kDefaultPageSize : std::min(requested, kMaxPageSize);
}

inline std::string MakePageToken(std::string_view kind, std::string_view key) {
  return StrCat(kind, ":", key);
}

// The key of `token` ("" for the first page).
inline absl::StatusOr<std::string> ReadPageToken(std::string_view kind, const std::string& token) {
  if (token.empty()) return std::string();
  const std::string prefix = StrCat(kind, ":");
  if (token.rfind(prefix, 0) != 0) return absl::InvalidArgumentError("page_token: not valid here");
  return token.substr(prefix.size());
}

// A non-negative integer key (0 for the first page).
inline absl::StatusOr<int64_t> ReadIntPageToken(std::string_view kind, const std::string& token) {
  GTB_ASSIGN_OR_RETURN(std::string key, ReadPageToken(kind, token));
  if (key.empty()) return 0;
  int64_t value = 0;
  auto [ptr, ec] = std::from_chars(key.data(), key.data() + key.size(), value);
  if (ec != std::errc() || ptr != key.data() + key.size() || value < 0) {
    return absl::InvalidArgumentError("page_token: not valid here");
  }
  return value;
}

}  // namespace gtbench
