// Operations on the sql:: seam, one row each: the row is the whole truth
// (state, progress, lease, outcome), so creating, claiming, reporting and
// finishing are each one statement and a killed server leaves nothing half
// done. A running operation carries a lease (a token that grows at every
// claim, and an expiry its worker pushes forward with every progress
// report); a lease that runs out returns the operation to whoever claims
// next, up to max_attempts runs.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "common/operations/operation.h"
#include "common/storage/sql/pool.h"

namespace gtbench {

struct OperationStoreOptions {
  std::function<int64_t()> now_ns;  // the system clock when empty
  int max_attempts = 3;             // runs at most; a lease lost on the last fails it
};

// What a worker holds while it runs an operation.
struct OperationLease {
  int64_t operation_id = 0;
  int64_t token = 0;
  int attempt = 0;
};

// What a progress report learns back.
struct ProgressAnswer {
  bool cancel_requested = false;
};

class OperationStore {
 public:
  // Applies the migrations (component "operations"). Precondition: `pool`
  // outlives the store.
  static absl::StatusOr<OperationStore> Open(sql::ConnectionPool& pool,
                                             OperationStoreOptions options = {});

  // A queued operation. A non-empty `request_id` makes the call idempotent
  // per creator: the same id again returns the first operation (whatever its
  // state), and ALREADY_EXISTS when its request differs.
  absl::StatusOr<Operation> Create(std::string_view kind, std::string_view creator,
                                   std::string_view request, std::string_view request_id = {});
  // The operation a repeated Create would return: nullopt when `request_id`
  // is empty or new; ALREADY_EXISTS when it was used with another request.
  // Services ask first, so a repeat is answered even when the request would
  // no longer pass their checks (its outputs now exist).
  absl::StatusOr<std::optional<Operation>> FindRepeat(std::string_view kind,
                                                      std::string_view creator,
                                                      std::string_view request,
                                                      std::string_view request_id);
  absl::StatusOr<Operation> Get(int64_t id);
  // Newest first, ids below `before_id` (0: from the newest); `creator` and
  // `kind` filter when not empty.
  absl::StatusOr<std::vector<Operation>> List(std::string_view creator, std::string_view kind,
                                              int64_t before_id, int limit);

  // A queued operation is cancelled at once; a running one is flagged (its
  // worker stops at the next report); a done one is left alone.
  absl::StatusOr<Operation> RequestCancel(int64_t id);

  // The oldest queued operation of one of `kinds` (or a running one whose
  // lease ran out), leased until now + lease_ns; nullopt when none waits. One
  // whose lease ran out on its last attempt is failed instead.
  absl::StatusOr<std::optional<std::pair<Operation, OperationLease>>> Claim(
      std::span<const std::string> kinds, int64_t lease_ns);

  // Running operations back to the queue at once: for the only server on an
  // embedded database, starting after a crash (nobody else can be running
  // them). Returns how many.
  absl::StatusOr<int> RequeueRunning();

  // Records progress (clamped to [0, 1]) and stage, pushes the lease to
  // now + lease_ns. ABORTED when the lease is no longer held.
  absl::StatusOr<ProgressAnswer> Report(const OperationLease& lease, double progress,
                                        std::string_view stage, int64_t lease_ns);

  // Ends it: succeeded with `response`, or failed / cancelled with `error`
  // (CANCELLED codes end as cancelled). ABORTED when the lease is no longer held.
  absl::Status Finish(const OperationLease& lease, const absl::StatusOr<std::string>& outcome);

 private:
  OperationStore(sql::ConnectionPool& pool, OperationStoreOptions options)
      : pool_(&pool), options_(std::move(options)) {}
  int64_t Now() const { return options_.now_ns(); }

  sql::ConnectionPool* pool_;
  OperationStoreOptions options_;
};

}  // namespace gtbench
