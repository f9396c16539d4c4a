#include "common/storage/sql/placeholders.h"

#include "absl/strings/ascii.h"
#include "common/strings/str_cat.h"

namespace gtbench::sql {

absl::StatusOr<ParsedSql> ParsePlaceholders(std::string_view sql, Dialect dialect) {
  ParsedSql parsed{std::string(), 0};
  parsed.text.reserve(sql.size());
  const char replacement = dialect == Dialect::kPostgres ? '$' : '?';
  size_t i = 0;
  auto copy_until = [&](std::string_view terminator) {
    const size_t end = sql.find(terminator, i);
    const size_t stop = end == std::string_view::npos ? sql.size() : end + terminator.size();
    parsed.text.append(sql.substr(i, stop - i));
    i = stop;
  };
  while (i < sql.size()) {
    const char c = sql[i];
    if (c == '\'' || c == '"') {
      // '' inside a literal closes and reopens it, which this loop handles as
      // two adjacent literals.
      parsed.text.push_back(c);
      ++i;
      copy_until(std::string_view(&c, 1));
    } else if (c == '-' && i + 1 < sql.size() && sql[i + 1] == '-') {
      copy_until("\n");
    } else if (c == '/' && i + 1 < sql.size() && sql[i + 1] == '*') {
      copy_until("*/");
    } else if (c == '?') {
      size_t j = i + 1;
      int index = 0;
      while (j < sql.size() && absl::ascii_isdigit(static_cast<unsigned char>(sql[j]))) {
        index = index * 10 + (sql[j] - '0');
        if (index > 65535) break;
        ++j;
      }
      if (j == i + 1 || index < 1 || index > 65535) {
        return absl::InvalidArgumentError(
            StrCat(DialectName(dialect), ": \"", SqlHead(sql),
                   "\": placeholders must be numbered ?1..?N (found '?' at offset ", i, ")"));
      }
      parsed.text.push_back(replacement);
      parsed.text.append(sql.substr(i + 1, j - i - 1));
      if (index > parsed.max_placeholder) parsed.max_placeholder = index;
      i = j;
    } else {
      parsed.text.push_back(c);
      ++i;
    }
  }
  return parsed;
}

absl::Status CheckParamCount(const ParsedSql& parsed, const Params& params, Dialect dialect,
                             std::string_view sql) {
  if (static_cast<size_t>(parsed.max_placeholder) == params.size()) return absl::OkStatus();
  return absl::InvalidArgumentError(StrCat(DialectName(dialect), ": \"", SqlHead(sql),
                                           "\": statement uses ?1..?", parsed.max_placeholder,
                                           " but ", params.size(), " values were bound"));
}

}  // namespace gtbench::sql
