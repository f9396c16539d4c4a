// ScoringStore: opening and migrating, principals, benchmarks, sequences and
// trajectory blobs (submissions: scoring_store_submissions.cc; the leased
// job queue: scoring_store_jobs.cc).
#include "services/scoring/scoring_store.h"

#include "absl/status/status.h"
#include "common/storage/sql/migrations.h"
#include "common/storage/sql/transaction.h"
#include "common/strings/str_cat.h"
#include "common/strings/text_safety.h"
#include "common/status/status_macros.h"
#include "common/trajectory/packed.h"
#include "services/scoring/metric_json.h"
#include "common/trajectory/pose_covariances.h"
#include "services/scoring/schema.h"

namespace gtbench {
namespace {

constexpr std::string_view kBenchmarkColumns =
    "id, display_name, description, metrics_json, primary_metric, row_policy, open, "
    "quota_per_24h, create_time_ns, min_hidden_pose_share, min_hidden_duration_share, "
    "failed_quota_per_24h";

absl::StatusOr<Benchmark> ReadBenchmark(const sql::Row& s) {
  Benchmark b;
  b.id = s.Text(0);
  b.display_name = s.Text(1);
  b.description = s.Text(2);
  GTB_ASSIGN_OR_RETURN(b.metrics, MetricDefinitionsFromJson(s.Text(3)));
  b.primary_metric = s.Text(4);
  GTB_ASSIGN_OR_RETURN(b.row_policy, kRowPolicies.Parse(s.Text(5)));
  b.open = s.Int64(6) != 0;
  b.quota_per_24h = static_cast<int>(s.Int64(7));
  b.create_time_ns = s.Int64(8);
  b.min_hidden_pose_share = s.Double(9);
  b.min_hidden_duration_share = s.Double(10);
  b.failed_quota_per_24h = static_cast<int>(s.Int64(11));
  return b;
}

// The current GT version is the highest one.
constexpr std::string_view kSequenceSelect =
    "SELECT s.benchmark_id, s.id, s.description, s.hidden, g.version, g.poses, "
    "g.trajectory_sha256, s.create_time_ns, g.covariance_sha256 FROM sequences s JOIN ground_truths g "
    "ON g.benchmark_id = s.benchmark_id AND g.sequence_id = s.id AND g.version = "
    "(SELECT MAX(version) FROM ground_truths WHERE benchmark_id = s.benchmark_id AND "
    "sequence_id = s.id) ";

Sequence ReadSequence(const sql::Row& s) {
  Sequence q;
  q.benchmark_id = s.Text(0);
  q.id = s.Text(1);
  q.description = s.Text(2);
  q.hidden = s.Int64(3) != 0;
  q.gt_version = s.Int64(4);
  q.gt_poses = s.Int64(5);
  q.gt_sha256 = s.Text(6);
  q.create_time_ns = s.Int64(7);
  q.gt_covariance_sha256 = s.Text(8);
  return q;
}

// A SQLite file of a release before schema_migrations: the scoring tables
// exist and PRAGMA user_version says which steps ran. Records those steps,
// so MigrateComponent applies only the newer ones.
absl::Status AdoptLegacySqlite(sql::Connection& db) {
  if (db.dialect() != sql::Dialect::kSqlite) return absl::OkStatus();
  GTB_ASSIGN_OR_RETURN(int recorded, sql::ComponentVersion(db, kScoringComponent));
  if (recorded > 0) return absl::OkStatus();
  GTB_ASSIGN_OR_RETURN(sql::Result tables,
                       db.Execute("SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' "
                                  "AND name = ?1",
                                  sql::Params().Text("submissions")));
  if (tables.empty() || tables.rows[0].Int64(0) == 0) return absl::OkStatus();
  GTB_ASSIGN_OR_RETURN(sql::Result version, db.Execute("PRAGMA user_version"));
  const int64_t legacy = version.empty() ? 0 : version.rows[0].Int64(0);
  if (legacy < 1 || legacy > static_cast<int64_t>(kScoringMigrations.size())) {
    return absl::FailedPreconditionError(
        StrCat("the SQLite file has scoring tables at user_version ", legacy,
               ", which no gtbench release wrote; refusing to guess its schema"));
  }
  GTB_ASSIGN_OR_RETURN(sql::Transaction tx, sql::Transaction::Begin(db));
  GTB_RETURN_IF_ERROR(db.ExecuteScript(
      "CREATE TABLE IF NOT EXISTS schema_migrations (component TEXT NOT NULL, "
      "version INTEGER NOT NULL, PRIMARY KEY (component, version))"));
  for (int64_t v = 1; v <= legacy; ++v) {
    GTB_RETURN_IF_ERROR(db.Execute("INSERT INTO schema_migrations (component, version) "
                                   "VALUES (?1, ?2) ON CONFLICT DO NOTHING",
                                   sql::Params().Text(kScoringComponent).Int64(v))
                            .status());
  }
  return tx.Commit();
}
}  // namespace

absl::StatusOr<std::unique_ptr<ScoringStore>> ScoringStore::Open(
    const std::filesystem::path& data_dir) {
  std::error_code ec;
  std::filesystem::create_directories(data_dir, ec);
  if (ec) {
    return absl::FailedPreconditionError(
        StrCat("cannot create data directory ", data_dir.string(), ": ", ec.message()));
  }
  ScoringStoreOptions options;
  options.database_url = StrCat("sqlite:", (data_dir / "gtbench.sqlite").string());
  options.blob_dir = data_dir / "blobs";
  options.exclusive = true;
  return Open(options);
}

absl::StatusOr<std::unique_ptr<ScoringStore>> ScoringStore::Open(
    const ScoringStoreOptions& options) {
  sql::PoolOptions pool_options;
  pool_options.size = options.pool_size;
  GTB_ASSIGN_OR_RETURN(std::unique_ptr<sql::ConnectionPool> pool,
                       sql::OpenDatabase(options.database_url, pool_options));
  {
    GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool->Acquire());
    GTB_RETURN_IF_ERROR(AdoptLegacySqlite(*db));
    GTB_RETURN_IF_ERROR(sql::MigrateComponent(*db, kScoringComponent, kScoringMigrations));
  }
  GTB_ASSIGN_OR_RETURN(BlobStore blobs, BlobStore::Open(options.blob_dir));
  // Temp files a crash left mid-write; best effort, they are never read.
  // With the database to ourselves no write is in flight; replicas sharing
  // the folder leave young ones to the writer that may still own them.
  (void)blobs.RemoveStaleTempFiles(options.exclusive ? std::chrono::seconds(0)
                                                     : std::chrono::hours(1));
  return std::unique_ptr<ScoringStore>(new ScoringStore(std::move(pool), std::move(blobs)));
}

