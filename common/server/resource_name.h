// Resource names the way Google's API guide (AIP-122) spells them:
// collection/id pairs, "benchmarks/demo/sequences/fr1". Every service parses
// its names against a pattern here, so every refusal reads the same and
// quotes the hostile name safely.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"

namespace gtbench {

// The ids of `name` under `pattern`, whose segments are literal collection
// names or `{placeholder}`s: ParseResourceName("benchmarks/b/sequences/s",
// "benchmarks/{benchmark}/sequences/{sequence}", "name") is {"b", "s"}.
// INVALID_ARGUMENT `field: "…" is not PATTERN` when a literal differs, the
// segment count differs or an id is empty.
absl::StatusOr<std::vector<std::string>> ParseResourceName(std::string_view name,
                                                           std::string_view pattern,
                                                           std::string_view field);

// A numeric id: decimal, positive, no sign or leading zero, fits int64.
absl::StatusOr<int64_t> ParseNumericResourceName(std::string_view name, std::string_view pattern,
                                                 std::string_view field);

}  // namespace gtbench
