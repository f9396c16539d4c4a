// Worker threads that claim operations of the kinds they have handlers for,
// run them, and record the outcome. A handler reports progress through its
// OperationContext; every report renews the lease and learns of a cancel,
// which the handler sees as a CANCELLED status from Report and returns. A
// server killed mid-run leaves the lease to run out; the next claim re-runs
// the operation from its request, so handlers must be safe to repeat
// (publish idempotently).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "common/operations/operation_store.h"

namespace gtbench {

class OperationContext {
 public:
  OperationContext(OperationStore& store, OperationLease lease, int64_t lease_ns,
                   std::chrono::milliseconds min_interval)
      : store_(store), lease_(lease), lease_ns_(lease_ns), min_interval_(min_interval) {}

  // CANCELLED when a cancel was asked for; ABORTED when the lease was lost
  // (another worker has the operation now). Reports closer together than
  // the minimum interval are skipped, except the first.
  absl::Status Report(double progress, std::string_view stage);
  int attempt() const { return lease_.attempt; }
  // Set once a report found the lease gone: the outcome is no longer ours.
  bool lease_lost() const { return lease_lost_; }

 private:
  OperationStore& store_;
  const OperationLease lease_;
  const int64_t lease_ns_;
  const std::chrono::milliseconds min_interval_;
  std::chrono::steady_clock::time_point last_{};
  bool reported_ = false;
  bool lease_lost_ = false;
};

// Takes the operation's request (serialized Any) and returns its response.
using OperationHandler =
    std::function<absl::StatusOr<std::string>(const Operation&, OperationContext&)>;

struct OperationRunnerOptions {
  int threads = 1;
  int64_t lease_ns = 30'000'000'000;
  // Idle workers look for operations queued by other replicas this often;
  // Notify wakes them at once for this process's own.
  std::chrono::milliseconds poll_interval{1000};
  std::chrono::milliseconds min_report_interval{200};
  // Testing only: hold each claimed operation this long before running it
  // (so a test can kill the server while one is running).
  std::chrono::milliseconds hold{0};
};

class OperationRunner {
 public:
  OperationRunner(OperationStore& store, OperationRunnerOptions options = {})
      : store_(store), options_(options) {}
  ~OperationRunner() { Stop(); }
  OperationRunner(const OperationRunner&) = delete;
  OperationRunner& operator=(const OperationRunner&) = delete;

  // Before Start.
  void Register(std::string kind, OperationHandler handler);
  void Start();
  // Waits for running handlers to return (they see no cancel: a stopping
  // server's operations stay running and are re-run after their lease).
  void Stop();
  // Something was queued here.
  void Notify();

 private:
  void Loop();
  void RunOne(Operation op, OperationLease lease);
  // Waits options_.hold; false when Stop came first.
  bool Hold();

  OperationStore& store_;
  const OperationRunnerOptions options_;
  std::map<std::string, OperationHandler> handlers_;
  std::vector<std::string> kinds_;
  std::vector<std::thread> threads_;
  std::mutex mu_;
  std::condition_variable wake_;
  bool stopping_ = false;
  int64_t notified_ = 0;
};

}  // namespace gtbench
