// ScoringStore: submissions, admission (quotas, idempotency), queries,
// blob references and garbage collection.
#include <cstring>

#include <nlohmann/json.hpp>

#include "absl/status/status.h"
#include "common/status/status_macros.h"
#include "common/storage/sql/transaction.h"
#include "common/strings/str_cat.h"
#include "services/scoring/metric_json.h"
#include "services/scoring/scoring_store.h"

namespace gtbench {
namespace {

constexpr int64_t kDayNs = int64_t{24} * 3600 * 1'000'000'000;

constexpr std::string_view kSubmissionSelect =
    "SELECT s.id, s.benchmark_id, s.submitter_id, p.name, s.method_name, s.description, "
    "s.paper_url, s.code_url, s.metadata_json, s.baseline, s.state, s.failure_reason, "
    "s.create_time_ns, s.update_time_ns FROM submissions s JOIN principals p "
    "ON p.id = s.submitter_id ";

Submission ReadSubmission(const sql::Row& s) {
  Submission m;
  m.id = s.Int64(0);
  m.benchmark_id = s.Text(1);
  m.submitter_id = s.Int64(2);
  m.submitter_name = s.Text(3);
  m.method_name = s.Text(4);
  m.description = s.Text(5);
  m.paper_url = s.Text(6);
  m.code_url = s.Text(7);
  const auto metadata = nlohmann::json::parse(s.Text(8), nullptr, false);
  if (metadata.is_object()) {
    for (const auto& [key, value] : metadata.items()) {
      if (value.is_string()) m.metadata[key] = value.get<std::string>();
    }
  }
  m.baseline = s.Int64(9) != 0;
  // The column's CHECK admits only the vocabulary's names.
  m.state = kSubmissionStates.Parse(s.Text(10)).value_or(SubmissionState::kQueued);
  m.failure_reason = s.Text(11);
  m.create_time_ns = s.Int64(12);
  m.update_time_ns = s.Int64(13);
  return m;
}

// Error series blob: "GTBS", u64 n errors, u64 m stamps, n doubles, m int64.
std::string PackSeries(const ErrorSeries& series) {
  std::string out = "GTBS";
  const uint64_t n = series.errors.size(), m = series.stamps_ns.size();
  out.append(reinterpret_cast<const char*>(&n), 8);
  out.append(reinterpret_cast<const char*>(&m), 8);
  out.append(reinterpret_cast<const char*>(series.errors.data()), n * 8);
  out.append(reinterpret_cast<const char*>(series.stamps_ns.data()), m * 8);
  return out;
}

absl::StatusOr<ErrorSeries> UnpackSeries(std::string_view bytes) {
  uint64_t n = 0, m = 0;
  if (bytes.size() < 20 || bytes.substr(0, 4) != "GTBS") return absl::DataLossError("bad series");
  std::memcpy(&n, bytes.data() + 4, 8);
  std::memcpy(&m, bytes.data() + 12, 8);
  if (n > bytes.size() / 8 || m > bytes.size() / 8 || bytes.size() != 20 + 8 * (n + m)) {
    return absl::DataLossError("series size does not match its counts");
  }
  ErrorSeries series;
  series.errors.resize(n);
  series.stamps_ns.resize(m);
  std::memcpy(series.errors.data(), bytes.data() + 20, 8 * n);
  std::memcpy(series.stamps_ns.data(), bytes.data() + 20 + 8 * n, 8 * m);
  series.stats = ComputeErrorStats(series.errors);
  return series;
}
}  // namespace

// Open benchmark and quota; returns the quota left after one more
// submission (-1: unlimited).
absl::StatusOr<int> ScoringStore::CheckAdmissionOn(sql::Connection& db,
                                                   const Submission& submission, int quota,
                                                   int failed_quota, int64_t now_ns) {
  GTB_ASSIGN_OR_RETURN(sql::Result open,
                       db.Execute("SELECT open FROM benchmarks WHERE id = ?1",
                                  sql::Params::Of(submission.benchmark_id)));
  if (open.empty()) {
    return absl::NotFoundError(StrCat("benchmarks/", submission.benchmark_id, " not found"));
  }
  if (open.rows[0].Int64(0) == 0) {
    return absl::FailedPreconditionError(
        StrCat("benchmarks/", submission.benchmark_id, " is closed for submissions"));
  }
  if (failed_quota > 0) {
    GTB_ASSIGN_OR_RETURN(sql::Result failed,
                         db.Execute("SELECT COUNT(*) FROM submissions WHERE benchmark_id = ?1 "
                                    "AND submitter_id = ?2 AND create_time_ns > ?3 AND "
                                    "state = 'failed'",
                                    sql::Params::Of(submission.benchmark_id,
                                                    submission.submitter_id, now_ns - kDayNs)));
    if (failed.rows.at(0).Int64(0) >= failed_quota) {
      return absl::ResourceExhaustedError(
          StrCat("the limit of ", failed_quota, " failed submissions per 24 h on benchmarks/",
                 submission.benchmark_id, " is reached: check estimates offline with "
                 "`gtbench score` before submitting again"));
    }
  }
  if (quota <= 0) return -1;
  GTB_ASSIGN_OR_RETURN(sql::Result count,
                       db.Execute("SELECT COUNT(*) FROM submissions WHERE benchmark_id = ?1 AND "
                                  "submitter_id = ?2 AND create_time_ns > ?3 AND "
                                  "state != 'failed'",
                                  sql::Params::Of(submission.benchmark_id,
                                                  submission.submitter_id, now_ns - kDayNs)));
  const int64_t used = count.rows.at(0).Int64(0);
  if (used >= quota) {
    return absl::ResourceExhaustedError(StrCat("quota of ", quota,
                                               " submissions per 24 h on benchmarks/",
                                               submission.benchmark_id, " is used up"));
  }
  return quota - static_cast<int>(used) - 1;
}

absl::StatusOr<int> ScoringStore::CheckAdmission(const Submission& submission, int quota,
                                                int failed_quota, int64_t now_ns) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_->Acquire());
  return CheckAdmissionOn(*db, submission, quota, failed_quota, now_ns);
}

