#include "services/scoring/score_interval.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "services/scoring/score_submission.h"
#include "tests/services/scoring/scoring_store_fixture.h"

namespace gtbench {
namespace {

using testing_support::ScoringStoreTest;

Eigen::Matrix3d Yaw(double rad) {
  return Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

Trajectory OnePose(const Eigen::Matrix3d& R) {
  Trajectory t;
  t.stamps_ns = {5};
  t.positions = {Eigen::Vector3d(1, 2, 3)};
  t.rotations = {R};
  return t;
}

PoseCovariances Diagonal(const std::vector<double>& variances, size_t poses) {
  PoseCovariances c;
  c.dim = static_cast<int>(variances.size());
  for (size_t i = 0; i < poses; ++i) {
    for (int r = 0; r < c.dim; ++r) {
      for (int k = 0; k < c.dim; ++k) c.values.push_back(r == k ? variances[r] : 0.0);
    }
  }
  return c;
}

double Variance(const std::vector<double>& v) {
  double sum = 0, sq = 0;
  for (double x : v) sum += x;
  const double mean = sum / static_cast<double>(v.size());
  for (double x : v) sq += (x - mean) * (x - mean);
  return sq / static_cast<double>(v.size() - 1);
}

// A right perturbation moves the pose in its body frame: with the body yawed
// by 90 degrees, body x (sigma 0.1) is world y and body y (sigma 0.3) world -x.
TEST(GroundTruthSamplerTest, SixDimensionalDrawsPerturbInTheBodyFrame) {
  const Trajectory gt = OnePose(Yaw(std::numbers::pi / 2));
  const PoseCovariances c = Diagonal({0.01, 0.09, 0.0, 0.0, 0.0, 0.0004}, 1);
  const GroundTruthSampler sampler(gt, c);
  std::vector<double> world_x, world_y, world_z, yaw;
  for (int k = 0; k < 4000; ++k) {
    const Trajectory d = sampler.Draw(42, k);
    world_x.push_back(d.positions[0].x() - 1);
    world_y.push_back(d.positions[0].y() - 2);
    world_z.push_back(d.positions[0].z() - 3);
    const Eigen::Matrix3d delta = gt.rotations[0].transpose() * d.rotations[0];
    yaw.push_back(std::atan2(delta(1, 0), delta(0, 0)));
  }
  // The sample variance of 4000 normals is within ~5 % (2.2 sigma) of the truth.
  EXPECT_NEAR(Variance(world_x), 0.09, 0.09 * 0.1);
  EXPECT_NEAR(Variance(world_y), 0.01, 0.01 * 0.1);
  EXPECT_NEAR(Variance(world_z), 0.0, 1e-20);
  EXPECT_NEAR(Variance(yaw), 0.0004, 0.0004 * 0.1);
}

TEST(GroundTruthSamplerTest, PlanarDrawsPerturbInTheWorldFrame) {
  const Trajectory gt = OnePose(Yaw(std::numbers::pi / 2));
  const PoseCovariances c = Diagonal({0.04, 0.0, 0.0025}, 1);
  const GroundTruthSampler sampler(gt, c);
  std::vector<double> world_x, world_y, yaw;
  for (int k = 0; k < 4000; ++k) {
    const Trajectory d = sampler.Draw(7, k);
    world_x.push_back(d.positions[0].x() - 1);
    world_y.push_back(d.positions[0].y() - 2);
    yaw.push_back(std::atan2(d.rotations[0](1, 0), d.rotations[0](0, 0)) - std::numbers::pi / 2);
    EXPECT_EQ(d.positions[0].z(), 3.0);
  }
  EXPECT_NEAR(Variance(world_x), 0.04, 0.04 * 0.1);
  EXPECT_NEAR(Variance(world_y), 0.0, 1e-20);
  EXPECT_NEAR(Variance(yaw), 0.0025, 0.0025 * 0.1);
}

TEST(GroundTruthSamplerTest, ASemiDefiniteBlockDrawsAlongItsRange) {
  // Perfectly correlated x and y: every draw moves along x = y.
  PoseCovariances c;
  c.dim = 3;
  c.values = {0.01, 0.01, 0, 0.01, 0.01, 0, 0, 0, 0};
  const Trajectory gt = OnePose(Eigen::Matrix3d::Identity());
  const GroundTruthSampler sampler(gt, c);
  std::vector<double> dx;
  for (int k = 0; k < 2000; ++k) {
    const Trajectory d = sampler.Draw(1, k);
    EXPECT_NEAR(d.positions[0].x() - 1, d.positions[0].y() - 2, 1e-12);
    dx.push_back(d.positions[0].x() - 1);
  }
  EXPECT_NEAR(Variance(dx), 0.01, 0.01 * 0.12);
}

TEST(GroundTruthSamplerTest, DrawsAreAFunctionOfSeedAndIndex) {
  const Trajectory gt = testing_support::Line(50);
  const GroundTruthSampler sampler(gt, Diagonal({0.01, 0.01, 0.01}, 50));
  EXPECT_EQ(sampler.Draw(9, 3).positions, sampler.Draw(9, 3).positions);
  EXPECT_NE(sampler.Draw(9, 3).positions, sampler.Draw(9, 4).positions);
  EXPECT_NE(sampler.Draw(10, 3).positions, sampler.Draw(9, 3).positions);
  EXPECT_EQ(IntervalSeed(1, "s", 2), IntervalSeed(1, "s", 2));
  EXPECT_NE(IntervalSeed(1, "s", 2), IntervalSeed(1, "s", 3));
  EXPECT_NE(IntervalSeed(1, "s", 2), IntervalSeed(2, "s", 2));
  EXPECT_NE(IntervalSeed(1, "s", 2), IntervalSeed(1, "t", 2));
}

TEST(ScoreIntervalTest, TheBootstrapIntervalReflectsTheDrawsAboutThePoint) {
  // numpy.percentile([1, 2, 3, 4, 5], [2.5, 97.5]) = [1.1, 4.9]; about 3:
  // [2*3 - 4.9, 2*3 - 1.1].
  auto interval = BootstrapInterval({5, 1, 4, 2, 3}, 3);
  ASSERT_TRUE(interval.has_value());
  EXPECT_DOUBLE_EQ(interval->low, 1.1);
  EXPECT_DOUBLE_EQ(interval->high, 4.9);
  // Every draw above the point (the usual case: GT noise adds error): the
  // truth's score lies below it, down to 0 at most.
  interval = BootstrapInterval({5, 1, 4, 2, 3}, 0.5);
  EXPECT_DOUBLE_EQ(interval->low, 0.0);
  EXPECT_DOUBLE_EQ(interval->high, 0.5);  // widened to the point
  interval = BootstrapInterval({2.1, 2.2, 2.3}, 2.0);
  EXPECT_NEAR(interval->low, 4.0 - 2.295, 1e-12);  // p97.5 = 2.2 + 0.95 * 0.1
  EXPECT_DOUBLE_EQ(interval->high, 2.0);
  EXPECT_FALSE(BootstrapInterval({}, 1).has_value());
}

TEST(ScoreIntervalTest, LongGroundTruthsGetFewerDraws) {
  ScoreIntervalOptions options;  // 32 draws, 32 * 10^5 draw-poses, at least 8
  EXPECT_EQ(DrawCount(1000, options), 32);
  EXPECT_EQ(DrawCount(100'000, options), 32);
  EXPECT_EQ(DrawCount(200'000, options), 16);
  EXPECT_EQ(DrawCount(10'000'000, options), 8);
  options.draws = 0;
  EXPECT_EQ(DrawCount(10, options), 0);
}

// Scoring through the store: a sequence whose GT has covariances.
class ScoreIntervalStoreTest : public ScoringStoreTest {
 protected:
  // A curved 10 Hz GT, so SE(3) alignment is well posed.
  static Trajectory Curve(size_t n) {
    Trajectory t;
    for (size_t i = 0; i < n; ++i) {
      const double s = static_cast<double>(i) * 0.05;
      t.stamps_ns.push_back(static_cast<int64_t>(i) * 100'000'000);
      t.positions.emplace_back(10 * std::cos(s), 6 * std::sin(s), 0.2 * std::sin(3 * s));
      t.rotations.push_back(Yaw(s));
    }
    return t;
  }
  // The GT with a deterministic wobble of about 5 cm.
  static Trajectory Estimate(const Trajectory& gt, double amplitude_m) {
    Trajectory est = gt;
    for (size_t i = 0; i < est.size(); ++i) {
      est.positions[i] += amplitude_m * Eigen::Vector3d(std::sin(1.7 * static_cast<double>(i)),
                                                        std::cos(2.3 * static_cast<double>(i)), 0);
    }
    return est;
  }
  Benchmark ApeBenchmark() {
    Benchmark b;
    b.id = "u";
    MetricDefinition m;
    m.name = "ape";
    m.spec.alignment.mode = AlignmentMode::kSe3;
    b.metrics = {m};
    b.primary_metric = "ape";
    return b;
  }
  // Creates benchmark u with sequence `id` (GT + covariances) and one
  // submission; returns the submission.
  Submission Setup(const std::string& id, const Trajectory& gt, const PoseCovariances& c,
                   const Trajectory& est) {
    if (!store_->GetBenchmark("u").ok()) {
      EXPECT_TRUE(store_->CreateBenchmark(ApeBenchmark()).ok());
    }
    Sequence s;
    s.benchmark_id = "u";
    s.id = id;
    auto created = store_->CreateSequence(s, gt, c);
    EXPECT_TRUE(created.ok()) << created.status();
    Submission m;
    m.benchmark_id = "u";
    m.submitter_id = alice_.id;
    m.method_name = "m";
    auto made = store_->CreateSubmission(m, {{id, est}}, 0, 0, 1);
    EXPECT_TRUE(made.ok()) << made.status();
    return *store_->GetSubmission(made->id);
  }
};
GTB_INSTANTIATE_STORE_BACKENDS(ScoreIntervalStoreTest);

TEST_P(ScoreIntervalStoreTest, TheIntervalContainsTheValueAndWidensWithTheCovariance) {
  const Trajectory gt = Curve(300);
  const Trajectory est = Estimate(gt, 0.05);
  const Benchmark b = ApeBenchmark();
  std::vector<double> widths;
  double value = -1;
  int n = 0;
  for (double variance : {0.0, 1e-4, 1e-3, 1e-2}) {
    const std::string id = "s" + std::to_string(n++);
    const Submission m = Setup(id, gt, Diagonal({variance, variance, variance, 1e-2 * variance,
                                                 1e-2 * variance, 1e-2 * variance}, gt.size()),
                               est);
    auto scores = ScoreSubmission(*store_, b, m);
    ASSERT_TRUE(scores.ok()) << scores.status();
    ASSERT_EQ(scores->size(), 1u);
    const Score& score = (*scores)[0];
    ASSERT_TRUE(score.interval.has_value());
    if (value < 0) value = score.value;
    EXPECT_DOUBLE_EQ(score.value, value);  // the point value ignores the covariance
    EXPECT_LE(score.interval->low, score.value);
    EXPECT_GE(score.interval->high, score.value);
    widths.push_back(score.interval->high - score.interval->low);
  }
  EXPECT_EQ(widths[0], 0.0);  // a zero covariance draws the GT itself
  EXPECT_GT(widths[1], 0.0);
  EXPECT_GT(widths[2], widths[1]);
  EXPECT_GT(widths[3], widths[2]);
  // Variance 1e-2 is 10 cm per axis on a 5 cm error: the draws' APE RMSE is
  // about sqrt(0.05^2/2*2 + 3 * 0.01) ~ 0.18 m, far above the value.
  EXPECT_GT(widths[3], 0.05);
}

TEST_P(ScoreIntervalStoreTest, AReScoreGivesTheSameIntervalAndNoCovarianceNone) {
  const Trajectory gt = Curve(200);
  const Submission m = Setup("s", gt, Diagonal({1e-3, 1e-3, 1e-4}, gt.size()), Estimate(gt, 0.05));
  auto first = ScoreSubmission(*store_, ApeBenchmark(), m);
  auto again = ScoreSubmission(*store_, ApeBenchmark(), m);
  ASSERT_TRUE(first.ok() && again.ok());
  ASSERT_TRUE((*first)[0].interval && (*again)[0].interval);
  EXPECT_EQ((*first)[0].interval->low, (*again)[0].interval->low);
  EXPECT_EQ((*first)[0].interval->high, (*again)[0].interval->high);
  EXPECT_LT((*first)[0].interval->low, (*first)[0].interval->high);
  // Stored and read back through the scores table.
  auto job = store_->ClaimNextQueued(2);
  ASSERT_TRUE(job.ok() && job->has_value());
  ASSERT_EQ((*job)->submission_id, m.id);
  ASSERT_TRUE(store_->FinishSubmission(**job, *first, 3).ok());
  Reopen();
  auto done = store_->GetSubmission(m.id);
  ASSERT_TRUE(done.ok() && done->scores.size() == 1u);
  ASSERT_TRUE(done->scores[0].interval.has_value());
  EXPECT_EQ(done->scores[0].interval->low, (*first)[0].interval->low);
  EXPECT_EQ(done->scores[0].interval->high, (*first)[0].interval->high);

  const Submission plain = Setup("plain", gt, PoseCovariances{}, Estimate(gt, 0.05));
  auto scores = ScoreSubmission(*store_, ApeBenchmark(), plain);
  ASSERT_TRUE(scores.ok());
  EXPECT_FALSE((*scores)[0].interval.has_value());
}

// The cost bound: 10^5 GT poses with 6-D covariances, 32 draws, one SE(3)-
// aligned APE metric. Printed, and bounded loosely so a regression to
// minutes fails.
TEST_P(ScoreIntervalStoreTest, ScoringATenToTheFivePoseGroundTruthTakesSeconds) {
  if (postgres()) GTEST_SKIP() << "the cost is the sampling's, not the backend's";
  const Trajectory gt = Curve(100'000);
  const Submission m =
      Setup("long", gt, Diagonal({1e-4, 1e-4, 1e-4, 1e-6, 1e-6, 1e-6}, gt.size()),
            Estimate(gt, 0.05));
  ScoreIntervalOptions off;
  off.draws = 0;
  auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(ScoreSubmission(*store_, ApeBenchmark(), m, off).ok());
  auto t1 = std::chrono::steady_clock::now();
  auto scores = ScoreSubmission(*store_, ApeBenchmark(), m);
  auto t2 = std::chrono::steady_clock::now();
  ASSERT_TRUE(scores.ok()) << scores.status();
  ASSERT_TRUE((*scores)[0].interval.has_value());
  const double plain_s = std::chrono::duration<double>(t1 - t0).count();
  const double with_s = std::chrono::duration<double>(t2 - t1).count();
  std::printf("10^5 poses, 1 metric: %.3f s without intervals, %.3f s with 32 draws\n", plain_s,
              with_s);
  EXPECT_LT(with_s, 60.0);
}

}  // namespace
}  // namespace gtbench
