// The operation store and runner on each backend: idempotent creation,
// claims with leases, progress that learns of a cancel, a lease that runs
// out (a killed server) re-running the operation, the attempt cap, and a
// runner that records outcomes.
#include "common/operations/operation_store.h"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include <gtest/gtest.h>

#include "common/operations/operation_runner.h"
#include "common/storage/sql/pool.h"
#include "tests/support/test_database.h"

namespace gtbench {
namespace {

class OperationStoreTest : public ::testing::TestWithParam<sql::Dialect> {
 protected:
  void SetUp() override {
    static std::atomic<int> counter{0};
    unique_ = "gtbop_" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
    dir_ = std::filesystem::temp_directory_path() / unique_;
    std::filesystem::create_directories(dir_);
    const absl::Status opened = database_.Open(GetParam(), dir_, unique_);
    if (absl::IsFailedPrecondition(opened)) GTEST_SKIP() << opened.message();
    ASSERT_TRUE(opened.ok()) << opened;
    auto pool = sql::OpenDatabase(database_.url());
    ASSERT_TRUE(pool.ok()) << pool.status();
    pool_ = std::move(*pool);
    OperationStoreOptions options;
    options.now_ns = [this] { return now_ns_.load(); };
    auto store = OperationStore::Open(*pool_, options);
    ASSERT_TRUE(store.ok()) << store.status();
    store_.emplace(std::move(*store));
  }
  void TearDown() override {
    store_.reset();
    pool_.reset();
    database_.Drop();
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }

  std::pair<Operation, OperationLease> MustClaim(int64_t lease_ns = 1000) {
    const std::vector<std::string> kinds = {"fusion"};
    auto claimed = store_->Claim(kinds, lease_ns);
    EXPECT_TRUE(claimed.ok()) << claimed.status();
    EXPECT_TRUE(claimed.ok() && claimed->has_value());
    return claimed.ok() && claimed->has_value() ? **claimed
                                                : std::pair<Operation, OperationLease>{};
  }
  bool NothingToClaim() {
    const std::vector<std::string> kinds = {"fusion"};
    auto claimed = store_->Claim(kinds, 1000);
    return claimed.ok() && !claimed->has_value();
  }

