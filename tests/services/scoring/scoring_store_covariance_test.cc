// The GT covariances in the scoring store: validated before anything is
// written, kept as a blob the ground_truths row names, and the migration
// that added them.
#include <filesystem>
#include <unistd.h>

#include <gtest/gtest.h>

#include "common/storage/sql/migrations.h"
#include "common/storage/sql/pool.h"
#include "common/trajectory/pose_covariances.h"
#include "services/scoring/schema.h"
#include "services/scoring/scoring_store.h"
#include "tests/services/scoring/scoring_store_fixture.h"

namespace gtbench {
namespace {

using testing_support::Line;
using testing_support::ScoringStoreTest;

class ScoringStoreCovarianceTest : public ScoringStoreTest {
 protected:
  static PoseCovariances Planar(size_t n, double variance) {
    PoseCovariances c;
    c.dim = 3;
    for (size_t i = 0; i < n; ++i) {
      for (int k = 0; k < 9; ++k) c.values.push_back(k % 4 == 0 ? variance : 0.0);
    }
    return c;
  }
  size_t BlobCount() const {
    size_t n = 0;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(options_.blob_dir)) {
      n += entry.is_regular_file() ? 1 : 0;
    }
    return n;
  }
};
GTB_INSTANTIATE_STORE_BACKENDS(ScoringStoreCovarianceTest);

TEST_P(ScoringStoreCovarianceTest, CovariancesRoundTripThroughTheGroundTruthRow) {
  Sequence s;
  s.benchmark_id = "b";
  s.id = "fused";
  auto created = store_->CreateSequence(s, Line(10), Planar(10, 0.01));
  ASSERT_TRUE(created.ok()) << created.status();
  EXPECT_FALSE(created->gt_covariance_sha256.empty());
  Reopen();
  auto loaded = store_->GetSequence("b", "fused");
  ASSERT_TRUE(loaded.ok());
  EXPECT_EQ(loaded->gt_covariance_sha256, created->gt_covariance_sha256);
  auto c = store_->LoadPoseCovariances(loaded->gt_covariance_sha256);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->values, Planar(10, 0.01).values);
  // The fixture's sequence has none; neither has a version replaced without.
  EXPECT_TRUE(store_->GetSequence("b", "s")->gt_covariance_sha256.empty());
  auto replaced = store_->ReplaceGroundTruth("b", "fused", Line(10), 5);
  ASSERT_TRUE(replaced.ok());
  EXPECT_TRUE(replaced->gt_covariance_sha256.empty());
  auto wider = store_->ReplaceGroundTruth("b", "fused", Line(10), Planar(10, 0.04), 6);
  ASSERT_TRUE(wider.ok()) << wider.status();
  EXPECT_EQ(wider->gt_version, 3);
  EXPECT_EQ(store_->LoadPoseCovariances(wider->gt_covariance_sha256)->values[0], 0.04);
  // Garbage collection keeps a covariance blob a row names.
  ASSERT_TRUE(store_->CollectGarbage(std::chrono::seconds(0)).ok());
  EXPECT_TRUE(store_->LoadPoseCovariances(wider->gt_covariance_sha256).ok());
  EXPECT_TRUE(store_->LoadPoseCovariances(created->gt_covariance_sha256).ok());
}

