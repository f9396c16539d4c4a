#include "common/operations/operation_runner.h"

#include <spdlog/spdlog.h>

#include "common/strings/str_cat.h"

namespace gtbench {

absl::Status OperationContext::Report(double progress, std::string_view stage) {
  const auto now = std::chrono::steady_clock::now();
  if (reported_ && now - last_ < min_interval_) return absl::OkStatus();
  reported_ = true;
  last_ = now;
  auto answer = store_.Report(lease_, progress, stage, lease_ns_);
  if (!answer.ok()) {
    lease_lost_ = answer.status().code() == absl::StatusCode::kAborted;
    return answer.status();
  }
  if (answer->cancel_requested) return absl::CancelledError("cancelled by request");
  return absl::OkStatus();
}

void OperationRunner::Register(std::string kind, OperationHandler handler) {
  kinds_.push_back(kind);
  handlers_[std::move(kind)] = std::move(handler);
}

void OperationRunner::Start() {
  if (kinds_.empty()) return;
  for (int i = 0; i < options_.threads; ++i) threads_.emplace_back([this] { Loop(); });
}

void OperationRunner::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (std::thread& thread : threads_) thread.join();
  threads_.clear();
}

void OperationRunner::Notify() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    ++notified_;
  }
  wake_.notify_all();
}

void OperationRunner::Loop() {
  int64_t seen = 0;
  while (true) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (stopping_) return;
      seen = notified_;
    }
    auto claimed = store_.Claim(kinds_, options_.lease_ns);
    if (!claimed.ok()) {
      spdlog::warn("operations: claim failed: {}", std::string(claimed.status().message()));
    } else if (claimed->has_value()) {
      RunOne(std::move((*claimed)->first), (*claimed)->second);
      continue;
    }
    std::unique_lock<std::mutex> lock(mu_);
    wake_.wait_for(lock, options_.poll_interval,
                   [&] { return stopping_ || notified_ != seen; });
  }
}

bool OperationRunner::Hold() {
  std::unique_lock<std::mutex> lock(mu_);
  return !wake_.wait_for(lock, options_.hold, [&] { return stopping_; });
}

void OperationRunner::RunOne(Operation op, OperationLease lease) {
  OperationContext context(store_, lease, options_.lease_ns, options_.min_report_interval);
  absl::StatusOr<std::string> outcome = absl::CancelledError("cancelled before it started");
  if (!op.cancel_requested) {
    if (absl::Status started = context.Report(0, "started"); !started.ok()) {
      outcome = started;
    } else if (!Hold()) {
      return;  // stopping: the operation stays running until its lease runs out
    } else {
      outcome = handlers_.at(op.kind)(op, context);
    }
  }
  if (context.lease_lost()) {
    // The lease is gone: whoever holds it now records the outcome.
    spdlog::warn("operations/{}: {}", op.id, std::string(outcome.status().message()));
    return;
  }
  if (absl::Status finished = store_.Finish(lease, outcome); !finished.ok()) {
    spdlog::warn("operations/{}: {}", op.id, std::string(finished.message()));
  } else {
    spdlog::info("operations/{} ({}) {}", op.id, op.kind,
                 outcome.ok() ? std::string("succeeded") : std::string(outcome.status().message()));
  }
}

}  // namespace gtbench
