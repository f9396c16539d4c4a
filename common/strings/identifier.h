// Identifiers that become parts of resource names (benchmarks/{id}) and rows:
// a first-character class, a rest class, a length bound, and the rule in the
// regex users read in the error.
#pragma once

#include <cstddef>
#include <string_view>

#include "absl/status/status.h"
#include "common/strings/str_cat.h"
#include "common/strings/text_safety.h"

namespace gtbench {

constexpr bool IsLowerAlnum(char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9'); }

struct IdentifierRule {
  size_t max_bytes;
  bool (*first)(char);
  bool (*rest)(char);
  std::string_view regex;  // what the message shows, e.g. "[a-z][a-z0-9-]{0,62}"
};

// INVALID_ARGUMENT "`what` "id…" must match REGEX" (the id quoted safely).
inline absl::Status CheckIdentifier(std::string_view what, std::string_view id,
                                    const IdentifierRule& rule) {
  bool ok = !id.empty() && id.size() <= rule.max_bytes && rule.first(id[0]);
  for (size_t i = 1; ok && i < id.size(); ++i) ok = rule.rest(id[i]);
  if (ok) return absl::OkStatus();
  return absl::InvalidArgumentError(StrCat(what, " ", QuoteForMessage(id), " must match ", rule.regex));
}

}  // namespace gtbench
