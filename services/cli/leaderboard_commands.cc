// leaderboard.
#include <cstdio>
#include <iostream>
#include <map>

#include "absl/strings/str_format.h"
#include "services/cli/exit_codes.h"
#include "services/cli/json_output.h"
#include "services/cli/remote_common.h"

namespace gtbench::cli {

std::string LeaderboardTable(const v1::Leaderboard& board) {
  std::string out = absl::StrFormat("%s, ranked against", board.benchmark());
  for (const auto& v : board.ranked_against()) {
    out += absl::StrFormat(" %s@v%d%s", LastPathSegment(v.sequence()), v.ground_truth_version(),
                           v.hidden() ? "(hidden)" : "");
  }
  out += absl::StrFormat("\n%-5s %-36s %-14s", "rank", "method", "submitter");
  for (const auto& c : board.columns()) {
    // "*" marks the ranking column, "+" one where higher is better.
    out += absl::StrFormat(" %18s", Shown(c.metric()) + (c.primary() ? "*" : "") +
                                        (c.direction() == v1::DIRECTION_HIGHER_IS_BETTER ? "+" : ""));
  }
  // The primary value's interval under the GT's uncertainty, and the tie
  // group of the rows the GT cannot tell apart (shown only for groups of two
  // or more, e.g. "tie 2").
  bool intervals = false;
  std::map<int, int> group_sizes;
  for (const auto& row : board.rows()) {
    intervals = intervals || row.has_value_low();
    if (row.tie_group() > 0) ++group_sizes[row.tie_group()];
  }
  if (intervals) out += absl::StrFormat("  %-27s %s", "interval (GT uncertainty)", "tie");
  out += "\n";
  for (const auto& row : board.rows()) {
    const std::string rank = row.complete() ? std::to_string(row.rank()) : "-";
    const std::string method = Shown(row.method_name()) + (row.baseline() ? " (baseline)" : "");
    out += absl::StrFormat("%-5s %-36s %-14s", rank, method, Shown(row.submitter()));
    for (double v : row.values()) out += absl::StrFormat(" %18.6g", v);
    if (intervals) {
      const std::string interval =
          row.has_value_low() ? absl::StrFormat("[%.6g, %.6g]", row.value_low(), row.value_high())
                              : std::string("-");
      const auto size = group_sizes.find(row.tie_group());
      const std::string tie = row.tie_group() > 0 && size != group_sizes.end() && size->second > 1
                                  ? absl::StrFormat("tie %d", row.tie_group())
                                  : std::string("-");
      out += absl::StrFormat("  %-27s %s", interval, tie);
    }
    if (!row.complete()) out += absl::StrFormat("  incomplete: %d missing", row.missing_sequences_size());
    out += "\n";
  }
  if (!board.next_page_token().empty()) {
    const std::string total = board.total_rows() > 0 ? std::to_string(board.total_rows()) : "more";
    out += absl::StrFormat("(%d of %s rows shown: --all for every row, --page-size N for longer pages)\n",
                           board.rows_size(), total);
  }
  return out;
}

int LeaderboardShow(const Flags& f) {
  if (f.page_size < 0) return Usage("--page-size must be >= 0");
  int error = 0;
  auto client = Client::Connect(f.connection, &error);
  if (!client) return error;
  v1::GetLeaderboardRequest request;
  request.set_benchmark(BenchmarkNameOf(f.benchmark));
  request.set_page_size(f.page_size);
  v1::Leaderboard board;
  auto status = client->scoring().GetLeaderboard(client->Context().get(), request, &board);
  if (!status.ok()) return ReportRpcError(status);
  // --all: the rows of every further page, appended to the first.
  while (f.all && !board.next_page_token().empty()) {
    request.set_page_token(board.next_page_token());
    v1::Leaderboard page;
    status = client->scoring().GetLeaderboard(client->Context().get(), request, &page);
    if (!status.ok()) return ReportRpcError(status);
    for (auto& row : *page.mutable_rows()) *board.add_rows() = std::move(row);
    board.set_next_page_token(page.next_page_token());
  }
  if (f.json) {
    PrintJson(board);
    return kExitOk;
  }
  std::fputs(LeaderboardTable(board).c_str(), stdout);
  return kExitOk;
}

}  // namespace gtbench::cli
