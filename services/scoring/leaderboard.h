// Ranking of a benchmark's scored submissions: one row per method, ranked by
// the primary metric averaged over the benchmark's sequences.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "services/scoring/model.h"

namespace gtbench {

struct LeaderboardColumn {
  std::string metric;
  Statistic statistic = Statistic::kRmse;
  bool higher_is_better = false;
  bool primary = false;
};

struct LeaderboardRow {
  int rank = 0;  // competition ranking ("1, 2, 2, 4"); 0 when incomplete
  int64_t submission_id = 0;
  std::string method_name;
  std::string submitter_name;
  bool baseline = false;
  bool complete = false;
  std::vector<double> values;  // per column: mean over the sequences scored (NaN if none)
  std::vector<std::string> missing_sequences;
  int64_t create_time_ns = 0;
  // The primary column's interval under the GT's uncertainty: the mean over
  // the sequences scored of each score's interval bounds (a score without one,
  // its GT having no covariances, counts as [value, value]). Set when at
  // least one of those scores has an interval. The mean of the bounds is wider
  // than the interval of the mean would be (it treats the sequences' GT
  // errors as fully correlated): the cautious side for calling a ranking sure.
  std::optional<ScoreInterval> interval;
  // Complete rows, numbered from 1 down the ranking: a row whose interval
  // overlaps the interval of the row above shares that row's group (so a tie
  // chains). Rows without an interval start a group of their own; 0 for
  // incomplete rows. `rank` is unaffected.
  int tie_group = 0;
  bool tied_with_previous = false;
};

struct Leaderboard {
  std::vector<LeaderboardColumn> columns;
  std::vector<LeaderboardRow> rows;  // ranked rows first, then incomplete ones
};

// A score counts only when made against the sequence's current GT version.
// Complete rows are ordered by the primary column (ties by submission time);
// incomplete ones follow, most sequences covered first. Methods are keyed by
// (submitter, method name); `benchmark.row_policy` picks their best complete
// or their latest submission.
Leaderboard RankLeaderboard(const Benchmark& benchmark, const std::vector<Sequence>& sequences,
                            const std::vector<Submission>& scored_submissions);

}  // namespace gtbench