absl::StatusOr<std::optional<int64_t>> ScoringStore::FindByKeyOn(sql::Connection& db,
                                                                 int64_t submitter_id,
                                                                 std::string_view key) {
  if (key.empty()) return std::optional<int64_t>();
  GTB_ASSIGN_OR_RETURN(sql::Result found,
                       db.Execute("SELECT id FROM submissions WHERE submitter_id = ?1 AND "
                                  "idempotency_key = ?2",
                                  sql::Params::Of(submitter_id, key)));
  if (found.empty()) return std::optional<int64_t>();
  return std::optional<int64_t>(found.rows[0].Int64(0));
}

absl::StatusOr<std::optional<int64_t>> ScoringStore::FindSubmissionByIdempotencyKey(
    int64_t submitter_id, std::string_view key) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_->Acquire());
  return FindByKeyOn(*db, submitter_id, key);
}

absl::StatusOr<CreatedSubmission> ScoringStore::CreateSubmission(
    const Submission& submission,
    const std::vector<std::pair<std::string, Trajectory>>& trajectories, int quota,
    int failed_quota, int64_t now_ns) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_->Acquire());
  // Refuse before writing any blob; the transaction below checks again, so
  // only a lost race can leave an (unreferenced, complete) blob behind.
  {
    GTB_ASSIGN_OR_RETURN(auto earlier,
                         FindByKeyOn(*db, submission.submitter_id, submission.idempotency_key));
    if (earlier) return CreatedSubmission{*earlier, -1, true};
    GTB_RETURN_IF_ERROR(
        CheckAdmissionOn(*db, submission, quota, failed_quota, now_ns).status());
  }
  std::shared_lock pin(blob_pin_);
  std::vector<SubmittedTrajectory> stored;
  for (const auto& [sequence_id, trajectory] : trajectories) {
    GTB_ASSIGN_OR_RETURN(std::string sha, PutTrajectory(trajectory));
    stored.push_back({sequence_id, sha, static_cast<int64_t>(trajectory.size())});
  }
  GTB_ASSIGN_OR_RETURN(sql::Transaction tx, sql::Transaction::Begin(*db));
  if (db->dialect() == sql::Dialect::kPostgres) {
    // Serialises one submitter's submits across replicas, so the count and
    // the insert below cannot interleave with another's (READ COMMITTED
    // alone would let two both see the last free slot). SQLite's BEGIN
    // IMMEDIATE already serialises every writer.
    GTB_RETURN_IF_ERROR(db->Execute("SELECT id FROM principals WHERE id = ?1 FOR UPDATE",
                                    sql::Params::Of(submission.submitter_id))
                            .status());
  }
  GTB_ASSIGN_OR_RETURN(auto earlier,
                       FindByKeyOn(*db, submission.submitter_id, submission.idempotency_key));
  if (earlier) return CreatedSubmission{*earlier, -1, true};  // a retry won the race
  GTB_ASSIGN_OR_RETURN(const int remaining,
                       CheckAdmissionOn(*db, submission, quota, failed_quota, now_ns));
  nlohmann::json metadata = nlohmann::json::object();
  for (const auto& [key, value] : submission.metadata) metadata[key] = value;
  std::optional<std::string> key;
  if (!submission.idempotency_key.empty()) key = submission.idempotency_key;
  GTB_ASSIGN_OR_RETURN(
      sql::Result inserted,
      db->Execute("INSERT INTO submissions (benchmark_id, submitter_id, method_name, "
                  "description, paper_url, code_url, metadata_json, baseline, state, "
                  "create_time_ns, update_time_ns, idempotency_key) "
                  "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, 'queued', ?9, ?9, ?10) RETURNING id",
                  sql::Params::Of(submission.benchmark_id, submission.submitter_id,
                                  submission.method_name, submission.description,
                                  submission.paper_url, submission.code_url, metadata.dump(),
                                  submission.baseline, now_ns, key)));
  if (inserted.empty()) return absl::InternalError("INSERT INTO submissions returned no id");
  const int64_t id = inserted.rows[0].Int64(0);
  for (const auto& t : stored) {
    GTB_RETURN_IF_ERROR(db->Execute("INSERT INTO submission_trajectories (submission_id, "
                                    "sequence_id, trajectory_sha256, poses) "
                                    "VALUES (?1, ?2, ?3, ?4)",
                                    sql::Params::Of(id, t.sequence_id, t.sha256, t.poses))
                            .status());
  }
  GTB_RETURN_IF_ERROR(tx.Commit());
  return CreatedSubmission{id, remaining};
}

