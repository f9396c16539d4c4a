#include "common/server/resource_name.h"

#include <gtest/gtest.h>

namespace gtbench {
namespace {

constexpr std::string_view kSequence = "benchmarks/{benchmark}/sequences/{sequence}";

TEST(ResourceNameTest, IdsComeBackInOrder) {
  auto ids = ParseResourceName("benchmarks/demo/sequences/fr1", kSequence, "name");
  ASSERT_TRUE(ids.ok()) << ids.status();
  EXPECT_EQ(*ids, (std::vector<std::string>{"demo", "fr1"}));
}

TEST(ResourceNameTest, MismatchesNameTheFieldAndThePattern) {
  for (const char* bad : {"", "benchmarks", "benchmarks/demo", "benchmarks//sequences/fr1",
                          "benchmarks/demo/sequences/", "benchmarks/demo/sequence/fr1",
                          "benchmarks/demo/sequences/fr1/extra", "/benchmarks/demo/sequences/fr1"}) {
    auto ids = ParseResourceName(bad, kSequence, "request.sequence");
    ASSERT_EQ(ids.status().code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_EQ(ids.status().message().rfind("request.sequence: ", 0), 0u) << bad;
    EXPECT_NE(std::string(ids.status().message()).find(kSequence), std::string::npos) << bad;
  }
}

TEST(ResourceNameTest, AHostileNameIsQuotedShortAndEscaped) {
  const std::string hostile = "benchmarks/\x1b[2J" + std::string(100000, 'a');
  auto ids = ParseResourceName(hostile, "benchmarks/{b}/x/{y}", "name");
  ASSERT_FALSE(ids.ok());
  EXPECT_LT(ids.status().message().size(), 300u);
  EXPECT_EQ(ids.status().message().find('\x1b'), std::string_view::npos);
}

TEST(ResourceNameTest, NumericIdsArePositiveDecimalsWithoutLeadingZeros) {
  auto id = ParseNumericResourceName("submissions/17", "submissions/{id}", "name");
  ASSERT_TRUE(id.ok());
  EXPECT_EQ(*id, 17);
  for (const char* bad : {"submissions/0", "submissions/017", "submissions/-3", "submissions/+3",
                          "submissions/3x", "submissions/99999999999999999999", "submissions/ 3"}) {
    EXPECT_EQ(ParseNumericResourceName(bad, "submissions/{id}", "name").status().code(),
              absl::StatusCode::kInvalidArgument)
        << bad;
  }
}

}  // namespace
}  // namespace gtbench
