#include "services/scoring/scoring_store.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/services/scoring/scoring_store_fixture.h"

namespace gtbench {
namespace {

using testing_support::kHourNs;
using testing_support::Line;
using testing_support::ScoringStoreTest;

GTB_INSTANTIATE_STORE_BACKENDS(ScoringStoreTest);

TEST_P(ScoringStoreTest, QuotaCountsTheRollingDayAndIgnoresFailures) {
  const int64_t t0 = 100 * kHourNs;
  auto first = Submit(2, t0);
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(first->remaining_quota, 1);
  auto second = Submit(2, t0 + 1);
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second->remaining_quota, 0);
  EXPECT_EQ(Submit(2, t0 + 2).status().code(), absl::StatusCode::kResourceExhausted);
  // A failed one frees its slot.
  auto job = store_->ClaimNextQueued(t0 + 3);
  ASSERT_TRUE(job.ok() && job->has_value());
  ASSERT_TRUE(store_->FailSubmission(**job, "no match", t0 + 4).ok());
  EXPECT_TRUE(Submit(2, t0 + 5).ok());
  // A day later the first two have aged out.
  EXPECT_TRUE(Submit(2, t0 + 24 * kHourNs + 2).ok());
}

TEST_P(ScoringStoreTest, ClosedBenchmarkOrExhaustedQuotaLeavesNoRow) {
  Benchmark b = *store_->GetBenchmark("b");
  b.open = false;
  ASSERT_TRUE(store_->UpdateBenchmark(b).ok());
  EXPECT_EQ(Submit(0, 2).status().code(), absl::StatusCode::kFailedPrecondition);
  b.open = true;
  ASSERT_TRUE(store_->UpdateBenchmark(b).ok());
  ASSERT_TRUE(Submit(1, 3).ok());
  EXPECT_EQ(Submit(1, 4).status().code(), absl::StatusCode::kResourceExhausted);
  auto all = store_->ListSubmissions("b", std::nullopt, 0, 100);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 1u);
}

size_t CountFiles(const std::filesystem::path& dir) {
  size_t n = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    n += entry.is_regular_file() ? 1 : 0;
  }
  return n;
}

