// ScoringStore: the leased job queue on the submissions table. A claim sets
// state 'running', bumps `generation` (the fencing token) and sets the lease
// expiry; every later write by the worker is conditional on that generation,
// so a worker whose lease ran out and was re-claimed by another can no longer
// finish, fail, retry or renew the job.
#include "absl/status/status.h"
#include "common/status/status_macros.h"
#include "common/storage/sql/transaction.h"
#include "common/strings/str_cat.h"
#include "services/scoring/metric_json.h"
#include "services/scoring/scoring_store.h"

namespace gtbench {
namespace {

// Due: queued and past its backoff, or running with a lease that ran out.
constexpr std::string_view kDueCandidate =
    "SELECT id FROM submissions WHERE (state = 'queued' AND due_ns <= ?1) OR "
    "(state = 'running' AND lease_expires_ns < ?1) ORDER BY id LIMIT 1";

absl::Status LeaseLost(const ClaimedJob& job) {
  return absl::AbortedError(StrCat("submissions/", job.submission_id, ": the lease of claim ",
                                   job.generation, " is no longer held"));
}

}  // namespace

absl::StatusOr<std::optional<ClaimedJob>> ScoringStore::ClaimNextQueued(int64_t now_ns,
                                                                        int64_t lease_ns) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_->Acquire());
  // PostgreSQL: SKIP LOCKED lets concurrent claimers pass over a row another
  // is taking. SQLite: the single statement runs under the database's one
  // write lock, so two claims cannot pick the same row.
  const std::string candidate = db->dialect() == sql::Dialect::kPostgres
                                    ? StrCat(kDueCandidate, " FOR UPDATE SKIP LOCKED")
                                    : std::string(kDueCandidate);
  GTB_ASSIGN_OR_RETURN(
      sql::Result claimed,
      db->Execute(StrCat("UPDATE submissions SET state = 'running', generation = generation + 1, "
                         "lease_expires_ns = ?2, attempts = attempts + 1, update_time_ns = ?1 "
                         "WHERE id = (",
                         candidate, ") RETURNING id, generation, lease_expires_ns, attempts"),
                  sql::Params::Of(now_ns, now_ns + lease_ns)));
  if (claimed.empty()) return std::optional<ClaimedJob>();
  const sql::Row& row = claimed.rows[0];
  return std::optional<ClaimedJob>(
      ClaimedJob{row.Int64(0), row.Int64(1), row.Int64(2), static_cast<int>(row.Int64(3))});
}

absl::StatusOr<ClaimedJob> ScoringStore::RenewLease(const ClaimedJob& job, int64_t now_ns,
                                                    int64_t lease_ns) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_->Acquire());
  GTB_ASSIGN_OR_RETURN(sql::Result renewed,
                       db->Execute("UPDATE submissions SET lease_expires_ns = ?1 WHERE id = ?2 "
                                   "AND generation = ?3 AND state = 'running'",
                                   sql::Params::Of(now_ns + lease_ns, job.submission_id,
                                                   job.generation)));
  if (renewed.affected_rows == 0) return LeaseLost(job);
  ClaimedJob out = job;
  out.lease_expires_ns = now_ns + lease_ns;
  return out;
}