absl::StatusOr<Submission> ScoringStore::GetSubmission(int64_t id) {
  GTB_ASSIGN_OR_RETURN(auto found, QuerySubmissions("WHERE s.id = ?1", sql::Params::Of(id)));
  if (found.empty()) return absl::NotFoundError(StrCat("submissions/", id, " not found"));
  return std::move(found.front());
}

absl::StatusOr<std::vector<Submission>> ScoringStore::ListSubmissions(
    std::string_view benchmark_id, std::optional<SubmissionState> state, int64_t after_id,
    int limit) {
  if (state) {
    return QuerySubmissions("WHERE s.benchmark_id = ?1 AND s.state = ?2 AND s.id > ?3 "
                            "ORDER BY s.id LIMIT ?4",
                            sql::Params::Of(benchmark_id, kSubmissionStates.Name(*state), after_id,
                                            limit));
  }
  return QuerySubmissions("WHERE s.benchmark_id = ?1 AND s.id > ?2 ORDER BY s.id LIMIT ?3",
                          sql::Params::Of(benchmark_id, after_id, limit));
}

// Scores and trajectories are attached.
absl::StatusOr<std::vector<Submission>> ScoringStore::QuerySubmissions(
    std::string_view where_sql, const sql::Params& params) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_->Acquire());
  GTB_ASSIGN_OR_RETURN(sql::Result found, db->Execute(StrCat(kSubmissionSelect, where_sql), params));
  std::vector<Submission> out;
  for (const sql::Row& row : found.rows) out.push_back(ReadSubmission(row));
  for (Submission& m : out) {
    GTB_ASSIGN_OR_RETURN(sql::Result trajectories,
                         db->Execute("SELECT sequence_id, trajectory_sha256, poses FROM "
                                     "submission_trajectories WHERE submission_id = ?1 "
                                     "ORDER BY sequence_id",
                                     sql::Params::Of(m.id)));
    for (const sql::Row& t : trajectories.rows) {
      m.trajectories.push_back({t.Text(0), t.Text(1), t.Int64(2)});
    }
    GTB_ASSIGN_OR_RETURN(
        sql::Result scores,
        db->Execute("SELECT sequence_id, metric, gt_version, matched_poses, error_count, value, "
                    "rmse, mean, median, std, min, max, sse, kitti_translation_percent, "
                    "kitti_rotation_deg_per_100m, alignment_json, series_sha256, value_low, "
                    "value_high FROM scores "
                    "WHERE submission_id = ?1 ORDER BY sequence_id, metric",
                    sql::Params::Of(m.id)));
    for (const sql::Row& r : scores.rows) {
      Score s;
      s.sequence_id = r.Text(0);
      s.metric = r.Text(1);
      s.gt_version = r.Int64(2);
      s.matched_poses = r.Int64(3);
      s.error_count = r.Int64(4);
      s.value = r.Double(5);
      s.stats = {r.Double(6), r.Double(7),  r.Double(8), r.Double(9),
                 r.Double(10), r.Double(11), r.Double(12)};
      s.kitti_translation_percent = r.Double(13);
      s.kitti_rotation_deg_per_100m = r.Double(14);
      GTB_ASSIGN_OR_RETURN(s.alignment, AlignmentFromJson(r.Text(15)));
      s.series_sha256 = r.Text(16);
      if (!r.IsNull(17) && !r.IsNull(18)) s.interval = ScoreInterval{r.Double(17), r.Double(18)};
      m.scores.push_back(std::move(s));
    }
  }
  return out;
}