  std::atomic<int64_t> now_ns_{1'000'000};
  std::string unique_;
  testing::TestDatabase database_;
  std::filesystem::path dir_;
  std::unique_ptr<sql::ConnectionPool> pool_;
  std::optional<OperationStore> store_;
};

TEST_P(OperationStoreTest, CreateIsIdempotentPerCreatorAndRequestId) {
  auto first = store_->Create("fusion", "alice", "request-bytes", "run-1");
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_EQ(first->state, OperationState::kQueued);
  auto again = store_->Create("fusion", "alice", "request-bytes", "run-1");
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(again->id, first->id);
  // Another request under the same id is refused; another creator is free.
  EXPECT_EQ(store_->Create("fusion", "alice", "other", "run-1").status().code(),
            absl::StatusCode::kAlreadyExists);
  auto bob = store_->Create("fusion", "bob", "request-bytes", "run-1");
  ASSERT_TRUE(bob.ok());
  EXPECT_NE(bob->id, first->id);
  // Without an id every call makes a new one.
  auto a = store_->Create("fusion", "alice", "x");
  auto b = store_->Create("fusion", "alice", "x");
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NE(a->id, b->id);
  auto listed = store_->List("alice", "", 0, 10);
  ASSERT_TRUE(listed.ok());
  ASSERT_EQ(listed->size(), 3u);
  EXPECT_EQ((*listed)[0].id, b->id);  // newest first
  auto page2 = store_->List("alice", "", (*listed)[1].id, 10);
  ASSERT_TRUE(page2.ok());
  ASSERT_EQ(page2->size(), 1u);
  EXPECT_EQ((*page2)[0].id, first->id);
}

TEST_P(OperationStoreTest, ClaimReportFinishAndTheLeaseFence) {
  auto created = store_->Create("fusion", "alice", "req");
  ASSERT_TRUE(created.ok());
  ASSERT_TRUE(store_->Create("registration.sequence", "alice", "other").ok());
  auto [op, lease] = MustClaim();
  EXPECT_EQ(op.id, created->id);
  EXPECT_EQ(op.state, OperationState::kRunning);
  EXPECT_EQ(op.attempts, 1);
  EXPECT_EQ(op.request, "req");
  EXPECT_TRUE(NothingToClaim());  // the other kind is not ours

  auto answer = store_->Report(lease, 0.5, "halfway", 1000);
  ASSERT_TRUE(answer.ok());
  EXPECT_FALSE(answer->cancel_requested);
  auto mid = store_->Get(op.id);
  ASSERT_TRUE(mid.ok());
  EXPECT_DOUBLE_EQ(mid->progress, 0.5);
  EXPECT_EQ(mid->stage, "halfway");
  // NaN and out-of-range progress are clamped, not stored.
  ASSERT_TRUE(store_->Report(lease, std::nan(""), "x", 1000).ok());
  ASSERT_TRUE(store_->Report(lease, 7, "x", 1000).ok());
  EXPECT_DOUBLE_EQ(store_->Get(op.id)->progress, 1.0);

  ASSERT_TRUE(store_->Finish(lease, std::string("response\0bytes", 14)).ok());
  auto done = store_->Get(op.id);
  ASSERT_TRUE(done.ok());
  EXPECT_EQ(done->state, OperationState::kSucceeded);
  EXPECT_EQ(done->response, std::string("response\0bytes", 14));
  EXPECT_GT(done->end_time_ns, 0);
  // Finished: the lease no longer works.
  EXPECT_EQ(store_->Finish(lease, std::string("again")).code(), absl::StatusCode::kAborted);
  EXPECT_EQ(store_->Report(lease, 0.1, "", 1000).status().code(), absl::StatusCode::kAborted);
}

TEST_P(OperationStoreTest, AnExpiredLeaseIsClaimedAgainAndTheOldWorkerIsFenced) {
  ASSERT_TRUE(store_->Create("fusion", "alice", "req").ok());
  auto [op, first] = MustClaim(1000);
  EXPECT_TRUE(NothingToClaim());  // leased
  now_ns_ += 2000;                // the worker died: its lease ran out
  auto [again, second] = MustClaim(1000);
  EXPECT_EQ(again.id, op.id);
  EXPECT_EQ(again.attempts, 2);
  EXPECT_GT(second.token, first.token);
  EXPECT_EQ(store_->Report(first, 0.9, "zombie", 1000).status().code(),
            absl::StatusCode::kAborted);
  EXPECT_EQ(store_->Finish(first, std::string("zombie")).code(), absl::StatusCode::kAborted);
  ASSERT_TRUE(store_->Finish(second, absl::InvalidArgumentError("bad stream")).ok());
  auto failed = store_->Get(op.id);
  EXPECT_EQ(failed->state, OperationState::kFailed);
  EXPECT_EQ(failed->error_code, static_cast<int>(absl::StatusCode::kInvalidArgument));
  EXPECT_EQ(failed->error_message, "bad stream");
}

TEST_P(OperationStoreTest, AnOperationThatKillsEveryServerFailsAfterTheLastAttempt) {
  ASSERT_TRUE(store_->Create("fusion", "alice", "poison").ok());
  for (int attempt = 1; attempt <= 3; ++attempt) {
    auto [op, lease] = MustClaim(1000);
    EXPECT_EQ(op.attempts, attempt);
    // Half the time the server is restarted (requeue), else its lease runs out.
    if (attempt % 2 == 0) {
      ASSERT_TRUE(store_->RequeueRunning().ok());
    } else {
      now_ns_ += 2000;
    }
  }
  EXPECT_TRUE(NothingToClaim());
  auto listed = store_->List("", "fusion", 0, 10);
  ASSERT_TRUE(listed.ok());
  ASSERT_EQ(listed->size(), 1u);
  EXPECT_EQ((*listed)[0].state, OperationState::kFailed);
  EXPECT_NE((*listed)[0].error_message.find("every attempt"), std::string::npos);
}

TEST_P(OperationStoreTest, CancelEndsAQueuedOneAndFlagsARunningOne) {
  auto queued = store_->Create("fusion", "alice", "a");
  ASSERT_TRUE(queued.ok());
  auto cancelled = store_->RequestCancel(queued->id);
  ASSERT_TRUE(cancelled.ok());
  EXPECT_EQ(cancelled->state, OperationState::kCancelled);
  EXPECT_TRUE(NothingToClaim());

  ASSERT_TRUE(store_->Create("fusion", "alice", "b").ok());
  auto [op, lease] = MustClaim();
  auto flagged = store_->RequestCancel(op.id);
  ASSERT_TRUE(flagged.ok());
  EXPECT_EQ(flagged->state, OperationState::kRunning);
  EXPECT_TRUE(flagged->cancel_requested);
  auto answer = store_->Report(lease, 0.3, "reading", 1000);
  ASSERT_TRUE(answer.ok());
  EXPECT_TRUE(answer->cancel_requested);
  ASSERT_TRUE(store_->Finish(lease, absl::CancelledError("cancelled by request")).ok());
  EXPECT_EQ(store_->Get(op.id)->state, OperationState::kCancelled);
  // A done one is left as it is.
  auto after = store_->RequestCancel(op.id);
  ASSERT_TRUE(after.ok());
  EXPECT_EQ(after->state, OperationState::kCancelled);
  EXPECT_EQ(store_->Get(12345).status().code(), absl::StatusCode::kNotFound);
}

TEST_P(OperationStoreTest, TheRunnerRunsReportsAndHonoursACancel) {
  std::atomic<bool> release{false};
  OperationRunnerOptions options;
  options.poll_interval = std::chrono::milliseconds(20);
  options.min_report_interval = std::chrono::milliseconds(0);
  OperationRunner runner(*store_, options);
  runner.Register("fusion", [&](const Operation& op, OperationContext& context)
                                -> absl::StatusOr<std::string> {
    if (op.request == "fail") return absl::FailedPreconditionError("no pose rows");
    while (op.request == "slow" && !release) {
      if (absl::Status s = context.Report(0.5, "waiting"); !s.ok()) return s;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return "result of " + op.request;
  });
  runner.Start();
  auto ok = store_->Create("fusion", "alice", "fast");
  auto bad = store_->Create("fusion", "alice", "fail");
  auto slow = store_->Create("fusion", "alice", "slow");
  ASSERT_TRUE(ok.ok() && bad.ok() && slow.ok());
  runner.Notify();
  auto wait_for = [&](int64_t id, OperationState state) {
    for (int i = 0; i < 500; ++i) {
      auto op = store_->Get(id);
      if (op.ok() && op->state == state) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  };
  ASSERT_TRUE(wait_for(ok->id, OperationState::kSucceeded));
  EXPECT_EQ(store_->Get(ok->id)->response, "result of fast");
  ASSERT_TRUE(wait_for(bad->id, OperationState::kFailed));
  EXPECT_EQ(store_->Get(bad->id)->error_message, "no pose rows");
  ASSERT_TRUE(wait_for(slow->id, OperationState::kRunning));
  ASSERT_TRUE(store_->RequestCancel(slow->id).ok());
  ASSERT_TRUE(wait_for(slow->id, OperationState::kCancelled));
  EXPECT_EQ(store_->Get(slow->id)->error_code, static_cast<int>(absl::StatusCode::kCancelled));
  runner.Stop();
}

INSTANTIATE_TEST_SUITE_P(Backends, OperationStoreTest,
                         ::testing::Values(sql::Dialect::kSqlite, sql::Dialect::kPostgres),
                         [](const auto& info) {
                           return info.param == sql::Dialect::kSqlite ? "Sqlite" : "Postgres";
                         });

}  // namespace
}  // namespace gtbench
