// The leased job queue on the submissions table, legacy SQLite adoption and
// the change feed across processes, on both backends.
#include <chrono>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "common/auth/token.h"
#include "common/storage/sql/notifier.h"
#include "common/storage/sqlite.h"
#include "services/scoring/change_feed.h"
#include "services/scoring/schema.h"
#include "services/scoring/worker_pool.h"
#include "tests/services/scoring/scoring_store_fixture.h"

namespace gtbench {
namespace {

using testing_support::Line;
using testing_support::ScoringStoreTest;

class ScoringJobsTest : public ScoringStoreTest {};
GTB_INSTANTIATE_STORE_BACKENDS(ScoringJobsTest);

constexpr int64_t kSecondNs = 1'000'000'000;

TEST_P(ScoringJobsTest, AnExpiredLeaseReturnsTheJobAndFencesTheOldWorker) {
  auto created = Submit(0, 1);
  ASSERT_TRUE(created.ok()) << created.status();
  const int64_t t0 = 100 * kSecondNs;
  auto first = store_->ClaimNextQueued(t0, 10 * kSecondNs);
  ASSERT_TRUE(first.ok() && first->has_value()) << first.status();
  EXPECT_EQ((*first)->attempt, 1);
  // Held: nobody else gets it while the lease runs.
  auto none = store_->ClaimNextQueued(t0 + 9 * kSecondNs, 10 * kSecondNs);
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->has_value());
  // Run out: the next claim takes it, with a newer fencing token.
  auto second = store_->ClaimNextQueued(t0 + 11 * kSecondNs, 10 * kSecondNs);
  ASSERT_TRUE(second.ok() && second->has_value());
  EXPECT_EQ((*second)->submission_id, created->id);
  EXPECT_GT((*second)->generation, (*first)->generation);
  EXPECT_EQ((*second)->attempt, 2);
  // The first worker can neither renew nor land its result.
  EXPECT_EQ(store_->RenewLease(**first, t0 + 12 * kSecondNs, 10 * kSecondNs).status().code(),
            absl::StatusCode::kAborted);
  Score stale;
  stale.sequence_id = "s";
  stale.metric = "ape";
  stale.value = 99;
  ASSERT_TRUE(store_->FinishSubmission(**first, {stale}, t0 + 12 * kSecondNs).ok());
  EXPECT_EQ(store_->GetSubmission(created->id)->state, SubmissionState::kRunning);
  Score fresh = stale;
  fresh.value = 0.5;
  ASSERT_TRUE(store_->FinishSubmission(**second, {fresh}, t0 + 13 * kSecondNs).ok());
  auto done = store_->GetSubmission(created->id);
  ASSERT_TRUE(done.ok());
  EXPECT_EQ(done->state, SubmissionState::kSucceeded);
  ASSERT_EQ(done->scores.size(), 1u);
  EXPECT_EQ(done->scores[0].value, 0.5);
}

TEST_P(ScoringJobsTest, RenewingKeepsTheJobFromOtherClaimers) {
  ASSERT_TRUE(Submit(0, 1).ok());
  const int64_t t0 = 100 * kSecondNs;
  auto job = store_->ClaimNextQueued(t0, 10 * kSecondNs);
  ASSERT_TRUE(job.ok() && job->has_value());
  auto renewed = store_->RenewLease(**job, t0 + 8 * kSecondNs, 10 * kSecondNs);
  ASSERT_TRUE(renewed.ok()) << renewed.status();
  EXPECT_EQ(renewed->lease_expires_ns, t0 + 18 * kSecondNs);
  // Past the first expiry, before the renewed one.
  auto none = store_->ClaimNextQueued(t0 + 15 * kSecondNs, 10 * kSecondNs);
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->has_value());
}

