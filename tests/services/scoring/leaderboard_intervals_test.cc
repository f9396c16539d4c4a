// Leaderboard intervals and tie groups (leaderboard.h).
#include <gtest/gtest.h>

#include "services/scoring/leaderboard.h"

namespace gtbench {
namespace {

Benchmark OneColumn() {
  Benchmark b;
  b.id = "b";
  MetricDefinition ape;
  ape.name = "ape";
  b.metrics = {ape};
  b.primary_metric = "ape";
  return b;
}

std::vector<Sequence> Sequences() {
  Sequence a;
  a.id = "s1";
  a.gt_version = 1;
  Sequence b;
  b.id = "s2";
  b.gt_version = 1;
  return {a, b};
}

Score Scored(const std::string& sequence, double value, std::optional<ScoreInterval> interval) {
  Score s;
  s.sequence_id = sequence;
  s.metric = "ape";
  s.gt_version = 1;
  s.value = value;
  s.interval = interval;
  return s;
}

Submission Method(int64_t id, const std::string& name, std::vector<Score> scores) {
  Submission m;
  m.id = id;
  m.submitter_id = id;
  m.method_name = name;
  m.create_time_ns = id;
  m.state = SubmissionState::kSucceeded;
  m.scores = std::move(scores);
  return m;
}

// Symmetric interval value +- half on both sequences.
Submission Around(int64_t id, const std::string& name, double value, double half) {
  return Method(id, name,
                {Scored("s1", value, ScoreInterval{value - half, value + half}),
                 Scored("s2", value, ScoreInterval{value - half, value + half})});
}

TEST(LeaderboardIntervalsTest, RowIntervalIsTheMeanOfTheSequenceBounds) {
  const auto board = RankLeaderboard(
      OneColumn(), Sequences(),
      {Method(1, "a", {Scored("s1", 1.0, ScoreInterval{0.8, 1.4}),
                       Scored("s2", 3.0, std::nullopt)})});  // s2's GT has no covariances
  ASSERT_EQ(board.rows.size(), 1u);
  ASSERT_TRUE(board.rows[0].interval.has_value());
  EXPECT_DOUBLE_EQ(board.rows[0].values[0], 2.0);
  EXPECT_DOUBLE_EQ(board.rows[0].interval->low, (0.8 + 3.0) / 2);
  EXPECT_DOUBLE_EQ(board.rows[0].interval->high, (1.4 + 3.0) / 2);
  EXPECT_EQ(board.rows[0].tie_group, 1);
  EXPECT_FALSE(board.rows[0].tied_with_previous);
}

TEST(LeaderboardIntervalsTest, OverlappingRowsShareATieGroupThatChains) {
  // a [0.9, 1.1], b [1.05, 1.25], c [1.2, 1.4], d [2, 2.2]: a~b~c chain, d apart.
  const auto board = RankLeaderboard(OneColumn(), Sequences(),
                                     {Around(4, "d", 2.1, 0.1), Around(2, "b", 1.15, 0.1),
                                      Around(1, "a", 1.0, 0.1), Around(3, "c", 1.3, 0.1)});
  ASSERT_EQ(board.rows.size(), 4u);
  const char* names[] = {"a", "b", "c", "d"};
  const int groups[] = {1, 1, 1, 2};
  const bool tied[] = {false, true, true, false};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(board.rows[i].method_name, names[i]);
    EXPECT_EQ(board.rows[i].rank, i + 1);  // ranks ignore the intervals
    EXPECT_EQ(board.rows[i].tie_group, groups[i]) << names[i];
    EXPECT_EQ(board.rows[i].tied_with_previous, tied[i]) << names[i];
  }
}

TEST(LeaderboardIntervalsTest, RowsWithoutIntervalsAreNeverTiedByThem) {
  const auto board = RankLeaderboard(
      OneColumn(), Sequences(),
      {Method(1, "a", {Scored("s1", 1.0, std::nullopt), Scored("s2", 1.0, std::nullopt)}),
       Method(2, "b", {Scored("s1", 1.0, std::nullopt), Scored("s2", 1.0, std::nullopt)}),
       Around(3, "c", 1.0, 0.5), Method(4, "incomplete", {Scored("s1", 1.0, std::nullopt)})});
  ASSERT_EQ(board.rows.size(), 4u);
  EXPECT_EQ(board.rows[0].tie_group, 1);
  EXPECT_EQ(board.rows[1].tie_group, 2);
  EXPECT_EQ(board.rows[1].rank, 1);  // the equal values still share a rank
  EXPECT_EQ(board.rows[2].tie_group, 3);
  EXPECT_FALSE(board.rows[2].interval.has_value() && board.rows[2].tied_with_previous);
  EXPECT_FALSE(board.rows[3].complete);
  EXPECT_EQ(board.rows[3].tie_group, 0);
}

}  // namespace
}  // namespace gtbench