absl::StatusOr<bool> ScoringStore::HasPendingRescore(std::string_view benchmark_id) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_->Acquire());
  GTB_ASSIGN_OR_RETURN(
      sql::Result found,
      db->Execute("SELECT 1 FROM submissions s WHERE s.benchmark_id = ?1 AND "
                  "s.state IN ('queued', 'running') AND EXISTS (SELECT 1 FROM scores c "
                  "WHERE c.submission_id = s.id) LIMIT 1",
                  sql::Params::Of(benchmark_id)));
  return !found.empty();
}

// A failed submission is never scored again, so its trajectories go (the
// rows keep the sequence ids; a blob another row still names stays).
absl::Status ScoringStore::DropTrajectoriesOn(sql::Connection& db, int64_t submission_id) {
  GTB_ASSIGN_OR_RETURN(sql::Result found,
                       db.Execute("SELECT trajectory_sha256 FROM submission_trajectories "
                                  "WHERE submission_id = ?1 AND trajectory_sha256 != ''",
                                  sql::Params::Of(submission_id)));
  std::vector<std::string> blobs;
  for (const sql::Row& row : found.rows) blobs.push_back(row.Text(0));
  GTB_RETURN_IF_ERROR(db.Execute("UPDATE submission_trajectories SET trajectory_sha256 = '' "
                                 "WHERE submission_id = ?1",
                                 sql::Params::Of(submission_id))
                          .status());
  RemoveUnreferenced(db, blobs);
  return absl::OkStatus();
}

void ScoringStore::RemoveUnreferenced(sql::Connection& db, const std::vector<std::string>& blobs) {
  for (const std::string& sha : blobs) {
    auto used = IsBlobReferencedOn(db, sha);
    if (used.ok() && !*used) (void)blobs_.Remove(sha);  // best effort: GC finds what is left
  }
}

absl::StatusOr<bool> ScoringStore::IsBlobReferencedOn(sql::Connection& db,
                                                      std::string_view sha256) {
  GTB_ASSIGN_OR_RETURN(
      sql::Result found,
      db.Execute("SELECT 1 WHERE EXISTS (SELECT 1 FROM submission_trajectories WHERE "
                 "trajectory_sha256 = ?1) OR EXISTS (SELECT 1 FROM ground_truths WHERE "
                 "trajectory_sha256 = ?1 OR covariance_sha256 = ?1) OR EXISTS (SELECT 1 FROM "
                 "scores WHERE series_sha256 = ?1)",
                 sql::Params::Of(sha256)));
  return !found.empty();
}

absl::StatusOr<int> ScoringStore::CollectGarbage(std::chrono::seconds min_age) {
  // Exclusive against every Put-then-commit, so a blob written for a row not
  // yet committed is never taken for garbage.
  std::unique_lock pin(blob_pin_);
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_->Acquire());
  GTB_ASSIGN_OR_RETURN(std::vector<std::string> names, blobs_.List());
  int removed = 0;
  for (const std::string& name : names) {
    GTB_ASSIGN_OR_RETURN(bool used, IsBlobReferencedOn(*db, name));
    if (used || !blobs_.IsOlderThan(name, min_age)) continue;
    if (blobs_.Remove(name).ok()) ++removed;
  }
  return removed;
}

absl::StatusOr<std::string> ScoringStore::PutSeries(const ErrorSeries& series) {
  return blobs_.Put(PackSeries(series));
}

absl::StatusOr<ErrorSeries> ScoringStore::LoadSeries(std::string_view sha256) {
  GTB_ASSIGN_OR_RETURN(std::string bytes, blobs_.Get(sha256));
  return UnpackSeries(bytes);
}
}  // namespace gtbench
