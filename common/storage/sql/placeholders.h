// Our SQL's one placeholder style, `?1..?N`, checked and (for PostgreSQL)
// rewritten to `$1..$N`, skipping string literals, quoted identifiers and
// comments. Bare `?` is refused: numbered placeholders read the same on both
// backends, and PostgreSQL's `?` JSON operators would be ambiguous with it.
#pragma once

#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "common/storage/sql/connection.h"
#include "common/storage/sql_head.h"

namespace gtbench::sql {

struct ParsedSql {
  std::string text;     // the statement as the backend takes it
  int max_placeholder;  // highest N of ?N, 0 when none
};

absl::StatusOr<ParsedSql> ParsePlaceholders(std::string_view sql, Dialect dialect);

using ::gtbench::SqlHead;  // common/storage/sql_head.h

// Refuses a call whose values do not match the statement's placeholders.
absl::Status CheckParamCount(const ParsedSql& parsed, const Params& params, Dialect dialect,
                             std::string_view sql);

}  // namespace gtbench::sql