absl::Status ScoringStore::FinishSubmission(const ClaimedJob& job,
                                            const std::vector<Score>& scores, int64_t now_ns) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_->Acquire());
  GTB_ASSIGN_OR_RETURN(sql::Transaction tx, sql::Transaction::Begin(*db));
  GTB_ASSIGN_OR_RETURN(sql::Result finished,
                       db->Execute("UPDATE submissions SET state = 'succeeded', "
                                   "failure_reason = '', last_error = '', update_time_ns = ?1 "
                                   "WHERE id = ?2 AND generation = ?3 AND state = 'running'",
                                   sql::Params::Of(now_ns, job.submission_id, job.generation)));
  // Requeued or re-claimed meanwhile: this result is stale, drop it.
  if (finished.affected_rows == 0) return absl::OkStatus();
  // The series the new scores replace; removed below once nothing names them.
  GTB_ASSIGN_OR_RETURN(sql::Result old,
                       db->Execute("SELECT series_sha256 FROM scores WHERE submission_id = ?1 "
                                   "AND series_sha256 != ''",
                                   sql::Params::Of(job.submission_id)));
  std::vector<std::string> replaced;
  for (const sql::Row& row : old.rows) replaced.push_back(row.Text(0));
  GTB_RETURN_IF_ERROR(db->Execute("DELETE FROM scores WHERE submission_id = ?1",
                                  sql::Params::Of(job.submission_id))
                          .status());
  for (const Score& s : scores) {
    GTB_RETURN_IF_ERROR(
        db->Execute("INSERT INTO scores (submission_id, sequence_id, metric, gt_version, "
                    "matched_poses, error_count, value, rmse, mean, median, std, min, max, sse, "
                    "kitti_translation_percent, kitti_rotation_deg_per_100m, alignment_json, "
                    "series_sha256, value_low, value_high) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, "
                    "?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20)",
                    sql::Params::Of(job.submission_id, s.sequence_id, s.metric, s.gt_version,
                                    s.matched_poses, s.error_count, s.value, s.stats.rmse,
                                    s.stats.mean, s.stats.median, s.stats.std, s.stats.min,
                                    s.stats.max, s.stats.sse, s.kitti_translation_percent,
                                    s.kitti_rotation_deg_per_100m, AlignmentToJson(s.alignment),
                                    s.series_sha256,
                                    s.interval ? std::optional<double>(s.interval->low)
                                               : std::nullopt,
                                    s.interval ? std::optional<double>(s.interval->high)
                                               : std::nullopt))
            .status());
  }
  GTB_RETURN_IF_ERROR(tx.Commit());
  RemoveUnreferenced(*db, replaced);
  return absl::OkStatus();
}

absl::Status ScoringStore::FailSubmission(const ClaimedJob& job, std::string_view reason,
                                          int64_t now_ns) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_->Acquire());
  GTB_ASSIGN_OR_RETURN(sql::Result failed,
                       db->Execute("UPDATE submissions SET state = 'failed', failure_reason = ?1, "
                                   "update_time_ns = ?2 WHERE id = ?3 AND generation = ?4 AND "
                                   "state = 'running'",
                                   sql::Params::Of(reason, now_ns, job.submission_id,
                                                   job.generation)));
  if (failed.affected_rows == 0) return absl::OkStatus();
  return DropTrajectoriesOn(*db, job.submission_id);
}

absl::Status ScoringStore::RetrySubmission(const ClaimedJob& job, std::string_view error,
                                           int64_t now_ns, int64_t backoff_ns) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_->Acquire());
  return db
      ->Execute("UPDATE submissions SET state = 'queued', due_ns = ?1, last_error = ?2, "
                "update_time_ns = ?3 WHERE id = ?4 AND generation = ?5 AND state = 'running'",
                sql::Params::Of(now_ns + backoff_ns, error, now_ns, job.submission_id,
                                job.generation))
      .status();
}

absl::StatusOr<std::string> ScoringStore::LastError(int64_t submission_id) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_->Acquire());
  GTB_ASSIGN_OR_RETURN(sql::Result found,
                       db->Execute("SELECT last_error FROM submissions WHERE id = ?1",
                                   sql::Params::Of(submission_id)));
  if (found.empty()) return absl::NotFoundError(StrCat("submissions/", submission_id, " not found"));
  return found.rows[0].Text(0);
}

absl::StatusOr<int> ScoringStore::RequeueRunning(int64_t now_ns) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_->Acquire());
  GTB_ASSIGN_OR_RETURN(sql::Result requeued,
                       db->Execute("UPDATE submissions SET state = 'queued', "
                                   "generation = generation + 1, due_ns = 0, update_time_ns = ?1 "
                                   "WHERE state = 'running'",
                                   sql::Params::Of(now_ns)));
  return static_cast<int>(requeued.affected_rows);
}

}  // namespace gtbench
