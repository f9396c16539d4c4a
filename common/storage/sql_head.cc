#include "common/storage/sql_head.h"

#include "absl/strings/ascii.h"

namespace gtbench {

std::string SqlHead(std::string_view sql) {
  constexpr int kMaxWords = 3;
  constexpr size_t kMaxChars = 48;
  std::string head;
  int words = 0;
  size_t i = 0;
  while (i < sql.size() && words < kMaxWords) {
    while (i < sql.size() && absl::ascii_isspace(static_cast<unsigned char>(sql[i]))) ++i;
    const size_t start = i;
    while (i < sql.size() && !absl::ascii_isspace(static_cast<unsigned char>(sql[i]))) ++i;
    if (i == start) break;
    if (!head.empty()) head += ' ';
    head.append(sql.substr(start, i - start));
    ++words;
  }
  if (head.size() > kMaxChars) head.resize(kMaxChars);
  while (!head.empty() && head.back() == ';') head.pop_back();
  return head;
}

}  // namespace gtbench
