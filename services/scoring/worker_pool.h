// Scores queued submissions off the request path. Jobs live in the store, so
// a restart resumes them, and every worker of every replica on one database
// shares them: a claim carries a lease that a heartbeat thread renews while
// the job runs; a worker that dies stops renewing, and once the lease runs out
// another worker claims the job. Each state change is announced on the
// ChangeFeed.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "services/scoring/change_feed.h"
#include "services/scoring/score_interval.h"
#include "services/scoring/scoring_store.h"

namespace gtbench {

struct WorkerOptions {
  int64_t lease_ns = kDefaultLeaseNs;
  // How often an idle worker looks for work without a Wake() (jobs queued by
  // another replica arrive this way, or through the feed).
  std::chrono::milliseconds poll_interval{2000};
  // An infrastructure error retries after initial * 2^(attempt - 1), capped.
  int64_t initial_backoff_ns = 1'000'000'000;
  int64_t max_backoff_ns = 60'000'000'000;
  // Testing only: how long a worker holds a claimed job before scoring it,
  // so a test can kill a worker mid-job.
  std::chrono::milliseconds hold{0};
  // GT draws for score intervals on sequences whose GT has covariances.
  ScoreIntervalOptions intervals;
};

class WorkerPool {
 public:
  WorkerPool(ScoringStore& store, ChangeFeed& feed, WorkerOptions options = {})
      : store_(store), feed_(feed), options_(options) {}
  ~WorkerPool() { Stop(); }

  void Start(int threads);
  // Wakes an idle worker: call after queueing work.
  void Wake();
  // Lets running jobs finish, then joins. Idempotent.
  void Stop();

 private:
  void Run(int slot);
  // True when a job was found (so the worker looks again at once).
  bool RunOne(int slot);
  void Heartbeat();
  int64_t BackoffNs(int attempt) const;

  ScoringStore& store_;
  ChangeFeed& feed_;
  const WorkerOptions options_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stopping_ = false;
  uint64_t wakeups_ = 0;
  std::map<int, ClaimedJob> in_flight_;  // by worker slot; renewed by Heartbeat
  std::vector<std::thread> threads_;
  std::thread heartbeat_;
};

}  // namespace gtbench
