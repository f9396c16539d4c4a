#include "services/scoring/leaderboard.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

namespace gtbench {
namespace {

// True when a is strictly better than b in this column's direction.
bool Better(double a, double b, bool higher_is_better) {
  return higher_is_better ? a > b : a < b;
}

LeaderboardRow MakeRow(const Benchmark& benchmark, const std::vector<Sequence>& sequences,
                       const Submission& submission) {
  LeaderboardRow row;
  row.submission_id = submission.id;
  row.method_name = submission.method_name;
  row.submitter_name = submission.submitter_name;
  row.baseline = submission.baseline;
  row.create_time_ns = submission.create_time_ns;
  row.complete = !sequences.empty();
  for (const Sequence& sequence : sequences) {
    bool scored_everywhere = true;
    for (const MetricDefinition& metric : benchmark.metrics) {
      const bool found = std::any_of(
          submission.scores.begin(), submission.scores.end(), [&](const Score& s) {
            return s.sequence_id == sequence.id && s.metric == metric.name &&
                   s.gt_version == sequence.gt_version;
          });
      scored_everywhere = scored_everywhere && found;
    }
    if (!scored_everywhere) {
      row.complete = false;
      row.missing_sequences.push_back(sequence.id);
    }
  }
  for (const MetricDefinition& metric : benchmark.metrics) {
    double sum = 0, low_sum = 0, high_sum = 0;
    int count = 0;
    bool any_interval = false;
    for (const Sequence& sequence : sequences) {
      for (const Score& s : submission.scores) {
        if (s.sequence_id == sequence.id && s.metric == metric.name &&
            s.gt_version == sequence.gt_version) {
          sum += s.value;
          low_sum += s.interval ? s.interval->low : s.value;
          high_sum += s.interval ? s.interval->high : s.value;
          any_interval = any_interval || s.interval.has_value();
          ++count;
        }
      }
    }
    row.values.push_back(count > 0 ? sum / count : std::numeric_limits<double>::quiet_NaN());
    if (metric.name == benchmark.primary_metric && any_interval) {
      row.interval = ScoreInterval{low_sum / count, high_sum / count};
    }
  }
  return row;
}

}  // namespace

Leaderboard RankLeaderboard(const Benchmark& benchmark, const std::vector<Sequence>& sequences,
                            const std::vector<Submission>& scored_submissions) {
  Leaderboard board;
  size_t primary = 0;
  for (size_t i = 0; i < benchmark.metrics.size(); ++i) {
    const MetricDefinition& m = benchmark.metrics[i];
    const bool is_primary = m.name == benchmark.primary_metric;
    if (is_primary) primary = i;
    board.columns.push_back({m.name, m.statistic, m.higher_is_better, is_primary});
  }
  const bool higher = !board.columns.empty() && board.columns[primary].higher_is_better;
  auto primary_value = [&](const LeaderboardRow& r) {
    return r.values.empty() ? std::numeric_limits<double>::quiet_NaN() : r.values[primary];
  };
  // Rows compare by completeness, then the primary value, then age.
  auto before = [&](const LeaderboardRow& a, const LeaderboardRow& b) {
    if (a.complete != b.complete) return a.complete;
    if (!a.complete && a.missing_sequences.size() != b.missing_sequences.size()) {
      return a.missing_sequences.size() < b.missing_sequences.size();
    }
    const double va = primary_value(a), vb = primary_value(b);
    if (std::isnan(va) != std::isnan(vb)) return !std::isnan(va);
    if (Better(va, vb, higher)) return true;
    if (Better(vb, va, higher)) return false;
    return a.create_time_ns != b.create_time_ns ? a.create_time_ns < b.create_time_ns
                                                : a.submission_id < b.submission_id;
  };

  std::map<std::pair<int64_t, std::string>, LeaderboardRow> per_method;
  for (const Submission& submission : scored_submissions) {
    LeaderboardRow row = MakeRow(benchmark, sequences, submission);
    const auto key = std::make_pair(submission.submitter_id, submission.method_name);
    auto it = per_method.find(key);
    if (it == per_method.end()) {
      per_method.emplace(key, std::move(row));
      continue;
    }
    const bool replace = benchmark.row_policy == RowPolicy::kLatest
                             ? row.create_time_ns >= it->second.create_time_ns
                             : before(row, it->second);
    if (replace) it->second = std::move(row);
  }

  for (auto& [key, row] : per_method) board.rows.push_back(std::move(row));
  std::sort(board.rows.begin(), board.rows.end(), before);
  for (size_t i = 0; i < board.rows.size(); ++i) {
    LeaderboardRow& row = board.rows[i];
    if (!row.complete) break;
    const bool tied = i > 0 && primary_value(board.rows[i - 1]) == primary_value(row);
    row.rank = tied ? board.rows[i - 1].rank : static_cast<int>(i) + 1;
    const LeaderboardRow* above = i > 0 ? &board.rows[i - 1] : nullptr;
    row.tied_with_previous = above != nullptr && above->interval && row.interval &&
                             row.interval->low <= above->interval->high &&
                             above->interval->low <= row.interval->high;
    row.tie_group = row.tied_with_previous ? above->tie_group
                                           : (above != nullptr ? above->tie_group + 1 : 1);
  }
  return board;
}

}  // namespace gtbench
