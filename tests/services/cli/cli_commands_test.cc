// The CLI's command tree, its JSON schema and its escaping, in-process.
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "services/cli/commands.h"
#include "services/cli/remote_commands.h"
#include "services/cli/json_output.h"
#include "services/cli/remote_common.h"
#include "services/cli/evaluation_json.h"

namespace gtbench::cli {
namespace {

// Every command that runs something: the leaves of the tree, as "a b".
void CollectLeaves(CLI::App* app, const std::string& path, std::vector<std::pair<std::string, CLI::App*>>* out) {
  const auto subs = app->get_subcommands({});
  if (subs.empty()) {
    out->emplace_back(path, app);
    return;
  }
  for (CLI::App* sub : subs) CollectLeaves(sub, path.empty() ? sub->get_name() : path + " " + sub->get_name(), out);
}

class CommandTree : public ::testing::Test {
 protected:
  void SetUp() override {
    AddCommandTree(app_, &exit_code_, [](std::string_view) { return true; }, AddRemoteCommands);
    CollectLeaves(&app_, "", &leaves_);
  }
  CLI::App app_{"gtbench"};
  int exit_code_ = 0;
  std::vector<std::pair<std::string, CLI::App*>> leaves_;
};

TEST_F(CommandTree, HasTheListCommandsAndGet) {
  std::vector<std::string> names;
  for (const auto& [name, app] : leaves_) names.push_back(name);
  for (const char* wanted : {"sequence list", "submission list", "benchmark get", "benchmark close",
                             "benchmark open", "token create", "score ape", "leaderboard"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), wanted), names.end()) << wanted;
  }
  EXPECT_GE(leaves_.size(), 17u);
}

TEST_F(CommandTree, EveryCommandTakesJson) {
  for (const auto& [name, app] : leaves_) {
    EXPECT_NE(app->get_option_no_throw("--json"), nullptr) << name << " lacks --json";
  }
}

TEST_F(CommandTree, EveryOptionHasHelpText) {
  for (const auto& [name, app] : leaves_) {
    for (const CLI::Option* option : app->get_options()) {
      EXPECT_FALSE(option->get_description().empty()) << name << " " << option->get_name();
    }
  }
}

TEST_F(CommandTree, TopLevelHelpNamesEnvironmentAndExitCodes) {
  const std::string help = app_.help();
  for (const char* wanted : {"GTBENCH_SERVER", "GTBENCH_TOKEN", "0  ok", "2  usage",
                             "3  input rejected", "4  server refused"}) {
    EXPECT_NE(help.find(wanted), std::string::npos) << wanted << " missing from\n" << help;
  }
}

TEST_F(CommandTree, SubmitAndUploadsTakeTheNewFlags) {
  auto* submit = app_.get_subcommand("submit");
  EXPECT_NE(submit->get_option_no_throw("--idempotency-key"), nullptr);
  auto* sequence = app_.get_subcommand("sequence");
  for (const char* sub : {"add", "replace-gt"}) {
    EXPECT_NE(sequence->get_subcommand(sub)->get_option_no_throw("--allow-repeated-stamps"), nullptr) << sub;
  }
  auto* create = app_.get_subcommand("benchmark")->get_subcommand("create");
  for (const char* flag : {"--min-hidden-pose-share", "--min-hidden-duration-share", "--failed-quota"}) {
    EXPECT_NE(create->get_option_no_throw(flag), nullptr) << flag;
  }
  auto* lb = app_.get_subcommand("leaderboard");
  EXPECT_NE(lb->get_option_no_throw("--all"), nullptr);
  EXPECT_NE(lb->get_option_no_throw("--page-size"), nullptr);
  auto* ape = app_.get_subcommand("score")->get_subcommand("ape");
  EXPECT_NE(ape->get_option_no_throw("--strict-stamps"), nullptr);
}

TEST(SelectedCommand, IsTheFirstWordThatIsNoOption) {
  const char* a[] = {"gtbench", "--help"};
  EXPECT_EQ(SelectedCommand(2, a), "");
  const char* b[] = {"gtbench", "leaderboard", "--benchmark", "x"};
  EXPECT_EQ(SelectedCommand(4, b), "leaderboard");
}

TEST(JsonSchema, EnumsAreShortLowercaseFlagSpellings) {
  auto name = [](const google::protobuf::EnumDescriptor* e, int number) {
    return EnumValueName(*e->FindValueByNumber(number));
  };
  EXPECT_EQ(name(v1::Alignment_descriptor(), v1::ALIGNMENT_SE3), "se3");
  EXPECT_EQ(name(v1::Metric_descriptor(), v1::METRIC_APE), "ape");
  EXPECT_EQ(name(v1::SubmissionState_descriptor(), v1::SUBMISSION_STATE_SUCCEEDED), "succeeded");
  EXPECT_EQ(name(v1::PoseRelation_descriptor(), v1::POSE_RELATION_TRANSLATION), "trans");
  EXPECT_EQ(name(v1::PoseRelation_descriptor(), v1::POSE_RELATION_ANGLE_DEG), "angle_deg");
  EXPECT_EQ(name(v1::DeltaUnit_descriptor(), v1::DELTA_UNIT_METERS), "m");
  EXPECT_EQ(name(v1::Direction_descriptor(), v1::DIRECTION_HIGHER_IS_BETTER), "higher");
  EXPECT_EQ(name(v1::Statistic_descriptor(), v1::STATISTIC_KITTI_TRANSLATION_PERCENT),
            "kitti_translation_percent");
  EXPECT_EQ(name(v1::RowPolicy_descriptor(), v1::ROW_POLICY_LATEST), "latest");
}

