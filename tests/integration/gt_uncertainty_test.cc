// The GT's uncertainty end to end on a real gtbenchd: covariance uploads
// through the CLI, score intervals, and ties on the leaderboard.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/trajectory/formats.h"
#include "common/trajectory/pose_covariances.h"
#include "tests/integration/harness.h"

namespace gtbench::testing {
namespace {

Trajectory Curve(size_t n) {
  Trajectory t;
  for (size_t i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) * 0.05;
    t.stamps_ns.push_back(int64_t{1'000'000'000} + static_cast<int64_t>(i) * 100'000'000);
    t.positions.emplace_back(10 * std::cos(s), 6 * std::sin(s), 0.2 * std::sin(3 * s));
    t.rotations.push_back(Eigen::AngleAxisd(s, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  }
  return t;
}

Trajectory Wobbled(const Trajectory& gt, double amplitude_m) {
  Trajectory est = gt;
  for (size_t i = 0; i < est.size(); ++i) {
    const double k = static_cast<double>(i);
    est.positions[i] += amplitude_m * Eigen::Vector3d(std::sin(1.7 * k), std::cos(2.3 * k), 0);
  }
  return est;
}

std::string CovarianceFile(const Trajectory& gt, double variance) {
  PoseCovariances c;
  c.dim = 3;
  for (size_t i = 0; i < gt.size(); ++i) {
    for (int k = 0; k < 9; ++k) c.values.push_back(k % 4 == 0 ? variance : 0.0);
  }
  return FormatCovarianceCsv(gt.stamps_ns, c);
}

void Write(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

TEST(GtUncertaintyTest, IntervalsComeFromTheCovarianceAndAWiderOneTurnsARankingIntoATie) {
  TempDir dir;
  auto server = ServerProcess::Start(dir.path() / "data");
  ASSERT_TRUE(server);
  const std::string token = ReadCuratorToken(dir.path() / "data");
  Client curator(server->address(), token);
  v1::Benchmark b;
  b.set_display_name("uncertain");
  *b.add_metrics() = ApeSe3Metric("ape");
  ASSERT_TRUE(curator.CreateBenchmark("gu", b).ok());
  const auto cli = [&](std::vector<std::string> args) {
    args.insert(args.end(), {"--server", server->address(), "--token", token});
    return RunCli(args);
  };

  const Trajectory gt = Curve(300);
  const auto gt_path = dir.path() / "gt.tum";
  Write(gt_path, *FormatTrajectory(gt, TrajectoryFormat::kTum));
  // A bad covariance file is refused with its line, and nothing is stored.
  // Line 3 (pose 1) ends in c33 = nan.
  std::string bad = CovarianceFile(gt, 1e-6);
  const size_t third_line = bad.find('\n', bad.find('\n') + 1) + 1;
  {
    std::string row = bad.substr(third_line, bad.find('\n', third_line) - third_line);
    const std::string nan_row = row.substr(0, row.rfind(',')) + ",nan";
    bad.replace(third_line, row.size(), nan_row);
  }
  Write(dir.path() / "bad.cov.csv", bad);
  auto refused = cli({"sequence", "add", "--benchmark", "gu", "--id", "s", "--gt", gt_path.string(),
                      "--covariance", (dir.path() / "bad.cov.csv").string()});
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE(refused.err.find("bad.cov.csv:3: pose 1: c33 is nan, not finite"), std::string::npos)
      << refused.err;
  auto listed = cli({"sequence", "list", "--benchmark", "gu", "--json"});
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  EXPECT_TRUE(nlohmann::json::parse(listed.out)["sequences"].empty());

  // A tight covariance (1 mm): two methods 3 cm apart rank apart.
  Write(dir.path() / "tight.cov.csv", CovarianceFile(gt, 1e-6));
  auto added = cli({"sequence", "add", "--benchmark", "gu", "--id", "s", "--gt", gt_path.string(),
                    "--covariance", (dir.path() / "tight.cov.csv").string(), "--json"});
  ASSERT_EQ(added.exit_code, 0) << added.err;
  EXPECT_TRUE(nlohmann::json::parse(added.out)["ground_truth_has_covariance"].get<bool>());

  Client alice(server->address(), curator.CreateToken("alice", v1::ROLE_SUBMITTER));
  std::vector<std::string> names;
  for (double amplitude : {0.05, 0.08}) {
    v1::CreateSubmissionResponse response;
    const std::string est = *FormatTrajectory(Wobbled(gt, amplitude), TrajectoryFormat::kTum);
    ASSERT_TRUE(alice.Submit("gu", "m" + std::to_string(names.size()), {{"s", est}}, &response).ok());
    names.push_back(response.submission().name());
    const v1::Submission done = alice.WaitForResult(names.back());
    ASSERT_EQ(done.state(), v1::SUBMISSION_STATE_SUCCEEDED) << done.failure_reason();
    ASSERT_EQ(done.scores_size(), 1);
    const v1::Score& score = done.scores(0);
    ASSERT_TRUE(score.has_value_low() && score.has_value_high());
    EXPECT_LE(score.value_low(), score.value());
    EXPECT_GE(score.value_high(), score.value());
    EXPECT_LT(score.value_high() - score.value_low(), 0.01);
  }
  auto board = cli({"leaderboard", "--benchmark", "gu", "--json"});
  ASSERT_EQ(board.exit_code, 0) << board.err;
  auto rows = nlohmann::json::parse(board.out)["rows"];
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0]["tie_group"], 1);
  EXPECT_EQ(rows[1]["tie_group"], 2);
  EXPECT_FALSE(rows[1]["tied_with_previous"].get<bool>());
  EXPECT_LE(rows[0]["value_low"].get<double>(), rows[0]["values"][0].get<double>());

  // The same GT with a 10 cm covariance: the intervals overlap, a tie.
  Write(dir.path() / "wide.cov.csv", CovarianceFile(gt, 1e-2));
  auto replaced = cli({"sequence", "replace-gt", "--benchmark", "gu", "--id", "s", "--gt",
                       gt_path.string(), "--covariance", (dir.path() / "wide.cov.csv").string()});
  ASSERT_EQ(replaced.exit_code, 0) << replaced.err;
  EXPECT_NE(replaced.out.find("with covariances"), std::string::npos) << replaced.out;
  for (const std::string& name : names) {
    const v1::Submission done = alice.WaitForResult(name);
    ASSERT_EQ(done.state(), v1::SUBMISSION_STATE_SUCCEEDED);
    EXPECT_EQ(done.scores(0).ground_truth_version(), 2);
  }
  board = cli({"leaderboard", "--benchmark", "gu", "--json"});
  ASSERT_EQ(board.exit_code, 0) << board.err;
  rows = nlohmann::json::parse(board.out)["rows"];
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0]["rank"], 1);
  EXPECT_EQ(rows[1]["rank"], 2);  // still ranked
  EXPECT_EQ(rows[1]["tie_group"], 1);
  EXPECT_TRUE(rows[1]["tied_with_previous"].get<bool>());
  auto text = cli({"leaderboard", "--benchmark", "gu"});
  EXPECT_NE(text.out.find("interval (GT uncertainty)"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("tie 1"), std::string::npos) << text.out;
}

TEST(GtUncertaintyTest, TheDemoLeaderboardShowsIntervalsAndATie) {
  TempDir dir;
  auto server = ServerProcess::Start(dir.path() / "data", {"--demo"});
  ASSERT_TRUE(server);
  const std::string token = ReadCuratorToken(dir.path() / "data");
  Client curator(server->address(), token);
  // The seeded submissions are scored in the background.
  for (int id = 1; id <= 3; ++id) curator.WaitForResult("submissions/" + std::to_string(id));
  auto board = RunCli({"leaderboard", "--benchmark", "demo", "--json", "--server",
                       server->address(), "--token", token});
  ASSERT_EQ(board.exit_code, 0) << board.err;
  const auto rows = nlohmann::json::parse(board.out)["rows"];
  ASSERT_EQ(rows.size(), 3u);
  int tied = 0;
  for (const auto& row : rows) {
    EXPECT_TRUE(row.contains("value_low")) << row.dump();
    tied += row["tied_with_previous"].get<bool>() ? 1 : 0;
  }
  EXPECT_EQ(tied, 1);
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "data" / "demo" / "loop_gt.cov.csv"));
}

}  // namespace
}  // namespace gtbench::testing
