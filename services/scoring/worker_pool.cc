#include "services/scoring/worker_pool.h"

#include <algorithm>
#include <chrono>

#include <spdlog/spdlog.h>

#include "common/status/status_macros.h"
#include "common/time/clock.h"
#include "services/scoring/score_submission.h"

namespace gtbench {

void WorkerPool::Start(int threads) {
  if (threads <= 0) return;
  for (int i = 0; i < threads; ++i) threads_.emplace_back([this, i] { Run(i); });
  heartbeat_ = std::thread([this] { Heartbeat(); });
}

void WorkerPool::Wake() {
  {
    std::lock_guard lock(mu_);
    ++wakeups_;
  }
  cv_.notify_one();
}

void WorkerPool::Stop() {
  {
    std::lock_guard lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  for (auto& thread : threads_) {
    if (thread.joinable()) thread.join();
  }
  threads_.clear();
  if (heartbeat_.joinable()) heartbeat_.join();
}

void WorkerPool::Run(int slot) {
  uint64_t seen = 0;
  while (true) {
    {
      std::lock_guard lock(mu_);
      if (stopping_) return;
      seen = wakeups_;
    }
    if (RunOne(slot)) continue;
    // The timeout finds work queued by other replicas; Wake() is the local path.
    std::unique_lock lock(mu_);
    cv_.wait_for(lock, options_.poll_interval, [&] { return stopping_ || wakeups_ != seen; });
  }
}

// Renews every in-flight lease a few times per lease period. A renewal the
// store refuses means the lease was lost; the job's result will be dropped
// by the store's fencing, so nothing else is needed here.
void WorkerPool::Heartbeat() {
  const auto period = std::chrono::nanoseconds(std::max<int64_t>(options_.lease_ns / 3, 1'000'000));
  std::unique_lock lock(mu_);
  while (true) {
    if (cv_.wait_for(lock, period, [&] { return stopping_ && in_flight_.empty(); })) return;
    std::vector<std::pair<int, ClaimedJob>> jobs(in_flight_.begin(), in_flight_.end());
    lock.unlock();
    for (const auto& [slot, job] : jobs) {
      auto renewed = store_.RenewLease(job, NowNs(), options_.lease_ns);
      if (!renewed.ok() && !absl::IsAborted(renewed.status())) {
        spdlog::warn("renewing the lease of submissions/{}: {}", job.submission_id,
                     std::string(renewed.status().message()));
      }
    }
    lock.lock();
  }
}

int64_t WorkerPool::BackoffNs(int attempt) const {
  int64_t backoff = options_.initial_backoff_ns;
  for (int i = 1; i < attempt && backoff < options_.max_backoff_ns; ++i) backoff *= 2;
  return std::min(backoff, options_.max_backoff_ns);
}

bool WorkerPool::RunOne(int slot) {
  auto job = store_.ClaimNextQueued(NowNs(), options_.lease_ns);
  if (!job.ok()) {
    spdlog::warn("claiming a scoring job: {}", std::string(job.status().message()));
    return false;
  }
  if (!job->has_value()) return false;
  const ClaimedJob claimed = **job;
  {
    std::lock_guard lock(mu_);
    in_flight_[slot] = claimed;
  }
  feed_.Notify();
  if (options_.hold.count() > 0) std::this_thread::sleep_for(options_.hold);
  absl::Status status = [&]() -> absl::Status {
    GTB_ASSIGN_OR_RETURN(Submission submission, store_.GetSubmission(claimed.submission_id));
    GTB_ASSIGN_OR_RETURN(Benchmark benchmark, store_.GetBenchmark(submission.benchmark_id));
    GTB_ASSIGN_OR_RETURN(auto scores, ScoreSubmission(store_, benchmark, submission, options_.intervals));
    return store_.FinishSubmission(claimed, scores, NowNs());
  }();
  if (!status.ok()) {
    // Only the submission's own data failing to score is shown to its
    // submitter; anything else is ours, and the job comes back after backoff.
    // Best effort: if even this write fails, the lease runs out and another
    // claim retries the job.
    if (IsSubmissionFault(status)) {
      (void)store_.FailSubmission(claimed, std::string(status.message()), NowNs());
    } else {
      spdlog::warn("submissions/{} attempt {}: {} (retrying)", claimed.submission_id,
                   claimed.attempt, std::string(status.message()));
      (void)store_.RetrySubmission(claimed, std::string(status.message()), NowNs(),
                                   BackoffNs(claimed.attempt));
    }
  }
  {
    std::lock_guard lock(mu_);
    in_flight_.erase(slot);
  }
  cv_.notify_all();  // a stopping heartbeat waits for the last job
  feed_.Notify();
  return true;
}

}  // namespace gtbench