TEST_P(ScoringStoreTest, RefusedRequestsWriteNoBlob) {
  ASSERT_TRUE(Submit(1, 10).ok());
  const size_t before = CountFiles(options_.blob_dir);
  Submission m;
  m.benchmark_id = "b";
  m.submitter_id = alice_.id;
  m.method_name = "other";
  Trajectory fresh = Line(7);  // content no blob has yet
  EXPECT_EQ(store_->CreateSubmission(m, {{"s", fresh}}, 1, 0, 11).status().code(),
            absl::StatusCode::kResourceExhausted);
  Sequence again;
  again.benchmark_id = "b";
  again.id = "s";
  EXPECT_EQ(store_->CreateSequence(again, fresh).status().code(), absl::StatusCode::kAlreadyExists);
  again.benchmark_id = "missing";
  EXPECT_EQ(store_->CreateSequence(again, fresh).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(CountFiles(options_.blob_dir), before);
}

TEST_P(ScoringStoreTest, RunningWorkIsRequeuedAfterARestart) {
  ASSERT_TRUE(Submit(0, 1).ok());
  auto job = store_->ClaimNextQueued(2);
  ASSERT_TRUE(job.ok() && job->has_value());
  EXPECT_EQ(store_->GetSubmission((*job)->submission_id)->state, SubmissionState::kRunning);
  Reopen();
  auto requeued = store_->RequeueRunning(3);
  ASSERT_TRUE(requeued.ok());
  EXPECT_EQ(*requeued, 1);
  EXPECT_EQ(store_->GetSubmission((*job)->submission_id)->state, SubmissionState::kQueued);
  // The stale claim cannot finish it any more.
  ASSERT_TRUE(store_->FinishSubmission(**job, {}, 4).ok());
  EXPECT_EQ(store_->GetSubmission((*job)->submission_id)->state, SubmissionState::kQueued);
}

TEST_P(ScoringStoreTest, FinishedScoresRoundTripWithTheirAlignment) {
  ASSERT_TRUE(Submit(0, 1).ok());
  auto job = store_->ClaimNextQueued(2);
  ASSERT_TRUE(job.ok() && job->has_value());
  Score score;
  score.sequence_id = "s";
  score.metric = "ape";
  score.gt_version = 1;
  score.value = 0.25;
  score.stats.rmse = 0.25;
  Sim3 T;
  T.scale = 2;
  T.translation = Eigen::Vector3d(1, 2, 3);
  score.alignment = T;
  ErrorSeries series;
  series.errors = {0.1, 0.2, 0.4};
  series.stamps_ns = {1, 2, 3};
  auto sha = store_->PutSeries(series);
  ASSERT_TRUE(sha.ok());
  score.series_sha256 = *sha;
  ASSERT_TRUE(store_->FinishSubmission(**job, {score}, 3).ok());
  Reopen();
  auto done = store_->GetSubmission((*job)->submission_id);
  ASSERT_TRUE(done.ok());
  EXPECT_EQ(done->state, SubmissionState::kSucceeded);
  ASSERT_EQ(done->scores.size(), 1u);
  ASSERT_TRUE(done->scores[0].alignment.has_value());
  EXPECT_EQ(done->scores[0].alignment->scale, 2);
  EXPECT_EQ(done->scores[0].alignment->translation, Eigen::Vector3d(1, 2, 3));
  auto loaded = store_->LoadSeries(done->scores[0].series_sha256);
  ASSERT_TRUE(loaded.ok());
  EXPECT_EQ(loaded->errors, series.errors);
  EXPECT_EQ(loaded->stamps_ns, series.stamps_ns);
}

TEST_P(ScoringStoreTest, ReplacingGroundTruthBumpsTheVersionAndRequeues) {
  ASSERT_TRUE(Submit(0, 1).ok());
  auto job = store_->ClaimNextQueued(2);
  ASSERT_TRUE(store_->FinishSubmission(**job, {}, 3).ok());
  auto replaced = store_->ReplaceGroundTruth("b", "s", Line(20), 4);
  ASSERT_TRUE(replaced.ok()) << replaced.status();
  EXPECT_EQ(replaced->gt_version, 2);
  EXPECT_EQ(replaced->gt_poses, 20);
  EXPECT_EQ(store_->GetSubmission((*job)->submission_id)->state, SubmissionState::kQueued);
  auto gt = store_->LoadTrajectory(replaced->gt_sha256);
  ASSERT_TRUE(gt.ok());
  EXPECT_EQ(gt->size(), 20u);
  EXPECT_EQ(store_->ReplaceGroundTruth("b", "nope", Line(2), 5).status().code(),
            absl::StatusCode::kNotFound);
}

TEST_P(ScoringStoreTest, DuplicatesAreAlreadyExists) {
  Benchmark b = *store_->GetBenchmark("b");
  EXPECT_EQ(store_->CreateBenchmark(b).code(), absl::StatusCode::kAlreadyExists);
  Sequence s;
  s.benchmark_id = "b";
  s.id = "s";
  EXPECT_EQ(store_->CreateSequence(s, Line(3)).status().code(), absl::StatusCode::kAlreadyExists);
  s.benchmark_id = "nope";
  EXPECT_EQ(store_->CreateSequence(s, Line(3)).status().code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace gtbench

namespace gtbench {
namespace {

using testing_support::Line;
using testing_support::ScoringStoreTest;

class ScoringStoreHardeningBase : public ScoringStoreTest {
 protected:
  Submission Meta() {
    Submission m;
    m.benchmark_id = "b";
    m.submitter_id = alice_.id;
    m.method_name = "m";
    return m;
  }
};
class ScoringStoreHardeningTest : public ScoringStoreHardeningBase {};
GTB_INSTANTIATE_STORE_BACKENDS(ScoringStoreHardeningTest);

TEST_P(ScoringStoreHardeningTest, SameIdempotencyKeyReturnsTheFirstSubmission) {
  Submission m = Meta();
  m.idempotency_key = "ci-run-17";
  auto first = store_->CreateSubmission(m, {{"s", Line(10)}}, 0, 0, 10);
  ASSERT_TRUE(first.ok()) << first.status();
  auto again = store_->CreateSubmission(m, {{"s", Line(10)}}, 0, 0, 11);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_TRUE(again->replayed);
  EXPECT_EQ(again->id, first->id);
  auto all = store_->ListSubmissions("b", std::nullopt, 0, 100);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 1u);
}

TEST_P(ScoringStoreHardeningTest, FailedQuotaStopsAfterTheLimitAndFailedBlobsGo) {
  for (int i = 0; i < 2; ++i) {
    Submission m = Meta();
    m.method_name = "m" + std::to_string(i);
    Trajectory t = Line(11 + i);  // distinct bytes, distinct blobs (and not the GT's Line(10))
    auto created = store_->CreateSubmission(m, {{"s", t}}, 0, 2, 10 + i);
    ASSERT_TRUE(created.ok()) << created.status();
    auto job = store_->ClaimNextQueued(20 + i);
    ASSERT_TRUE(job.ok() && job->has_value());
    auto before = store_->GetSubmission(created->id);
    ASSERT_TRUE(before.ok());
    const std::string blob = before->trajectories.front().sha256;
    ASSERT_TRUE(store_->LoadTrajectory(blob).ok());
    ASSERT_TRUE(store_->FailSubmission(**job, "sequence s, metric ape: bad", 30 + i).ok());
    EXPECT_FALSE(store_->LoadTrajectory(blob).ok()) << "a failed submission keeps its blob";
  }
  auto third = store_->CreateSubmission(Meta(), {{"s", Line(20)}}, 0, 2, 40);
  EXPECT_EQ(third.status().code(), absl::StatusCode::kResourceExhausted) << third.status();
}

TEST_P(ScoringStoreHardeningTest, ReplacingGroundTruthRequeuesOnlyScoredSubmissions) {
  auto scored = store_->CreateSubmission(Meta(), {{"s", Line(10)}}, 0, 0, 10);
  auto failed = store_->CreateSubmission(Meta(), {{"s", Line(11)}}, 0, 0, 11);
  ASSERT_TRUE(scored.ok() && failed.ok());
  auto job1 = store_->ClaimNextQueued(12);
  auto job2 = store_->ClaimNextQueued(12);
  ASSERT_TRUE(job1.ok() && job1->has_value() && job2.ok() && job2->has_value());
  Score score;
  score.sequence_id = "s";
  score.metric = "ape";
  score.gt_version = 1;
  ASSERT_TRUE(store_->FinishSubmission(**job1, {score}, 13).ok());
  ASSERT_TRUE(store_->FailSubmission(**job2, "bad", 13).ok());
  EXPECT_FALSE(*store_->HasPendingRescore("b"));
  ASSERT_TRUE(store_->ReplaceGroundTruth("b", "s", Line(12), 14).ok());
  EXPECT_EQ(store_->GetSubmission(scored->id)->state, SubmissionState::kQueued);
  EXPECT_EQ(store_->GetSubmission(failed->id)->state, SubmissionState::kFailed);
  EXPECT_TRUE(*store_->HasPendingRescore("b"));
}

TEST_P(ScoringStoreHardeningTest, ATempFileOfAKilledWriteIsGoneAfterReopening) {
  const auto fan_out = options_.blob_dir / "ab";
  std::filesystem::create_directories(fan_out);
  const auto temp = fan_out / ".tmp-abcdef01-XXXXXX";
  { std::ofstream(temp) << "half a blob"; }
  // Replicas sharing the folder leave a young temp file to its writer...
  options_.exclusive = false;
  Reopen();
  EXPECT_TRUE(std::filesystem::exists(temp));
  // ...the only server on the data sweeps it at once.
  options_.exclusive = true;
  Reopen();
  EXPECT_FALSE(std::filesystem::exists(temp));
}

TEST_P(ScoringStoreHardeningTest, GarbageCollectionRemovesOnlyUnreferencedOldBlobs) {
  auto blobs = BlobStore::Open(options_.blob_dir);
  ASSERT_TRUE(blobs.ok());
  auto orphan = blobs->Put("left behind by a crash between rename and commit");
  ASSERT_TRUE(orphan.ok());
  // Young blobs may belong to an upload in flight.
  EXPECT_EQ(*store_->CollectGarbage(std::chrono::hours(1)), 0);
  EXPECT_TRUE(blobs->Contains(*orphan));
  auto removed = store_->CollectGarbage(std::chrono::seconds(-1));
  ASSERT_TRUE(removed.ok()) << removed.status();
  EXPECT_EQ(*removed, 1);
  EXPECT_FALSE(blobs->Contains(*orphan));
  auto sequence = store_->GetSequence("b", "s");
  ASSERT_TRUE(sequence.ok());
  EXPECT_TRUE(store_->LoadTrajectory(sequence->gt_sha256).ok()) << "a named blob was collected";
}

}  // namespace
}  // namespace gtbench
