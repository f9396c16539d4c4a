// The scoring service's persistent state: metadata (benchmarks, sequences,
// submissions, scores; principals belong to the auth component) in SQLite or
// PostgreSQL behind the sql:: seam, plus the content-addressed blob folder for packed trajectories
// and error series. Every multi-row change is one transaction; blobs are
// written before the rows that name them, so a failed request leaves at most
// an unreferenced, complete blob behind. Scoring jobs are the submissions
// rows themselves, claimed with a lease (see ClaimNextQueued).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <chrono>
#include <shared_mutex>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "common/storage/blob_store.h"
#include "common/storage/sql/pool.h"
#include "common/trajectory/trajectory.h"
#include "services/scoring/model.h"

namespace gtbench {

// A submission leased to one worker. `generation` is the fencing token: it
// grows at every claim and requeue, and every later write by the worker names
// it, so a result from a worker whose lease was lost (and re-claimed) is
// dropped.
struct ClaimedJob {
  int64_t submission_id = 0;
  int64_t generation = 0;
  int64_t lease_expires_ns = 0;
  int attempt = 0;  // 1 for the first claim
};

inline constexpr int64_t kDefaultLeaseNs = int64_t{60} * 1'000'000'000;

struct ScoringStoreOptions {
  // `sqlite:PATH` or a libpq `postgresql://` URI (sql::OpenDatabase).
  std::string database_url;
  std::filesystem::path blob_dir;
  // True when this process is the only one using the database and blob
  // folder (embedded SQLite under the DirLock): temp files of blob writes are
  // then swept at once as leftovers of a crash. Replicas sharing a blob
  // folder sweep only old ones.
  bool exclusive = true;
  int pool_size = 4;
};

struct CreatedSubmission {
  int64_t id = 0;
  int remaining_quota = -1;  // -1: unlimited
  bool replayed = false;     // an earlier call with the same idempotency key made it
};

// Thread-safe: each call borrows a connection from the pool. Several
// processes may share one PostgreSQL database and blob folder.
class ScoringStore {
 public:
  // `data_dir/gtbench.sqlite` and `data_dir/blobs/`; created when absent.
  // Precondition: the caller holds the directory's DirLock (temp files of
  // blob writes are swept as leftovers of a crash).
  static absl::StatusOr<std::unique_ptr<ScoringStore>> Open(const std::filesystem::path& data_dir);
  // Any database URL and blob folder. A SQLite file made by a release
  // before schema_migrations (tables at PRAGMA user_version N) is adopted:
  // its versions 1..N are recorded as applied.
  static absl::StatusOr<std::unique_ptr<ScoringStore>> Open(const ScoringStoreOptions& options);
  absl::Status Close();

  sql::Dialect dialect() const { return pool_->dialect(); }
  // The database's pool, for the other components on it (AuthStore).
  sql::ConnectionPool& pool() { return *pool_; }

  absl::Status CreateBenchmark(const Benchmark& benchmark);
  absl::StatusOr<Benchmark> GetBenchmark(std::string_view id);
  // Ordered by id, ids greater than `after_id`.
  absl::StatusOr<std::vector<Benchmark>> ListBenchmarks(std::string_view after_id, int limit);
  // Writes display_name, description, open and quota_per_24h.
  absl::Status UpdateBenchmark(const Benchmark& benchmark);

  absl::StatusOr<Sequence> CreateSequence(const Sequence& sequence, const Trajectory& gt);
  // With the GT's per-pose covariances (cov.dim == 0: none). INVALID_ARGUMENT
  // naming the pose when ValidatePoseCovariances refuses them; nothing is
  // stored then.
  absl::StatusOr<Sequence> CreateSequence(const Sequence& sequence, const Trajectory& gt,
                                          const PoseCovariances& cov);
  // New GT version; every scored submission of the benchmark is queued again
  // (failed ones stay failed: they had no score to lose, and re-queueing
  // them would turn banked failures into ranked rows past the quota).
  absl::StatusOr<Sequence> ReplaceGroundTruth(std::string_view benchmark_id,
                                              std::string_view sequence_id, const Trajectory& gt,
                                              int64_t now_ns);
  // The same with the new version's covariances (validated as above).
  absl::StatusOr<Sequence> ReplaceGroundTruth(std::string_view benchmark_id,
                                              std::string_view sequence_id, const Trajectory& gt,
                                              const PoseCovariances& cov, int64_t now_ns);
  absl::StatusOr<Sequence> GetSequence(std::string_view benchmark_id, std::string_view sequence_id);
  absl::StatusOr<std::vector<Sequence>> ListSequences(std::string_view benchmark_id,
                                                      std::string_view after_id, int limit);
  absl::StatusOr<Trajectory> LoadTrajectory(std::string_view sha256);
  // Sequence::gt_covariance_sha256's blob.
  absl::StatusOr<PoseCovariances> LoadPoseCovariances(std::string_view sha256);