TEST_P(ScoringJobsTest, ARetryWaitsForItsBackoffAndShowsNoFailureReason) {
  auto created = Submit(0, 1);
  ASSERT_TRUE(created.ok());
  const int64_t t0 = 100 * kSecondNs;
  auto job = store_->ClaimNextQueued(t0);
  ASSERT_TRUE(job.ok() && job->has_value());
  ASSERT_TRUE(store_->RetrySubmission(**job, "blob read: EIO", t0 + 1, 5 * kSecondNs).ok());
  auto queued = store_->GetSubmission(created->id);
  ASSERT_TRUE(queued.ok());
  EXPECT_EQ(queued->state, SubmissionState::kQueued);
  EXPECT_EQ(queued->failure_reason, "");
  EXPECT_EQ(*store_->LastError(created->id), "blob read: EIO");
  auto early = store_->ClaimNextQueued(t0 + 4 * kSecondNs);
  ASSERT_TRUE(early.ok());
  EXPECT_FALSE(early->has_value()) << "claimed before its backoff ended";
  auto later = store_->ClaimNextQueued(t0 + 6 * kSecondNs);
  ASSERT_TRUE(later.ok() && later->has_value());
  EXPECT_EQ((*later)->attempt, 2);
}

TEST_P(ScoringJobsTest, ConcurrentClaimersNeverShareAJob) {
  constexpr int kJobs = 24;
  for (int i = 0; i < kJobs; ++i) ASSERT_TRUE(Submit(0, 1 + i).ok());
  std::mutex mu;
  std::multiset<int64_t> claimed;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      while (true) {
        auto job = store_->ClaimNextQueued(50 * kSecondNs);
        if (!job.ok()) continue;  // a busy database: try again
        if (!job->has_value()) return;
        std::lock_guard lock(mu);
        claimed.insert((*job)->submission_id);
      }
    });
  }
  for (auto& thread : threads) thread.join();
  EXPECT_EQ(claimed.size(), static_cast<size_t>(kJobs));
  for (int64_t id : claimed) EXPECT_EQ(claimed.count(id), 1u) << "submissions/" << id;
}

// A worker pool tells the submission's fault (nothing to associate) from
// ours (its trajectory blob is unreadable): only the first fails it.
TEST_P(ScoringJobsTest, OnlyTheSubmissionsOwnFaultFailsIt) {
  Submission m;
  m.benchmark_id = "b";
  m.submitter_id = alice_.id;
  m.method_name = "late";
  Trajectory late = Line(10);
  for (int64_t& stamp : late.stamps_ns) stamp += 3600 * kSecondNs;  // matches no GT stamp
  auto unmatched = store_->CreateSubmission(m, {{"s", late}}, 0, 0, 1);
  ASSERT_TRUE(unmatched.ok());
  m.method_name = "lost";
  auto lost = store_->CreateSubmission(m, {{"s", Line(9)}}, 0, 0, 2);
  ASSERT_TRUE(lost.ok());
  const std::string lost_blob = store_->GetSubmission(lost->id)->trajectories[0].sha256;
  std::filesystem::remove(options_.blob_dir / lost_blob.substr(0, 2) / lost_blob);
  ASSERT_FALSE(store_->LoadTrajectory(lost_blob).ok()) << "the blob layout changed";

  ChangeFeed feed;
  WorkerOptions options;
  options.poll_interval = std::chrono::milliseconds(20);
  options.initial_backoff_ns = 3600 * kSecondNs;  // one attempt within the test
  WorkerPool pool(*store_, feed, options);
  pool.Start(1);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline) {
    if (store_->GetSubmission(unmatched->id)->state == SubmissionState::kFailed &&
        !store_->LastError(lost->id)->empty()) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  pool.Stop();
  auto failed = store_->GetSubmission(unmatched->id);
  EXPECT_EQ(failed->state, SubmissionState::kFailed);
  EXPECT_NE(failed->failure_reason.find("sequence s, metric ape"), std::string::npos)
      << failed->failure_reason;
  auto retried = store_->GetSubmission(lost->id);
  EXPECT_EQ(retried->state, SubmissionState::kQueued);
  EXPECT_EQ(retried->failure_reason, "");
  EXPECT_FALSE(store_->LastError(lost->id)->empty());
}

