// `gtbench control-points` as a command line: its JSON for both alignments,
// exit code 2 for bad flags (before any file is read) and 3 for rejected
// files, the message naming file and line.
#include "services/registration/control_points_command.h"
#include "tests/support/scratch_dir.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace gtbench::registration {
namespace {

namespace fs = std::filesystem;

class ControlPointsCommandTest : public gtbench::testing::ScratchDirTest {
 protected:
  int Run(std::vector<std::string> args) {
    args.insert(args.begin(), "control-points");
    std::vector<const char*> argv;
    for (const std::string& a : args) argv.push_back(a.c_str());
    std::ostringstream out, err;
    const int code =
        RunControlPointsCommandLine(static_cast<int>(argv.size()), argv.data(), out, err);
    out_ = out.str();
    err_ = err.str();
    return code;
  }

  std::string out_;
  std::string err_;
};

TEST_F(ControlPointsCommandTest, ReportsErrorsAsGivenAndAfterRigidAlignment) {
  // The map is the survey shifted by (10, 0, 0) with one target off by 0.03 m
  // in z, and one target missing on each side.
  const std::string surveyed = Write("survey.csv",
                                     "id,x,y,z\n"
                                     "T1,0,0,0\nT2,4,0,0\nT3,0,3,0\nT4,4,3,1\nT9,7,7,7\n");
  const std::string measured = Write("map.txt",
                                     "# x y z id from the registered map\n"
                                     "x y z id\n"
                                     "10 0 0 T1\n14 0 0 T2\n10 3 0 T3\n14 3 1.03 T4\n1 1 1 M1\n");
  ASSERT_EQ(Run({"--measured", measured, "--surveyed", surveyed, "--json"}), 0) << err_;
  nlohmann::json j = nlohmann::json::parse(out_);
  EXPECT_EQ(j["measured"], measured);
  EXPECT_EQ(j["surveyed"], surveyed);
  EXPECT_EQ(j["align"], "none");
  EXPECT_EQ(j["matched"], 4);
  EXPECT_EQ(j["unmatched_measured"], nlohmann::json({"M1"}));
  EXPECT_EQ(j["unmatched_surveyed"], nlohmann::json({"T9"}));
  ASSERT_EQ(j["points"].size(), 4u);
  EXPECT_EQ(j["points"][0]["id"], "T1");
  EXPECT_DOUBLE_EQ(j["points"][0]["dx"].get<double>(), 10);
  EXPECT_DOUBLE_EQ(j["points"][0]["error_m"].get<double>(), 10);
  EXPECT_EQ(j["max_id"], "T4");
  EXPECT_FALSE(j.contains("T_survey_map"));

  ASSERT_EQ(Run({"--measured", measured, "--surveyed", surveyed, "--align", "rigid"}), 0) << err_;
  j = nlohmann::json::parse(out_);
  EXPECT_EQ(j["align"], "rigid");
  ASSERT_TRUE(j.contains("T_survey_map"));
  ASSERT_EQ(j["T_survey_map"].size(), 4u);
  EXPECT_NEAR(j["T_survey_map"][0][3].get<double>(), -10, 0.02);
  EXPECT_EQ(j["T_survey_map"][3], nlohmann::json({0.0, 0.0, 0.0, 1.0}));
  // Least squares spreads the 0.03 m over the four: all errors well below it.
  EXPECT_LT(j["max_m"].get<double>(), 0.03);
  EXPECT_GT(j["rmse_m"].get<double>(), 0.0);
}

TEST_F(ControlPointsCommandTest, BadFlagsAreExit2BeforeAnyFileIsRead) {
  EXPECT_EQ(
      Run({"--measured", "missing_a.csv", "--surveyed", "missing_b.csv", "--align", "affine"}), 2);
  EXPECT_EQ(err_.rfind("gtbench control-points: --align", 0), 0u) << err_;
  EXPECT_EQ(Run({"--surveyed", "b.csv"}), 2);  // --measured is required
  EXPECT_EQ(Run({"--measured", "a.csv"}), 2);
  EXPECT_EQ(Run({"--measured", "a.csv", "--surveyed", "b.csv", "--bogus"}), 2);
}

TEST_F(ControlPointsCommandTest, RejectedFilesAreExit3NamingFileAndLine) {
  const std::string good = Write("good.csv", "id,x,y,z\nA,0,0,0\nB,1,0,0\nC,0,1,0\n");
  EXPECT_EQ(Run({"--measured", (dir_ / "missing.csv").string(), "--surveyed", good}), 3);
  EXPECT_NE(err_.find("missing.csv"), std::string::npos) << err_;
  const std::string dup = Write("dup.csv", "id,x,y,z\nA,0,0,0\nA,1,0,0\n");
  EXPECT_EQ(Run({"--measured", good, "--surveyed", dup}), 3);
  EXPECT_NE(err_.find("dup.csv:3"), std::string::npos) << err_;
  const std::string other = Write("other.csv", "id,x,y,z\nX,0,0,0\nY,1,0,0\n");
  EXPECT_EQ(Run({"--measured", good, "--surveyed", other}), 3);
  EXPECT_NE(err_.find("0 control point ids match"), std::string::npos) << err_;
  EXPECT_EQ(std::count(err_.begin(), err_.end(), '\n'), 1) << err_;
}

}  // namespace
}  // namespace gtbench::registration