  // Checks the benchmark is open and the quota (quota <= 0: unlimited) inside
  // the same transaction that inserts, so concurrent submits cannot overshoot.
  // `failed_quota` (<= 0: unlimited) bounds the submitter's failed
  // submissions in the same 24 h. A submission whose idempotency_key the
  // submitter used before is not made again: the earlier one's id comes back
  // with `replayed` set.
  absl::StatusOr<CreatedSubmission> CreateSubmission(
      const Submission& submission,
      const std::vector<std::pair<std::string, Trajectory>>& trajectories, int quota,
      int failed_quota, int64_t now_ns);
  // The admission checks of CreateSubmission alone, for refusing an upload
  // from its header before its bytes are read.
  absl::StatusOr<int> CheckAdmission(const Submission& submission, int quota, int failed_quota,
                                     int64_t now_ns);
  absl::StatusOr<std::optional<int64_t>> FindSubmissionByIdempotencyKey(int64_t submitter_id,
                                                                        std::string_view key);
  absl::StatusOr<Submission> GetSubmission(int64_t id);
  // All states when `state` is empty; ordered by id, ids greater than after_id.
  absl::StatusOr<std::vector<Submission>> ListSubmissions(
      std::string_view benchmark_id, std::optional<SubmissionState> state, int64_t after_id,
      int limit);

  // True while a submission that had been scored waits to be scored again
  // (after a GT replacement).
  absl::StatusOr<bool> HasPendingRescore(std::string_view benchmark_id);

  // The oldest due submission (queued and past its retry backoff, or running
  // with a lease that ran out), leased until now + lease_ns. PostgreSQL picks
  // it with FOR UPDATE SKIP LOCKED, so claimers never wait on each other.
  absl::StatusOr<std::optional<ClaimedJob>> ClaimNextQueued(int64_t now_ns,
                                                            int64_t lease_ns = kDefaultLeaseNs);
  // Extends the lease to now + lease_ns. ABORTED when the lease is lost (the
  // job was requeued or re-claimed, or finished).
  absl::StatusOr<ClaimedJob> RenewLease(const ClaimedJob& job, int64_t now_ns, int64_t lease_ns);
  // Ignored (returns OK) when the job was requeued since it was claimed.
  absl::Status FinishSubmission(const ClaimedJob& job, const std::vector<Score>& scores,
                                int64_t now_ns);
  // The submission's own fault: failed for good, `reason` shown to the user.
  absl::Status FailSubmission(const ClaimedJob& job, std::string_view reason, int64_t now_ns);
  // An infrastructure error (database, blob read): back to the queue, due
  // after `backoff_ns`; the error is kept for operators, not shown as a
  // failure reason. Ignored when the lease was lost.
  absl::Status RetrySubmission(const ClaimedJob& job, std::string_view error, int64_t now_ns,
                               int64_t backoff_ns);
  // The last retryable error of a submission ("" when none).
  absl::StatusOr<std::string> LastError(int64_t submission_id);
  // At start-up of the only server on a database: work left running by a
  // stopped server goes back to the queue. (Replicas rely on leases instead.)
  absl::StatusOr<int> RequeueRunning(int64_t now_ns);

  // Removes blobs no row names and older than `min_age`; returns how many.
  absl::StatusOr<int> CollectGarbage(std::chrono::seconds min_age);

  // Error series blobs (values + stamps).
  absl::StatusOr<std::string> PutSeries(const ErrorSeries& series);
  absl::StatusOr<ErrorSeries> LoadSeries(std::string_view sha256);

 private:
  ScoringStore(std::unique_ptr<sql::ConnectionPool> pool, BlobStore blobs)
      : pool_(std::move(pool)), blobs_(std::move(blobs)) {}

  absl::StatusOr<std::string> PutTrajectory(const Trajectory& trajectory);
  absl::StatusOr<std::string> PutPoseCovariances(const PoseCovariances& cov);
  // The helpers below run on the caller's connection (inside its transaction).
  absl::StatusOr<int> CheckAdmissionOn(sql::Connection& db, const Submission& submission,
                                       int quota, int failed_quota, int64_t now_ns);
  absl::StatusOr<std::optional<int64_t>> FindByKeyOn(sql::Connection& db, int64_t submitter_id,
                                                     std::string_view key);
  absl::Status CheckNewSequenceOn(sql::Connection& db, const Sequence& sequence);
  absl::StatusOr<std::vector<Submission>> QuerySubmissions(std::string_view where_sql,
                                                           const sql::Params& params);

  absl::Status DropTrajectoriesOn(sql::Connection& db, int64_t submission_id);
  absl::StatusOr<bool> IsBlobReferencedOn(sql::Connection& db, std::string_view sha256);
  // Removes each blob no row names any more (best effort).
  void RemoveUnreferenced(sql::Connection& db, const std::vector<std::string>& blobs);

  // Shared by every write of a blob until the row naming it is committed;
  // exclusive for garbage collection (in this process; replicas sharing a
  // blob folder collect only old blobs).
  std::shared_mutex blob_pin_;
  std::unique_ptr<sql::ConnectionPool> pool_;
  BlobStore blobs_;
};

}  // namespace gtbench