absl::Status ScoringStore::Close() { return absl::OkStatus(); }

absl::Status ScoringStore::CreateBenchmark(const Benchmark& b) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_->Acquire());
  auto status =
      db->Execute(StrCat("INSERT INTO benchmarks (", kBenchmarkColumns,
                         ") VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12)"),
                  sql::Params::Of(b.id, b.display_name, b.description,
                                  MetricDefinitionsToJson(b.metrics), b.primary_metric,
                                  kRowPolicies.Name(b.row_policy), b.open, b.quota_per_24h,
                                  b.create_time_ns, b.min_hidden_pose_share,
                                  b.min_hidden_duration_share, b.failed_quota_per_24h))
          .status();
  if (absl::IsAlreadyExists(status)) {
    return absl::AlreadyExistsError(StrCat("benchmarks/", b.id, " already exists"));
  }
  return status;
}

absl::StatusOr<Benchmark> ScoringStore::GetBenchmark(std::string_view id) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_->Acquire());
  GTB_ASSIGN_OR_RETURN(
      sql::Result found,
      db->Execute(StrCat("SELECT ", kBenchmarkColumns, " FROM benchmarks WHERE id = ?1"),
                  sql::Params::Of(id)));
  if (found.empty()) return absl::NotFoundError(StrCat("benchmarks/", id, " not found"));
  return ReadBenchmark(found.rows[0]);
}

absl::StatusOr<std::vector<Benchmark>> ScoringStore::ListBenchmarks(std::string_view after_id,
                                                                    int limit) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_->Acquire());
  GTB_ASSIGN_OR_RETURN(sql::Result found,
                       db->Execute(StrCat("SELECT ", kBenchmarkColumns,
                                          " FROM benchmarks WHERE id > ?1 ORDER BY id LIMIT ?2"),
                                   sql::Params::Of(after_id, limit)));
  std::vector<Benchmark> out;
  for (const sql::Row& row : found.rows) {
    GTB_ASSIGN_OR_RETURN(Benchmark b, ReadBenchmark(row));
    out.push_back(std::move(b));
  }
  return out;
}