TEST(JsonSchema, Int64IsANumberAndDeprecatedSeriesIsLeftOut) {
  v1::Submission s;
  s.set_create_time_ns(1'700'000'000'123'456'789);
  auto* score = s.add_scores();
  // Deprecated: must not be printed (set through reflection, as the field's
  // accessors are marked deprecated).
  score->GetReflection()->AddDouble(score, v1::Score::descriptor()->FindFieldByName("errors"), 1.0);
  const auto j = MessageToJson(s);
  ASSERT_TRUE(j["create_time_ns"].is_number_integer()) << j.dump();
  EXPECT_EQ(j["create_time_ns"].get<int64_t>(), 1'700'000'000'123'456'789);
  EXPECT_EQ(j["state"], "unspecified");
  EXPECT_FALSE(j["scores"][0].contains("errors"));
  EXPECT_FALSE(j["scores"][0].contains("alignment"));  // unset sub-message
}

TEST(JsonSchema, ServerScoreHasTheOfflineShape) {
  v1::Score score;
  score.set_rmse(0.5);
  score.set_max(2);
  score.set_matched_poses(7);
  auto* a = score.mutable_alignment();
  for (int i = 0; i < 9; ++i) a->add_rotation(i == 0 || i == 4 || i == 8 ? 1 : 0);
  for (double t : {1.0, 2.0, 3.0}) a->add_translation(t);
  a->set_scale(1.5);
  const auto j = ScoreToJson(score);
  Evaluation offline;
  offline.alignment = Sim3{};
  const auto e = EvaluationToJson(offline, false);
  // The same keys in both, at the same places.
  for (const auto& [key, value] : e["stats"].items()) EXPECT_TRUE(j["stats"].contains(key)) << key;
  EXPECT_EQ(j["stats"].size(), 7u);
  EXPECT_EQ(j["stats"]["rmse"], 0.5);
  EXPECT_EQ(j["stats"]["max"], 2.0);
  EXPECT_EQ(j["matched_poses"], 7);
  ASSERT_EQ(j["alignment"]["rotation"].size(), 3u);
  EXPECT_EQ(j["alignment"]["rotation"][1], (nlohmann::json{0.0, 1.0, 0.0}));
  EXPECT_EQ(j["alignment"]["translation"], (nlohmann::json{1.0, 2.0, 3.0}));
  EXPECT_EQ(j["alignment"]["scale"], 1.5);
  EXPECT_EQ(e["alignment"].size(), j["alignment"].size());
}

const std::string kHostile = "ok\x1b[2J\xe2\x80\xae" "drow\x7f\xc2\x9b";  // ESC, U+202E, DEL, C1 CSI

bool HasRawControl(const std::string& s) {
  return s.find('\x1b') != std::string::npos || s.find("\xe2\x80\xae") != std::string::npos ||
         s.find('\x7f') != std::string::npos || s.find("\xc2\x9b") != std::string::npos;
}

TEST(Escaping, JsonWritesBidiDelAndC1AsUnicodeEscapes) {
  v1::Submission s;
  s.set_method_name(kHostile);
  const std::string out = DumpJson(MessageToJson(s));
  EXPECT_FALSE(HasRawControl(out)) << out;
  EXPECT_NE(out.find("\\u202e"), std::string::npos) << out;
  EXPECT_NE(out.find("\\u001b"), std::string::npos) << out;
  EXPECT_NE(out.find("\\u007f"), std::string::npos) << out;
  EXPECT_NE(out.find("\\u009b"), std::string::npos) << out;
  // And a parser reads the original name back.
  EXPECT_EQ(nlohmann::json::parse(out)["method_name"], kHostile);
}

TEST(Escaping, LeaderboardTableEscapesMethodAndSubmitter) {
  v1::Leaderboard board;
  board.set_benchmark("benchmarks/b");
  auto* row = board.add_rows();
  row->set_method_name(kHostile);
  row->set_submitter("eve\xe2\x81\xa6");  // U+2066
  row->set_complete(true);
  row->set_rank(1);
  const std::string table = LeaderboardTable(board);
  EXPECT_FALSE(HasRawControl(table)) << table;
  EXPECT_EQ(table.find("\xe2\x81\xa6"), std::string::npos);
  EXPECT_NE(table.find("ok\\x1b[2J\\u202edrow\\x7f"), std::string::npos) << table;
  EXPECT_NE(table.find("eve\\u2066"), std::string::npos) << table;
}

TEST(Leaderboard, SaysWhenMoreRowsFollow) {
  v1::Leaderboard board;
  board.add_rows()->set_method_name("a");
  board.set_total_rows(120);
  EXPECT_EQ(LeaderboardTable(board).find("of 120 rows"), std::string::npos);
  board.set_next_page_token("p2");
  EXPECT_NE(LeaderboardTable(board).find("1 of 120 rows shown"), std::string::npos);
}

}  // namespace
}  // namespace gtbench::cli
