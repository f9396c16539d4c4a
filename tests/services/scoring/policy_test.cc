// The access and hidden-data rules, each against every kind of caller:
// curator, the submission's submitter, another submitter, anonymous.
#include "services/scoring/policy.h"

#include <gtest/gtest.h>

namespace gtbench {
namespace {

const Principal kCurator{1, "curator", Role::kCurator};
const Principal kOwner{2, "alice", Role::kSubmitter};
const Principal kOther{3, "bob", Role::kSubmitter};

Submission OwnedByAlice() {
  Submission s;
  s.submitter_id = kOwner.id;
  return s;
}

Sequence Seq(bool hidden) {
  Sequence s;
  s.id = hidden ? "hidden" : "public";
  s.hidden = hidden;
  return s;
}

TEST(PolicyTest, QuotasComeFromTheBenchmarkThenTheServerAndSpareCurators) {
  Benchmark b;
  const QuotaDefaults defaults{.submissions_per_24h = 5, .failed_per_24h = 10};
  EXPECT_EQ(QuotasFor(kOwner, b, defaults).submissions, 5);
  EXPECT_EQ(QuotasFor(kOwner, b, defaults).failed, 10);
  b.quota_per_24h = 2;
  b.failed_quota_per_24h = 3;
  EXPECT_EQ(QuotasFor(kOwner, b, defaults).submissions, 2);
  EXPECT_EQ(QuotasFor(kOwner, b, defaults).failed, 3);
  EXPECT_EQ(QuotasFor(kCurator, b, defaults).submissions, 0);
  EXPECT_EQ(QuotasFor(kCurator, b, defaults).failed, 0);
}

TEST(PolicyTest, OnlyCuratorsMarkBaselinesAndNobodySubmitsToAClosedBenchmark) {
  Benchmark b;
  Submission s = OwnedByAlice();
  EXPECT_TRUE(MaySubmit(kOwner, b, s, "benchmarks/b").ok());
  s.baseline = true;
  EXPECT_EQ(MaySubmit(kOwner, b, s, "benchmarks/b").code(), absl::StatusCode::kPermissionDenied);
  EXPECT_TRUE(MaySubmit(kCurator, b, s, "benchmarks/b").ok());
  b.open = false;
  const absl::Status closed = MaySubmit(kCurator, b, s, "benchmarks/b");
  EXPECT_EQ(closed.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(closed.message().find("benchmarks/b is closed"), std::string_view::npos);
}

TEST(PolicyTest, HiddenGroundTruthIsForCuratorsOnly) {
  for (const auto& caller : {std::optional<Principal>(), std::optional(kOwner),
                             std::optional(kOther)}) {
    EXPECT_TRUE(MaySeeGroundTruth(caller, Seq(false)));
    EXPECT_FALSE(MaySeeGroundTruth(caller, Seq(true)));
  }
  EXPECT_TRUE(MaySeeGroundTruth(kCurator, Seq(true)));
}

TEST(PolicyTest, FailureReasonsAreForTheOwnerRedactedAndCuratorsWhole) {
  const Submission s = OwnedByAlice();
  EXPECT_EQ(FailureReasonView(kCurator, s), ReasonView::kFull);
  EXPECT_EQ(FailureReasonView(kOwner, s), ReasonView::kOwner);
  EXPECT_EQ(FailureReasonView(kOther, s), ReasonView::kNone);
  EXPECT_EQ(FailureReasonView(std::nullopt, s), ReasonView::kNone);
}

TEST(PolicyTest, ScoreDetailAndErrorSeriesFollowOwnershipAndHiddenness) {
  const Submission s = OwnedByAlice();
  EXPECT_TRUE(MaySeeScoreDetail(kCurator, s, Seq(true)));
  EXPECT_TRUE(MaySeeScoreDetail(kOwner, s, Seq(false)));
  EXPECT_FALSE(MaySeeScoreDetail(kOwner, s, Seq(true)));
  EXPECT_FALSE(MaySeeScoreDetail(kOther, s, Seq(false)));
  EXPECT_FALSE(MaySeeScoreDetail(std::nullopt, s, Seq(false)));

  EXPECT_TRUE(MayReadErrorSeries(kOwner, s).ok());
  EXPECT_EQ(MayReadErrorSeries(kOther, s).code(), absl::StatusCode::kPermissionDenied);
  EXPECT_TRUE(MayReadErrorSeriesOn(kOwner, s, Seq(false), "benchmarks/b/sequences/public").ok());
  const absl::Status hidden =
      MayReadErrorSeriesOn(kOwner, s, Seq(true), "benchmarks/b/sequences/hidden");
  EXPECT_EQ(hidden.code(), absl::StatusCode::kPermissionDenied);
  EXPECT_NE(hidden.message().find("is hidden"), std::string_view::npos);
  // Another submitter is refused before anything about the sequence is said.
  const absl::Status other = MayReadErrorSeriesOn(kOther, s, Seq(true), "x");
  EXPECT_EQ(other.message().find("hidden"), std::string_view::npos);
  EXPECT_TRUE(MayReadErrorSeriesOn(kCurator, s, Seq(true), "x").ok());
}

}  // namespace
}  // namespace gtbench