absl::Status ScoringStore::UpdateBenchmark(const Benchmark& b) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_->Acquire());
  GTB_ASSIGN_OR_RETURN(
      sql::Result updated,
      db->Execute("UPDATE benchmarks SET display_name = ?1, description = ?2, open = ?3, "
                  "quota_per_24h = ?4, min_hidden_pose_share = ?5, "
                  "min_hidden_duration_share = ?6, failed_quota_per_24h = ?7 WHERE id = ?8",
                  sql::Params::Of(b.display_name, b.description, b.open, b.quota_per_24h,
                                  b.min_hidden_pose_share, b.min_hidden_duration_share,
                                  b.failed_quota_per_24h, b.id)));
  if (updated.affected_rows == 0) {
    return absl::NotFoundError(StrCat("benchmarks/", b.id, " not found"));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> ScoringStore::PutTrajectory(const Trajectory& trajectory) {
  return blobs_.Put(PackTrajectory(trajectory));
}

absl::StatusOr<Trajectory> ScoringStore::LoadTrajectory(std::string_view sha256) {
  GTB_ASSIGN_OR_RETURN(std::string bytes, blobs_.Get(sha256));
  return UnpackTrajectory(bytes);
}

absl::StatusOr<PoseCovariances> ScoringStore::LoadPoseCovariances(std::string_view sha256) {
  GTB_ASSIGN_OR_RETURN(std::string bytes, blobs_.Get(sha256));
  return UnpackPoseCovariances(bytes);
}

// '' when there are none.
absl::StatusOr<std::string> ScoringStore::PutPoseCovariances(const PoseCovariances& cov) {
  if (cov.empty()) return std::string();
  return blobs_.Put(PackPoseCovariances(cov));
}

// The benchmark exists and the sequence does not.
absl::Status ScoringStore::CheckNewSequenceOn(sql::Connection& db, const Sequence& sequence) {
  GTB_ASSIGN_OR_RETURN(sql::Result benchmark,
                       db.Execute("SELECT 1 FROM benchmarks WHERE id = ?1",
                                  sql::Params::Of(sequence.benchmark_id)));
  if (benchmark.empty()) {
    return absl::NotFoundError(StrCat("benchmarks/", sequence.benchmark_id, " not found"));
  }
  GTB_ASSIGN_OR_RETURN(sql::Result taken,
                       db.Execute("SELECT 1 FROM sequences WHERE benchmark_id = ?1 AND id = ?2",
                                  sql::Params::Of(sequence.benchmark_id, sequence.id)));
  if (!taken.empty()) {
    return absl::AlreadyExistsError(StrCat("benchmarks/", sequence.benchmark_id, "/sequences/",
                                           sequence.id, " already exists"));
  }
  return absl::OkStatus();
}

absl::StatusOr<Sequence> ScoringStore::CreateSequence(const Sequence& sequence,
                                                      const Trajectory& gt) {
  return CreateSequence(sequence, gt, PoseCovariances{});
}

absl::StatusOr<Sequence> ScoringStore::CreateSequence(const Sequence& sequence,
                                                      const Trajectory& gt,
                                                      const PoseCovariances& cov) {
  GTB_RETURN_IF_ERROR(ValidatePoseCovariances(cov, gt.size()));
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_->Acquire());
  GTB_RETURN_IF_ERROR(CheckNewSequenceOn(*db, sequence));  // refuse before writing the blob
  std::shared_lock pin(blob_pin_);
  GTB_ASSIGN_OR_RETURN(std::string sha, PutTrajectory(gt));
  GTB_ASSIGN_OR_RETURN(std::string cov_sha, PutPoseCovariances(cov));
  GTB_ASSIGN_OR_RETURN(sql::Transaction tx, sql::Transaction::Begin(*db));
  GTB_RETURN_IF_ERROR(CheckNewSequenceOn(*db, sequence));
  auto inserted = db->Execute("INSERT INTO sequences (benchmark_id, id, description, hidden, "
                              "create_time_ns) VALUES (?1, ?2, ?3, ?4, ?5)",
                              sql::Params::Of(sequence.benchmark_id, sequence.id,
                                              sequence.description, sequence.hidden,
                                              sequence.create_time_ns));
  if (absl::IsAlreadyExists(inserted.status())) {  // a concurrent create won
    return absl::AlreadyExistsError(StrCat("benchmarks/", sequence.benchmark_id, "/sequences/",
                                           sequence.id, " already exists"));
  }
  GTB_RETURN_IF_ERROR(inserted.status());
  GTB_RETURN_IF_ERROR(db->Execute("INSERT INTO ground_truths (benchmark_id, sequence_id, "
                                  "version, trajectory_sha256, poses, create_time_ns, "
                                  "covariance_sha256) VALUES (?1, ?2, 1, ?3, ?4, ?5, ?6)",
                                  sql::Params::Of(sequence.benchmark_id, sequence.id, sha,
                                                  static_cast<int64_t>(gt.size()),
                                                  sequence.create_time_ns, cov_sha))
                          .status());
  GTB_RETURN_IF_ERROR(tx.Commit());
  Sequence out = sequence;
  out.gt_version = 1;
  out.gt_poses = static_cast<int64_t>(gt.size());
  out.gt_sha256 = sha;
  out.gt_covariance_sha256 = cov_sha;
  return out;
}