TEST_P(ScoringJobsTest, AWorkerPoolScoresEveryQueuedSubmissionOnce) {
  std::vector<int64_t> ids;
  for (int i = 0; i < 6; ++i) {
    auto created = Submit(0, 1 + i);
    ASSERT_TRUE(created.ok());
    ids.push_back(created->id);
  }
  ChangeFeed feed;
  WorkerPool pool(*store_, feed);
  pool.Start(3);
  pool.Wake();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  auto all_done = [&] {
    for (int64_t id : ids) {
      if (store_->GetSubmission(id)->state != SubmissionState::kSucceeded) return false;
    }
    return true;
  };
  while (!all_done() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  pool.Stop();
  for (int64_t id : ids) {
    auto done = store_->GetSubmission(id);
    ASSERT_EQ(done->state, SubmissionState::kSucceeded) << done->failure_reason;
    EXPECT_EQ(done->scores.size(), 1u);  // one sequence x one metric
    EXPECT_NEAR(done->scores[0].value, 0.0, 1e-9);  // the estimate is the GT
  }
}

TEST_P(ScoringJobsTest, AChangeOnOneFeedWakesAWaiterOnAnother) {
  if (!postgres()) GTEST_SKIP() << "in-process feeds only on SQLite: one process owns the file";
  ChangeFeed here, there;
  auto notifier_here = sql::OpenNotifier(options_.database_url);
  auto notifier_there = sql::OpenNotifier(options_.database_url);
  ASSERT_TRUE(notifier_here.ok() && notifier_there.ok());
  const std::string channel = "feed_" + unique_;
  ASSERT_TRUE(here.Connect(std::move(*notifier_here), channel).ok());
  ASSERT_TRUE(there.Connect(std::move(*notifier_there), channel).ok());
  const uint64_t seen = there.Current();
  here.Notify();
  EXPECT_NE(there.WaitForChange(seen, std::chrono::seconds(5)), seen);
}

// A data directory of the release before schema_migrations: the tables at
// PRAGMA user_version 1, written by the old migrator.
TEST(ScoringStoreLegacyTest, ASqliteFileAtUserVersionOneIsAdoptedAndUpgraded) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("gtbench-legacy-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  {
    auto db = Database::Open((dir / "gtbench.sqlite").string());
    ASSERT_TRUE(db.ok()) << db.status();
    // What the old migrator did for version 1.
    ASSERT_TRUE(db->Exec(kScoringMigrations[0].sql).ok());
    ASSERT_TRUE(db->Exec("PRAGMA user_version = 1").ok());
    ASSERT_TRUE(db->Exec("INSERT INTO principals (name, role, token_sha256, create_time_ns) "
                         "VALUES ('curator', 'curator', '" + HashToken("gtb_legacy") + "', 1)")
                    .ok());
  }
  auto store = ScoringStore::Open(dir);
  ASSERT_TRUE(store.ok()) << store.status();
  // The token of the old release still authenticates, now from `tokens`.
  auto auth = AuthStore::Open((*store)->pool());
  ASSERT_TRUE(auth.ok()) << auth.status();
  auto curator = (*auth)->Authenticate("gtb_legacy", 2);
  ASSERT_TRUE(curator.ok() && curator->has_value()) << curator.status();
  EXPECT_EQ((*curator)->principal.name, "curator");
  EXPECT_EQ((*curator)->principal.role, Role::kCurator);
  auth->reset();
  store->reset();
  auto connection = sql::OpenConnection("sqlite:" + (dir / "gtbench.sqlite").string());
  ASSERT_TRUE(connection.ok());
  auto versions = (*connection)->Execute(
      "SELECT COUNT(*), MAX(version) FROM schema_migrations WHERE component = 'scoring'");
  ASSERT_TRUE(versions.ok()) << versions.status();
  EXPECT_EQ(versions->rows[0].Int64(0), static_cast<int64_t>(kScoringMigrations.size()));
  EXPECT_EQ(versions->rows[0].Int64(1), kScoringMigrations.back().version);
  connection->reset();
  // Opening again changes nothing.
  ASSERT_TRUE(ScoringStore::Open(dir).ok());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gtbench