TEST_P(ScoringStoreCovarianceTest, InvalidCovariancesNameThePoseAndStoreNothing) {
  const size_t blobs = BlobCount();
  Sequence s;
  s.benchmark_id = "b";
  s.id = "bad";
  PoseCovariances nan = Planar(10, 0.01);
  nan.values[4 * 9 + 8] = std::nan("");
  PoseCovariances asymmetric = Planar(10, 0.01);
  asymmetric.values[7 * 9 + 1] = 0.001;
  PoseCovariances negative = Planar(10, 0.01);
  negative.values[2 * 9] = -0.01;
  const std::pair<PoseCovariances, std::string> cases[] = {
      {nan, "covariance of pose 4: c33 is nan"},
      {asymmetric, "covariance of pose 7: not symmetric"},
      {negative, "covariance of pose 2: not positive semi-definite"},
      {Planar(9, 0.01), "covariances: 9 blocks for a ground truth of 10 poses"},
  };
  for (const auto& [c, message] : cases) {
    auto created = store_->CreateSequence(s, Line(10), c);
    ASSERT_FALSE(created.ok());
    EXPECT_EQ(created.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(std::string(created.status().message()).find(message), std::string::npos)
        << created.status().message();
    auto replaced = store_->ReplaceGroundTruth("b", "s", Line(10), c, 7);
    ASSERT_FALSE(replaced.ok());
    EXPECT_NE(std::string(replaced.status().message()).find(message), std::string::npos);
  }
  EXPECT_EQ(store_->GetSequence("b", "bad").status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(store_->GetSequence("b", "s")->gt_version, 1);
  EXPECT_EQ(BlobCount(), blobs);
}

// A database made before migration 4 (versions 1..3, with a scored
// submission) opens, keeps its rows, and takes covariances afterwards.
TEST(ScoringStoreMigrationTest, ADatabaseFromBeforeCovariancesOpensAndKeepsWorking) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("gtbench-premigration-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "blobs");
  const std::string url = "sqlite:" + (dir / "gtbench.sqlite").string();
  {
    auto db = sql::OpenConnection(url);
    ASSERT_TRUE(db.ok()) << db.status();
    ASSERT_TRUE(sql::MigrateComponent(**db, kScoringComponent,
                                      std::span(kScoringMigrations).first(3))
                    .ok());
    const char* rows[] = {
        "INSERT INTO principals (id, name, role, token_sha256, create_time_ns) VALUES "
        "(1, 'alice', 'submitter', 'x', 1)",
        "INSERT INTO benchmarks (id, display_name, description, metrics_json, primary_metric, "
        "row_policy, open, quota_per_24h, create_time_ns) VALUES ('b', 'B', '', "
        "'[{\"name\":\"ape\"}]', 'ape', 'best', 1, 0, 1)",
        "INSERT INTO sequences (benchmark_id, id, description, hidden, create_time_ns) VALUES "
        "('b', 's', '', 0, 1)",
        "INSERT INTO ground_truths (benchmark_id, sequence_id, version, trajectory_sha256, "
        "poses, create_time_ns) VALUES ('b', 's', 1, 'abc', 10, 1)",
        "INSERT INTO submissions (id, benchmark_id, submitter_id, method_name, description, "
        "paper_url, code_url, metadata_json, baseline, state, create_time_ns, update_time_ns) "
        "VALUES (1, 'b', 1, 'm', '', '', '', '{}', 0, 'succeeded', 1, 1)",
        "INSERT INTO scores (submission_id, sequence_id, metric, gt_version, matched_poses, "
        "error_count, value, rmse, mean, median, std, min, max, sse, "
        "kitti_translation_percent, kitti_rotation_deg_per_100m, alignment_json, series_sha256) "
        "VALUES (1, 's', 'ape', 1, 10, 10, 0.5, 0.5, 0, 0, 0, 0, 0, 0, 0, 0, 'null', '')",
    };
    for (const char* row : rows) ASSERT_TRUE((*db)->Execute(row).ok()) << row;
  }
  ScoringStoreOptions options;
  options.database_url = url;
  options.blob_dir = dir / "blobs";
  auto store = ScoringStore::Open(options);
  ASSERT_TRUE(store.ok()) << store.status();
  auto sequence = (*store)->GetSequence("b", "s");
  ASSERT_TRUE(sequence.ok()) << sequence.status();
  EXPECT_EQ(sequence->gt_sha256, "abc");
  EXPECT_TRUE(sequence->gt_covariance_sha256.empty());
  auto submission = (*store)->GetSubmission(1);
  ASSERT_TRUE(submission.ok()) << submission.status();
  ASSERT_EQ(submission->scores.size(), 1u);
  EXPECT_EQ(submission->scores[0].value, 0.5);
  EXPECT_FALSE(submission->scores[0].interval.has_value());
  PoseCovariances c;
  c.dim = 3;
  c.values.assign(10 * 9, 0.0);
  auto replaced = (*store)->ReplaceGroundTruth("b", "s", Line(10), c, 2);
  ASSERT_TRUE(replaced.ok()) << replaced.status();
  EXPECT_FALSE(replaced->gt_covariance_sha256.empty());
  store->reset();
  ASSERT_TRUE(ScoringStore::Open(options).ok());  // opening again changes nothing
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gtbench