absl::StatusOr<Sequence> ScoringStore::ReplaceGroundTruth(std::string_view benchmark_id,
                                                          std::string_view sequence_id,
                                                          const Trajectory& gt, int64_t now_ns) {
  return ReplaceGroundTruth(benchmark_id, sequence_id, gt, PoseCovariances{}, now_ns);
}

absl::StatusOr<Sequence> ScoringStore::ReplaceGroundTruth(std::string_view benchmark_id,
                                                          std::string_view sequence_id,
                                                          const Trajectory& gt,
                                                          const PoseCovariances& cov,
                                                          int64_t now_ns) {
  GTB_RETURN_IF_ERROR(ValidatePoseCovariances(cov, gt.size()));
  std::shared_lock pin(blob_pin_);
  GTB_ASSIGN_OR_RETURN(std::string sha, PutTrajectory(gt));
  GTB_ASSIGN_OR_RETURN(std::string cov_sha, PutPoseCovariances(cov));
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_->Acquire());
  GTB_ASSIGN_OR_RETURN(sql::Transaction tx, sql::Transaction::Begin(*db));
  GTB_ASSIGN_OR_RETURN(sql::Result version,
                       db->Execute("SELECT MAX(version) FROM ground_truths WHERE "
                                   "benchmark_id = ?1 AND sequence_id = ?2",
                                   sql::Params::Of(benchmark_id, sequence_id)));
  if (version.empty() || version.rows[0].IsNull(0)) {
    return absl::NotFoundError(
        StrCat("benchmarks/", benchmark_id, "/sequences/", sequence_id, " not found"));
  }
  const int64_t next = version.rows[0].Int64(0) + 1;
  GTB_RETURN_IF_ERROR(db->Execute("INSERT INTO ground_truths (benchmark_id, sequence_id, "
                                  "version, trajectory_sha256, poses, create_time_ns, "
                                  "covariance_sha256) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)",
                                  sql::Params::Of(benchmark_id, sequence_id, next, sha,
                                                  static_cast<int64_t>(gt.size()), now_ns,
                                                  cov_sha))
                          .status());
  // A running job's result would be for the old GT: the generation bump
  // fences it out and the submission is scored again.
  GTB_RETURN_IF_ERROR(db->Execute("UPDATE submissions SET state = 'queued', "
                                  "generation = generation + 1, due_ns = 0, "
                                  "update_time_ns = ?1 WHERE benchmark_id = ?2 AND "
                                  "state IN ('succeeded', 'running')",
                                  sql::Params::Of(now_ns, benchmark_id))
                          .status());
  GTB_RETURN_IF_ERROR(tx.Commit());
  GTB_ASSIGN_OR_RETURN(sql::Result found,
                       db->Execute(StrCat(kSequenceSelect, "WHERE s.benchmark_id = ?1 AND s.id = ?2"),
                                   sql::Params::Of(benchmark_id, sequence_id)));
  if (found.empty()) return absl::InternalError("sequence vanished after replacing its ground truth");
  return ReadSequence(found.rows[0]);
}

absl::StatusOr<Sequence> ScoringStore::GetSequence(std::string_view benchmark_id,
                                                   std::string_view sequence_id) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_->Acquire());
  GTB_ASSIGN_OR_RETURN(sql::Result found,
                       db->Execute(StrCat(kSequenceSelect, "WHERE s.benchmark_id = ?1 AND s.id = ?2"),
                                   sql::Params::Of(benchmark_id, sequence_id)));
  if (found.empty()) {
    return absl::NotFoundError(
        StrCat("benchmarks/", benchmark_id, "/sequences/", sequence_id, " not found"));
  }
  return ReadSequence(found.rows[0]);
}

absl::StatusOr<std::vector<Sequence>> ScoringStore::ListSequences(std::string_view benchmark_id,
                                                                  std::string_view after_id,
                                                                  int limit) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_->Acquire());
  GTB_ASSIGN_OR_RETURN(sql::Result found,
                       db->Execute(StrCat(kSequenceSelect,
                                          "WHERE s.benchmark_id = ?1 AND s.id > ?2 "
                                          "ORDER BY s.id LIMIT ?3"),
                                   sql::Params::Of(benchmark_id, after_id, limit)));
  std::vector<Sequence> out;
  for (const sql::Row& row : found.rows) out.push_back(ReadSequence(row));
  return out;
}
}  // namespace gtbench
