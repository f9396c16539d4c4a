// The CLI side of the hardening issue (#5), against real processes: --help
// names what scripts need, every command takes --json, repeated stamps are
// kept with a warning unless --strict-stamps, a retried submit makes one
// submission, hostile names never reach the terminal raw, and the new list,
// get and paging commands.
#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/integration/harness.h"
#include "tests/support/test_data.h"

namespace gtbench::testing {
namespace {

std::string SharedPath(const std::string& relative) { return SharedDataPath(relative).string(); }

// The subcommand names a `--help` text lists under "Subcommands:".
std::vector<std::string> SubcommandsIn(const std::string& help) {
  std::vector<std::string> names;
  std::istringstream in(help);
  std::string line;
  bool in_list = false;
  while (std::getline(in, line)) {
    if (line.rfind("Subcommands:", 0) == 0) {
      in_list = true;
      continue;
    }
    if (!in_list) continue;
    if (line.size() < 3 || line[0] != ' ' || line[2] == ' ') break;
    names.push_back(line.substr(2, line.find(' ', 2) - 2));
  }
  return names;
}

// Every command that runs something, found by walking `--help`.
std::vector<std::vector<std::string>> LeafCommands(const std::vector<std::string>& prefix = {}) {
  std::vector<std::string> args = prefix;
  args.push_back("--help");
  const CommandResult r = RunCli(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto subs = SubcommandsIn(r.out);
  if (subs.empty()) return {prefix};
  std::vector<std::vector<std::string>> leaves;
  for (const auto& sub : subs) {
    auto path = prefix;
    path.push_back(sub);
    for (auto& leaf : LeafCommands(path)) leaves.push_back(leaf);
  }
  return leaves;
}

std::string Join(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : " ") + w;
  return out;
}

void WriteFile(const std::filesystem::path& path, const std::string& text) { std::ofstream(path) << text; }

// Four TUM poses whose third repeats the second's stamp (line 3).
const char kRepeatedStamp[] =
    "0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n2 2 0 0 0 0 0 1\n";

TEST(CliHelp, NamesTheEnvironmentAndTheExitCodes) {
  const CommandResult r = RunCli({"--help"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* wanted : {"GTBENCH_SERVER", "GTBENCH_TOKEN", "Exit codes", "0  ok", "2  usage",
                             "3  input rejected", "4  server refused"}) {
    EXPECT_NE(r.out.find(wanted), std::string::npos) << wanted << " not in\n" << r.out;
  }
}

TEST(CliJson, EveryCommandAcceptsJson) {
  TempDir dir;
  const auto good = dir.path() / "good.txt";
  WriteFile(good, "0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n2 2 1 0 0 0 0 1\n");
  // What each command needs besides --json; a command missing here fails the
  // test, so a new command cannot come without being checked.
  const std::map<std::string, std::vector<std::string>> required = {
      {"score ape", {"--ref", good.string(), "--est", good.string()}},
      {"score rpe", {"--ref", good.string(), "--est", good.string()}},
      {"score kitti", {"--ref", good.string(), "--est", good.string()}},
      {"benchmark create", {"--id", "b"}},
      {"benchmark list", {}},
      {"benchmark get", {"b"}},
      {"benchmark close", {"--id", "b"}},
      {"benchmark open", {"--id", "b"}},
      {"sequence add", {"--benchmark", "b", "--id", "s", "--gt", good.string()}},
      {"sequence replace-gt", {"--benchmark", "b", "--id", "s", "--gt", good.string()}},
      {"sequence list", {"--benchmark", "b"}},
      {"submit", {"--benchmark", "b", "--method", "m", "--traj", "s=" + good.string(), "--retries", "0"}},
      {"submission get", {"1"}},
      {"submission watch", {"1"}},
      {"submission list", {"--benchmark", "b"}},
      {"leaderboard", {"--benchmark", "b"}},
      {"token create", {"--owner", "o"}},
      {"token list", {}},
      {"token revoke", {"1"}},
      {"token whoami", {}},
      {"dataset create", {"--id", "d"}},
      {"dataset list", {}},
      {"dataset get", {"d"}},
      {"stream create", {"--dataset", "d", "--id", "s", "--kind", "point_cloud"}},
      {"stream list", {"--dataset", "d"}},
      {"acquisitions list", {"--dataset", "d", "--stream", "s"}},
      {"cloud export", {"--dataset", "d", "--stream", "s", "--seq", "1", "--out",
                        (dir.path() / "out.ply").string()}},
      // The importers read their files first (exit 3 for a bad one), then
      // call the server.
      {"import scans", {(dir.path() / "scans").string(), "--dataset", "d"}},
      {"import trajectory", {good.string(), "--dataset", "d"}},
      {"import rawseeds", {(dir.path() / "gt.csv").string(), "--dataset", "d"}},
      {"import rosbag2", {(dir.path() / "none.db3").string(), "--dataset", "d"}},
      {"fusion start", {"--request", (dir.path() / "fusion.json").string()}},
      {"registration start", {"--request", (dir.path() / "registration.json").string()}},
      {"registration pair", {"--source", (dir.path() / "scans" / "a.pcd").string(), "--target",
                             (dir.path() / "scans" / "a.pcd").string()}},
      {"operation get", {"1"}},
      {"operation list", {}},
      {"operation wait", {"1", "--max-wait", "1"}},
      {"operation cancel", {"1"}},
  };
  WriteFile(dir.path() / "fusion.json",
            R"({"sources": [{"stream": "datasets/d/streams/s"}], "publishTo": ""})");
  WriteFile(dir.path() / "registration.json",
            R"({"scans": "datasets/d/streams/s", "poseStream": "registered"})");
  std::filesystem::create_directories(dir.path() / "scans");
  WriteFile(dir.path() / "scans" / "a.pcd",
            "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\n"
            "HEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  WriteFile(dir.path() / "gt.csv", "1.0,0,0,0\n2.0,1,0,0\n");
  const auto leaves = LeafCommands();
  EXPECT_GE(leaves.size(), required.size());
  for (const auto& leaf : leaves) {
    const std::string name = Join(leaf);
    auto it = required.find(name);
    if (it == required.end()) {
      ADD_FAILURE() << "no arguments known for `" << name << "`: add it to this test";
      continue;
    }
    std::vector<std::string> args = leaf;
    args.insert(args.end(), it->second.begin(), it->second.end());
    args.push_back("--json");
    if (leaf[0] == "score") {
      const CommandResult r = RunCli(args);
      // kitti refuses a 2 m path (exit 3); what matters is that --json parsed.
      EXPECT_NE(r.exit_code, 2) << name << ": " << r.err;
      if (r.exit_code == 0) {
        EXPECT_TRUE(nlohmann::json::accept(r.out)) << name << ": " << r.out;
      }
      continue;
    }
    // Port 1 refuses connections: the flags parsed (not 2), the call failed (4).
    args.insert(args.end(), {"--server", "127.0.0.1:1", "--timeout", "5"});
    const CommandResult r = RunCli(args, {{"GTBENCH_TOKEN", "t"}});
    if (name == "import rosbag2") {
      EXPECT_EQ(r.exit_code, 3) << name << ": " << r.err;  // no such bag
      continue;
    }
    EXPECT_EQ(r.exit_code, 4) << name << ": " << r.err;
  }
}

TEST(CliScore, RepeatedStampIsKeptWithAWarningNamingFileAndLine) {
  TempDir dir;
  const auto ref = dir.path() / "ref.txt";
  WriteFile(ref, kRepeatedStamp);
  const CommandResult r = RunCli({"score", "ape", "--ref", ref.string(), "--est", ref.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("ref.txt:3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GE(j["matched_poses"].get<int>(), 3);  // the repeat was not dropped before scoring
  EXPECT_EQ(j["stats"]["max"], 0.0);            // an exact copy
  // The old flag is still accepted.
  EXPECT_EQ(RunCli({"score", "ape", "--ref", ref.string(), "--est", ref.string(),
                    "--allow-repeated-stamps"}).exit_code, 0);
}

TEST(CliScore, StrictStampsRefusesARepeatWithExitThreeAndFileLine) {
  TempDir dir;
  const auto ref = dir.path() / "ref.txt";
  WriteFile(ref, kRepeatedStamp);
  const CommandResult r =
      RunCli({"score", "ape", "--ref", ref.string(), "--est", ref.string(), "--strict-stamps"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("ref.txt:3"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(CliScore, OfficialFr2DeskGroundTruthScoresWithItsRepeatNamed) {
  GTB_REQUIRE_SHARED_DATA("trajectories/tum_rgbd/fr2_desk_groundtruth.txt");
  const CommandResult r =
      RunCli({"score", "ape", "--align", "se3", "--ref",
              SharedPath("trajectories/tum_rgbd/fr2_desk_groundtruth.txt"), "--est",
              SharedPath("trajectories/tum_rgbd/fr2_desk_ORB.txt"), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("fr2_desk_groundtruth.txt:10863"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["matched_poses"], 2174);
}

// A curator's benchmark "b" with public sequence "s" (fr1/xyz GT), made with
// the CLI, and a submitter token.
class CliServer : public ::testing::Test {
 protected:
  void SetUp() override {
    GTB_REQUIRE_SHARED_DATA("trajectories/tum_rgbd/freiburg1_xyz-rgbdslam.txt");
    server_ = ServerProcess::Start(dir_.path() / "data");
    ASSERT_NE(server_, nullptr);
    curator_ = {{"GTBENCH_SERVER", server_->address()},
                {"GTBENCH_TOKEN", ReadCuratorToken(dir_.path() / "data")}};
    auto r = RunCli({"benchmark", "create", "--id", "b", "--quota", "10"}, curator_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = RunCli({"sequence", "add", "--benchmark", "b", "--id", "s", "--gt",
                SharedPath("trajectories/tum_rgbd/freiburg1_xyz-groundtruth.txt")},
               curator_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = RunCli({"token", "create", "--owner", "carol", "--json"}, curator_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    carol_ = {{"GTBENCH_SERVER", server_->address()},
              {"GTBENCH_TOKEN", nlohmann::json::parse(r.out)["token"].get<std::string>()}};
  }
  std::string Estimate() const { return "s=" + SharedPath("trajectories/tum_rgbd/freiburg1_xyz-rgbdslam.txt"); }

  TempDir dir_;
  std::unique_ptr<ServerProcess> server_;
  std::map<std::string, std::string> curator_, carol_;
};

TEST_F(CliServer, SubmitRepeatedWithTheSameIdempotencyKeyMakesOneSubmission) {
  // The second call is what a retry after a lost reply sends.
  const std::vector<std::string> submit = {"submit", "--benchmark", "b", "--method", "m", "--traj",
                                           Estimate(), "--idempotency-key", "run-42", "--json"};
  auto first = RunCli(submit, carol_);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  auto second = RunCli(submit, carol_);
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_EQ(nlohmann::json::parse(first.out)["submission"]["name"],
            nlohmann::json::parse(second.out)["submission"]["name"]);
  auto list = RunCli({"submission", "list", "--benchmark", "b", "--json"}, carol_);
  ASSERT_EQ(list.exit_code, 0) << list.err;
  EXPECT_EQ(nlohmann::json::parse(list.out)["submissions"].size(), 1u) << list.out;
  // A different key is a different submission.
  auto other = RunCli({"submit", "--benchmark", "b", "--method", "m2", "--traj", Estimate(),
                       "--idempotency-key", "run-43"}, carol_);
  ASSERT_EQ(other.exit_code, 0) << other.err;
  list = RunCli({"submission", "list", "--benchmark", "b", "--json"}, carol_);
  EXPECT_EQ(nlohmann::json::parse(list.out)["submissions"].size(), 2u) << list.out;
}

TEST_F(CliServer, HostileMethodNameNeverReachesTheTerminalRaw) {
  const std::string hostile = "evil\x1b[31m\xe2\x80\xae" "drow";
  const auto raw = [](const std::string& s) {
    return s.find('\x1b') != std::string::npos || s.find("\xe2\x80\xae") != std::string::npos;
  };
  // The server may refuse the name (it should); either way nothing prints raw.
  auto r = RunCli({"submit", "--benchmark", "b", "--method", hostile, "--traj", Estimate(), "--wait"},
                  carol_);
  EXPECT_FALSE(raw(r.out)) << r.out;
  EXPECT_FALSE(raw(r.err)) << r.err;
  if (r.exit_code != 0) {
    EXPECT_EQ(r.exit_code, 3) << r.err;
    return;
  }
  r = RunCli({"leaderboard", "--benchmark", "b"}, carol_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(raw(r.out)) << r.out;
  EXPECT_NE(r.out.find("evil\\x1b[31m\\u202edrow"), std::string::npos) << r.out;
  r = RunCli({"leaderboard", "--benchmark", "b", "--json"}, carol_);
  EXPECT_FALSE(raw(r.out)) << r.out;
  EXPECT_EQ(nlohmann::json::parse(r.out)["rows"][0]["method_name"], hostile);
}

TEST_F(CliServer, ListsGetsPagesAndStreamsTheErrorSeries) {
  for (const char* method : {"m1", "m2"}) {
    auto r = RunCli({"submit", "--benchmark", "b", "--method", method, "--traj", Estimate(), "--wait"}, carol_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  auto r = RunCli({"benchmark", "get", "b", "--json"}, carol_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["name"], "benchmarks/b");
  EXPECT_EQ(j["metrics"][0]["alignment"], "se3");
  EXPECT_EQ(j["submission_quota_per_24h"], 10);
  r = RunCli({"sequence", "list", "--benchmark", "b", "--json"}, carol_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["sequences"].size(), 1u);
  EXPECT_EQ(j["sequences"][0]["ground_truth_poses"], 3000);  // SOURCES.md: 3000 poses
  // One row per page: the table says there is more; --all shows both.
  r = RunCli({"leaderboard", "--benchmark", "b", "--page-size", "1"}, carol_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("1 of 2 rows shown"), std::string::npos) << r.out;
  r = RunCli({"leaderboard", "--benchmark", "b", "--page-size", "1", "--all", "--json"}, carol_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["rows"].size(), 2u);
  EXPECT_EQ(j["next_page_token"], "");
  // The per-pose errors of a public sequence come from GetErrorSeries.
  r = RunCli({"submission", "list", "--benchmark", "b", "--json"}, carol_);
  const std::string name = nlohmann::json::parse(r.out)["submissions"][0]["name"];
  r = RunCli({"submission", "get", name, "--full", "--json"}, carol_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["state"], "succeeded");
  ASSERT_FALSE(j["scores"].empty());
  const auto& score = j["scores"][0];
  EXPECT_EQ(score["stats"].size(), 7u);
  EXPECT_TRUE(score["matched_poses"].is_number_integer());
  ASSERT_TRUE(score.contains("errors")) << r.out.substr(0, 2000);
  EXPECT_EQ(score["errors"].size(), score["error_count"].get<size_t>());
  EXPECT_EQ(score["stamps_ns"].size(), score["errors"].size());
  EXPECT_EQ(score["alignment"]["rotation"].size(), 3u);
}

}  // namespace
}  // namespace gtbench::testing
