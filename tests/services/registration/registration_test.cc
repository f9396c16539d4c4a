// Our ICP / point-to-plane / GICP on synthetic clouds with an exact
// transform, and on the bad inputs the service must refuse or flag.
#include "services/registration/registration.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "common/pointcloud/formats.h"
#include "services/registration/filters.h"
#include "services/registration/kdtree.h"
#include "services/registration/neighbour_table.h"
#include "tests/services/registration/synthetic_scene.h"
#include "tests/support/test_data.h"

namespace gtbench::registration {
namespace {

using testing::MakeScene;
using testing::MakeTransform;
using testing::RotationErrorRad;
using testing::TranslationErrorM;

struct Case {
  RegistrationMethod method;
  const char* name;
};

class MethodTest : public ::testing::TestWithParam<Case> {};

// The squared distance from `query` to each point, in point order and
// sorted: the brute-force answer the KD-tree tests compare against.
std::pair<std::vector<double>, std::vector<double>> BruteForceSquaredDistances(
    const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& query) {
  std::vector<double> all;
  for (const Eigen::Vector3d& p : points) all.push_back((p - query).squaredNorm());
  std::vector<double> sorted = all;
  std::sort(sorted.begin(), sorted.end());
  return {all, sorted};
}

// Knn's k, nearest first, are brute force's k nearest, and each distance
// is the one to the point it names.
void ExpectKnnIsBruteForce(const KdTree& tree, const std::vector<Eigen::Vector3d>& points,
                           const Eigen::Vector3d& query, size_t k, size_t leaf) {
  const auto [all, sorted] = BruteForceSquaredDistances(points, query);
  std::vector<uint32_t> idx(k);
  std::vector<double> sq(k);
  ASSERT_EQ(tree.Knn(query, k, idx.data(), sq.data()), k) << "leaf " << leaf;
  for (size_t j = 0; j < k; ++j) {
    EXPECT_DOUBLE_EQ(sq[j], sorted[j]) << "leaf " << leaf << " rank " << j;
    EXPECT_DOUBLE_EQ(all[idx[j]], sq[j]) << "leaf " << leaf;
  }
}

// Source = T^-1 applied to the target's own points, so the exact answer is T.
TEST_P(MethodTest, RecoversExactTransformOfTheSameSamples) {
  const PointCloud target = MakeScene();
  const Eigen::Matrix4d T = MakeTransform({0.2, -0.3, 1.0}, 6.0 * M_PI / 180, {0.15, -0.1, 0.05});
  const PointCloud source = TransformPointCloud(target, T.inverse());
  IcpOptions options;
  options.method = GetParam().method;
  options.max_corr_dist_m = {0.5};
  options.rotation_eps_rad = 1e-7;
  options.translation_eps_m = 1e-7;
  for (int threads : {1, 2}) {
    options.threads = threads;
    absl::StatusOr<IcpResult> result = Align(source, target, Eigen::Matrix4d::Identity(), options);
    ASSERT_TRUE(result.ok()) << result.status();
    EXPECT_TRUE(result->converged);
    EXPECT_LT(result->iterations, options.max_iterations);
    EXPECT_LT(RotationErrorRad(result->T_target_source, T), 1e-6) << GetParam().name;
    EXPECT_LT(TranslationErrorM(result->T_target_source, T), 1e-6) << GetParam().name;
    EXPECT_DOUBLE_EQ(result->fitness, 1.0);
    EXPECT_LT(result->inlier_rmse, 1e-6);
  }
}

TEST_P(MethodTest, LevenbergMarquardtReachesTheSameAnswer) {
  const PointCloud target = MakeScene(800);
  const Eigen::Matrix4d T = MakeTransform({1, 1, 0}, 4.0 * M_PI / 180, {-0.1, 0.1, 0.1});
  const PointCloud source = TransformPointCloud(target, T.inverse());
  IcpOptions options;
  options.method = GetParam().method;
  options.max_corr_dist_m = {0.5};
  options.levenberg_marquardt = true;
  options.rotation_eps_rad = 1e-7;
  options.translation_eps_m = 1e-7;
  absl::StatusOr<IcpResult> result = Align(source, target, Eigen::Matrix4d::Identity(), options);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_TRUE(result->converged);
  EXPECT_LT(RotationErrorRad(result->T_target_source, T), 1e-6);
  EXPECT_LT(TranslationErrorM(result->T_target_source, T), 1e-6);
}

INSTANTIATE_TEST_SUITE_P(
    Methods, MethodTest,
    ::testing::Values(Case{RegistrationMethod::kPointToPoint, "icp"},
                      Case{RegistrationMethod::kPointToPlane, "plane"},
                      Case{RegistrationMethod::kGicp, "gicp"}),
    [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.name); });

// Independent samples of the same surfaces (another seed) plus 10 % far
// outliers in the source: a robust kernel or trimming keeps the estimate
// within the sampling's resolution.
TEST(RegistrationTest, RobustKernelsAndTrimmingResistOutliers) {
  const PointCloud target = MakeScene(1500, 1);
  const Eigen::Matrix4d T = MakeTransform({0, 0, 1}, 3.0 * M_PI / 180, {0.1, 0.05, 0.0});
  PointCloud source = TransformPointCloud(MakeScene(1500, 2), T.inverse());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  const size_t n = source.size();
  for (size_t i = 0; i < n / 10; ++i) {
    source.points[i * 10] += Eigen::Vector3d(u(rng), u(rng), u(rng));
  }
  for (RobustKernel kernel : {RobustKernel::kHuber, RobustKernel::kCauchy}) {
    IcpOptions options;
    options.method = RegistrationMethod::kGicp;
    options.max_corr_dist_m = {0.5};
    options.kernel = kernel;
    options.kernel_width = 0.5;
    absl::StatusOr<IcpResult> result = Align(source, target, Eigen::Matrix4d::Identity(), options);
    ASSERT_TRUE(result.ok()) << result.status();
    EXPECT_TRUE(result->converged);
    EXPECT_LT(RotationErrorRad(result->T_target_source, T), 0.1 * M_PI / 180);
    EXPECT_LT(TranslationErrorM(result->T_target_source, T), 0.01);
  }
  IcpOptions trimmed;
  trimmed.method = RegistrationMethod::kPointToPlane;
  trimmed.max_corr_dist_m = {0.5};
  trimmed.trim_fraction = 0.85;
  absl::StatusOr<IcpResult> result = Align(source, target, Eigen::Matrix4d::Identity(), trimmed);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_TRUE(result->converged);
  EXPECT_LT(RotationErrorRad(result->T_target_source, T), 0.1 * M_PI / 180);
  EXPECT_LT(TranslationErrorM(result->T_target_source, T), 0.01);
}

TEST(RegistrationTest, DistanceScheduleRunsPhasesInOrder) {
  const PointCloud target = MakeScene(800);
  const Eigen::Matrix4d T = MakeTransform({0, 1, 1}, 8.0 * M_PI / 180, {0.3, -0.2, 0.1});
  const PointCloud source = TransformPointCloud(target, T.inverse());
  IcpOptions options;
  options.method = RegistrationMethod::kPointToPoint;
  options.max_corr_dist_m = {1.0, 0.2};
  options.rotation_eps_rad = 1e-7;
  options.translation_eps_m = 1e-7;
  absl::StatusOr<IcpResult> result = Align(source, target, Eigen::Matrix4d::Identity(), options);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_TRUE(result->converged);
  EXPECT_GE(result->iterations, 2);  // at least one update per phase
  EXPECT_LT(RotationErrorRad(result->T_target_source, T), 1e-6);
}

TEST(RegistrationTest, InformationOfPointToPointHasCountTimesIdentityForTranslation) {
  // J = [-R [p]x, R] per correspondence: the translation block of J^T J is
  // sum R^T R = (inliers) I.
  const PointCloud target = MakeScene(300);
  const PointCloud source = target;
  IcpOptions options;
  options.method = RegistrationMethod::kPointToPoint;
  options.max_corr_dist_m = {0.1};
  absl::StatusOr<IcpResult> result = Align(source, target, Eigen::Matrix4d::Identity(), options);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->inliers, source.size());
  const Eigen::Matrix3d block = result->information.bottomRightCorner<3, 3>();
  EXPECT_TRUE(block.isApprox(double(source.size()) * Eigen::Matrix3d::Identity(), 1e-9));
  EXPECT_TRUE(result->information.isApprox(result->information.transpose()));
}

TEST(RegistrationTest, NonOverlappingCloudsAreNotConverged) {
  const PointCloud target = MakeScene(300);
  const PointCloud source = TransformPointCloud(target, MakeTransform({0, 0, 1}, 0, {100, 0, 0}));
  for (RegistrationMethod method : {RegistrationMethod::kPointToPoint,
                                    RegistrationMethod::kPointToPlane, RegistrationMethod::kGicp}) {
    IcpOptions options;
    options.method = method;
    absl::StatusOr<IcpResult> result = Align(source, target, Eigen::Matrix4d::Identity(), options);
    ASSERT_TRUE(result.ok()) << result.status();
    EXPECT_FALSE(result->converged);
    EXPECT_EQ(result->fitness, 0.0);
    EXPECT_TRUE(result->T_target_source.isIdentity());
  }
}

TEST(RegistrationTest, RejectsEmptyTooSmallAndNonFiniteClouds) {
  const PointCloud scene = MakeScene(100);
  PointCloud empty;
  IcpOptions options;
  EXPECT_FALSE(Align(empty, scene, Eigen::Matrix4d::Identity(), options).ok());
  EXPECT_FALSE(Align(scene, empty, Eigen::Matrix4d::Identity(), options).ok());
  PointCloud five;
  five.points.assign(scene.points.begin(), scene.points.begin() + 5);
  const absl::Status small = Align(five, scene, Eigen::Matrix4d::Identity(), options).status();
  EXPECT_NE(small.message().find("at least 6 points"), std::string::npos) << small;
  PointCloud bad = scene;
  bad.points[17].x() = std::numeric_limits<double>::quiet_NaN();
  const absl::Status nan = Align(bad, scene, Eigen::Matrix4d::Identity(), options).status();
  EXPECT_EQ(nan.message(), "source: point 17 is not finite");
}

TEST(RegistrationTest, RejectsNonRigidInitialGuessAndBadOptions) {
  const PointCloud scene = MakeScene(100);
  Eigen::Matrix4d scaled = Eigen::Matrix4d::Identity();
  scaled(0, 0) = 1.01;
  EXPECT_FALSE(Align(scene, scene, scaled, IcpOptions{}).ok());
  Eigen::Matrix4d mirror = Eigen::Matrix4d::Identity();
  mirror(2, 2) = -1;
  EXPECT_NE(CheckRigidTransform(mirror).message().find("determinant -1"), std::string::npos);
  IcpOptions bad;
  bad.max_corr_dist_m = {1.0, -2.0};
  EXPECT_FALSE(Align(scene, scene, Eigen::Matrix4d::Identity(), bad).ok());
  bad = IcpOptions{};
  bad.threads = 0;
  EXPECT_FALSE(Align(scene, scene, Eigen::Matrix4d::Identity(), bad).ok());
}

// The tree against brute force on clustered points (the scene) and on
// duplicates, for every leaf size that changes the tree's shape.
TEST(KdTreeTest, KnnAndBoundedNearestMatchBruteForce) {
  std::vector<Eigen::Vector3d> points = MakeScene(60).points;
  for (int i = 0; i < 20; ++i) points.push_back(points[size_t(i) * 7]);  // exact duplicates
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 7.0);
  for (size_t leaf : {1, 3, 8, 32, 64}) {
    const KdTree tree(points, leaf);
    ASSERT_EQ(tree.size(), points.size());
    std::vector<uint32_t> order = tree.leaf_order();
    std::sort(order.begin(), order.end());
    for (size_t i = 0; i < order.size(); ++i) ASSERT_EQ(order[i], i);  // a permutation
    for (int q = 0; q < 200; ++q) {
      const Eigen::Vector3d query(u(rng), u(rng), 0.5 * u(rng));
      ExpectKnnIsBruteForce(tree, points, query, 20, leaf);
      const auto [all, sorted] = BruteForceSquaredDistances(points, query);
      uint32_t idx[20];
      double sq[20];
      // KnnWithin's set, in no order, is Knn's: the same 20 distances.
      ASSERT_EQ(tree.KnnWithin(query, 20, std::numeric_limits<double>::infinity(), idx, sq), 20u);
      for (int j = 0; j < 20; ++j) EXPECT_DOUBLE_EQ(all[idx[j]], sq[j]);
      std::sort(sq, sq + 20);
      for (int j = 0; j < 20; ++j) EXPECT_DOUBLE_EQ(sq[j], sorted[size_t(j)]) << "leaf " << leaf;
      // A bound between the 5th and 6th distance leaves exactly 5.
      const double bound = 0.5 * (sorted[4] + sorted[5]);
      if (sorted[4] < sorted[5]) {
        EXPECT_EQ(tree.KnnWithin(query, 20, bound, idx, sq), 5u);
        std::sort(sq, sq + 5);
        for (int j = 0; j < 5; ++j) EXPECT_DOUBLE_EQ(sq[j], sorted[size_t(j)]) << "leaf " << leaf;
      }
      uint32_t nearest;
      double nearest_sq;
      ASSERT_TRUE(tree.NearestWithin(query, sorted[0] * 1.5 + 1e-12, &nearest, &nearest_sq));
      EXPECT_DOUBLE_EQ(nearest_sq, sorted[0]);
      EXPECT_FALSE(tree.NearestWithin(query, sorted[0] * 0.5, &nearest, &nearest_sq));
    }
  }
}

// Clouds the mean split handles badly: coordinates growing 1.5-fold (the
// mean sits near the top, so every split falls back to the median), one
// point a kilometre off, and 300 copies of one point (no split separates
// them). The tree builds at every leaf size and answers as brute force.
TEST(KdTreeTest, SkewedAndDuplicatedCloudsStayExact) {
  std::vector<std::vector<Eigen::Vector3d>> clouds(3);
  for (int i = 0; i < 200; ++i) clouds[0].emplace_back(std::pow(1.5, i % 60), 0.01 * i, 0);
  clouds[1] = MakeScene(60).points;
  clouds[1].emplace_back(1000.0, 0, 0);
  clouds[2].assign(300, Eigen::Vector3d(1, 2, 3));
  clouds[2].emplace_back(1, 2, 4);
  std::mt19937 rng(13);
  for (const std::vector<Eigen::Vector3d>& points : clouds) {
    for (size_t leaf : {1, 4, 32}) {
      const KdTree tree(points, leaf);
      ASSERT_EQ(tree.size(), points.size());
      std::uniform_int_distribution<size_t> pick(0, points.size() - 1);
      for (int q = 0; q < 40; ++q) {
        ExpectKnnIsBruteForce(tree, points, points[pick(rng)] + Eigen::Vector3d(0.3, -0.2, 0.1),
                              10, leaf);
      }
    }
  }
}

// The set's vector scan takes pairs of slots, the odd k's last slot
// alone, and k > 64 the scalar loop: every k of those shapes, on points
// with exact duplicates (ties at the k-th), is brute force's k nearest.
TEST(KdTreeTest, KnnWithinSetIsBruteForceForEveryK) {
  std::vector<Eigen::Vector3d> points = MakeScene(60).points;
  for (int i = 0; i < 40; ++i) points.push_back(points[size_t(i) * 5]);
  const KdTree tree(points);
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 7.0);
  for (size_t k : {1, 2, 3, 4, 5, 7, 20, 21, 63, 64, 65, 70}) {
    std::vector<uint32_t> idx(k);
    std::vector<double> sq(k);
    for (int q = 0; q < 60; ++q) {
      // Half the queries on a duplicated point, so the nearest tie.
      const Eigen::Vector3d query =
          q % 2 == 0 ? points[size_t(q) * 3] : Eigen::Vector3d(u(rng), u(rng), 0.5 * u(rng));
      const auto [all, sorted] = BruteForceSquaredDistances(points, query);
      ASSERT_EQ(tree.KnnWithin(query, k, std::numeric_limits<double>::infinity(), idx.data(),
                               sq.data()),
                k);
      for (size_t j = 0; j < k; ++j) EXPECT_EQ(all[idx[j]], sq[j]) << "k " << k;
      std::vector<uint32_t> distinct = idx;
      std::sort(distinct.begin(), distinct.end());
      EXPECT_EQ(std::unique(distinct.begin(), distinct.end()), distinct.end()) << "k " << k;
      std::sort(sq.begin(), sq.end());
      for (size_t j = 0; j < k; ++j) ASSERT_EQ(sq[j], sorted[j]) << "k " << k << " rank " << j;
    }
  }
}

// eps = 0 is the exact search, bit for bit; eps > 0 keeps Arya and
// Mount's guarantee: the i-th returned is within (1 + eps) of the true i-th
// (brute force), and its distance is exact for the point it names.
TEST(KdTreeTest, ApproxKnnIsExactAtZeroAndWithinOnePlusEps) {
  const std::vector<Eigen::Vector3d> points = MakeScene(60).points;
  const KdTree tree(points);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 7.0);
  const double inf = std::numeric_limits<double>::infinity();
  size_t differ = 0;
  for (int q = 0; q < 300; ++q) {
    const Eigen::Vector3d query(u(rng), u(rng), 0.5 * u(rng));
    const auto [all, sorted] = BruteForceSquaredDistances(points, query);
    uint32_t exact_idx[20], idx[20];
    double exact_sq[20], sq[20];
    ASSERT_EQ(tree.KnnWithin(query, 20, inf, exact_idx, exact_sq), 20u);
    ASSERT_EQ(tree.ApproxKnnWithin(query, 20, inf, 0.0, idx, sq), 20u);
    for (int j = 0; j < 20; ++j) {
      EXPECT_EQ(idx[j], exact_idx[j]);
      EXPECT_EQ(sq[j], exact_sq[j]);
    }
    for (double eps : {0.5, 2.0}) {
      ASSERT_EQ(tree.ApproxKnnWithin(query, 20, inf, eps, idx, sq), 20u);
      // A set in no order: the guarantee is on the sorted one.
      std::vector<std::pair<double, uint32_t>> found;
      for (int j = 0; j < 20; ++j) found.emplace_back(sq[j], idx[j]);
      std::sort(found.begin(), found.end());
      for (int j = 0; j < 20; ++j) sq[j] = found[size_t(j)].first, idx[j] = found[size_t(j)].second;
      for (int j = 0; j < 20; ++j) {
        EXPECT_DOUBLE_EQ(all[idx[j]], sq[j]);
        EXPECT_LE(std::sqrt(sq[j]), (1 + eps) * std::sqrt(sorted[size_t(j)]) * (1 + 1e-12));
        if (sq[j] != sorted[size_t(j)]) ++differ;
      }
    }
  }
  EXPECT_GT(differ, 0u);  // the pruning does prune on this cloud
}

// Each neighbourhood, however the search found it (a guessed bound that
// held, or the safe bound after a guess that fell short), is brute force's
// k nearest: the list's distances, its radius and the covariance. The
// clusters' densities differ 300-fold, so guesses made in one fall short
// in the next; the real scan is what the benchmark registers.
TEST(CovarianceTest, NeighbourhoodsAreBruteForceAcrossDensities) {
  std::mt19937 rng(31);
  std::vector<Eigen::Vector3d> clustered;
  for (double sigma : {0.01, 0.3, 3.0}) {
    std::normal_distribution<double> g(0, sigma);
    const Eigen::Vector3d centre = Eigen::Vector3d::Constant(4 * sigma);
    for (int i = 0; i < 700; ++i) {
      clustered.push_back(centre + Eigen::Vector3d(g(rng), g(rng), g(rng)));
    }
  }
  std::vector<std::vector<Eigen::Vector3d>> clouds = {clustered};
  if (std::filesystem::exists(::gtbench::testing::SharedDataPath("scans/small_gicp/source.ply"))) {
    absl::StatusOr<PointCloud> raw =
        ReadPointCloudFile(::gtbench::testing::SharedDataPath("scans/small_gicp/source.ply"));
    ASSERT_TRUE(raw.ok()) << raw.status();
    clouds.push_back(VoxelGridDownsample(*raw, 0.25)->points);
  }
  const size_t k = 20;
  for (const std::vector<Eigen::Vector3d>& points : clouds) {
    const KdTree tree(points);
    NeighbourTable table;
    const std::vector<Eigen::Matrix3d> cov =
        NeighbourhoodCovariances(points, tree, int(k), 1, 0.0, &table);
    ASSERT_EQ(table.k, k);
    size_t compared = 0;
    for (size_t i = 0; i < points.size(); ++i) {
      std::vector<std::pair<double, uint32_t>> all;
      for (size_t j = 0; j < points.size(); ++j) {
        all.emplace_back((points[j] - points[i]).squaredNorm(), uint32_t(j));
      }
      std::partial_sort(all.begin(), all.begin() + k + 1, all.end());
      std::vector<double> listed;
      for (size_t c = 0; c < k; ++c) {
        listed.push_back((points[table.indices[i * k + c]] - points[i]).squaredNorm());
      }
      std::sort(listed.begin(), listed.end());
      for (size_t c = 0; c < k; ++c) {
        ASSERT_DOUBLE_EQ(listed[c], all[c].first) << i << " rank " << c;
      }
      ASSERT_DOUBLE_EQ(table.radius_sq[i], all[k - 1].first) << i;
      if (!(all[k - 1].first < all[k].first)) continue;  // a tie at the k-th: either set is right
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (size_t c = 0; c < k; ++c) mean += points[all[c].second] - points[i];
      mean /= double(k);
      Eigen::Matrix3d expected = Eigen::Matrix3d::Zero();
      for (size_t c = 0; c < k; ++c) {
        const Eigen::Vector3d d = points[all[c].second] - points[i] - mean;
        expected += d * d.transpose();
      }
      expected /= double(k);
      ASSERT_LE((cov[i] - expected).cwiseAbs().maxCoeff(), 1e-9 * expected.norm() + 1e-15) << i;
      ++compared;
    }
    EXPECT_GT(compared, points.size() * 9 / 10);
  }
}

// On a real scan (small_gicp's source, 0.25 m voxels, as the benchmark
// uses it): with eps = 1 the covariances' smallest-eigenvalue direction
// (the GICP disc's normal) moves, which is why eps is 0 by default.
// Measured: median 2.2 deg, 95th percentile 38 deg; the bounds (5, 60) state
// that and leave some margin.
TEST(CovarianceTest, ApproximateNeighboursKeepTheDiscs) {
  GTB_REQUIRE_SHARED_DATA("scans/small_gicp/source.ply");
  absl::StatusOr<PointCloud> raw =
      ReadPointCloudFile(::gtbench::testing::SharedDataPath("scans/small_gicp/source.ply"));
  ASSERT_TRUE(raw.ok()) << raw.status();
  absl::StatusOr<PointCloud> cloud = VoxelGridDownsample(*raw, 0.25);
  ASSERT_TRUE(cloud.ok());
  const KdTree tree(cloud->points);
  const std::vector<Eigen::Matrix3d> exact =
      NeighbourhoodCovariances(cloud->points, tree, 20, 1, 0.0);
  const std::vector<Eigen::Matrix3d> approx =
      NeighbourhoodCovariances(cloud->points, tree, 20, 1, 1.0);
  PointCloud through_options = *cloud;
  NormalOptions options;
  ASSERT_TRUE(EstimateCovariances(&through_options, options).ok());
  std::vector<double> angles_deg;
  for (size_t i = 0; i < exact.size(); ++i) {
    ASSERT_EQ(through_options.covariances[i], exact[i]);  // eps 0 is the default
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> a(exact[i]), b(approx[i]);
    const double c = std::min(1.0, std::fabs(a.eigenvectors().col(0).dot(b.eigenvectors().col(0))));
    angles_deg.push_back(std::acos(c) * 180 / M_PI);
  }
  std::sort(angles_deg.begin(), angles_deg.end());
  const double median = angles_deg[angles_deg.size() / 2];
  const double p95 = angles_deg[angles_deg.size() * 95 / 100];
  std::printf("eps 1 normal change: median %.3f deg, 95th percentile %.3f deg\n", median, p95);
  EXPECT_LT(median, 5.0);
  EXPECT_LT(p95, 60.0);
  EXPECT_GT(angles_deg.back(), 0.0);  // eps 1 does change some neighbourhoods
  NormalOptions bad;
  bad.knn_eps = -1;
  EXPECT_FALSE(EstimateCovariances(&through_options, bad).ok());
  bad.knn_eps = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(EstimateCovariances(&through_options, bad).ok());
  IcpOptions icp;
  icp.covariance_knn_eps = -0.5;
  EXPECT_FALSE(Align(*cloud, *cloud, Eigen::Matrix4d::Identity(), icp).ok());
}

TEST(KdTreeTest, SmallAndEmptySets) {
  const KdTree empty(std::vector<Eigen::Vector3d>{});
  uint32_t idx[4];
  double sq[4];
  EXPECT_EQ(empty.Knn(Eigen::Vector3d::Zero(), 4, idx, sq), 0u);
  EXPECT_FALSE(empty.NearestWithin(Eigen::Vector3d::Zero(), 1e9, idx, sq));
  const KdTree two({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0)});
  ASSERT_EQ(two.Knn(Eigen::Vector3d(0.9, 0, 0), 4, idx, sq), 2u);  // fewer than k
  EXPECT_EQ(idx[0], 1u);
  EXPECT_NEAR(sq[1], 0.81, 1e-12);
}

// Covariances given on the clouds (computed once, e.g. for a scan that is
// a target now and a source later) give the answer of computing them
// inside Align.
TEST(RegistrationTest, CachedCovariancesGiveTheSameResult) {
  const PointCloud target = MakeScene(800, 1);
  const Eigen::Matrix4d T = MakeTransform({0.3, 0.2, 1}, 5.0 * M_PI / 180, {0.2, -0.1, 0.05});
  const PointCloud source = TransformPointCloud(MakeScene(800, 2), T.inverse());
  IcpOptions options;
  options.method = RegistrationMethod::kGicp;
  options.max_corr_dist_m = CoarseToFineDistances(0.25, 3);
  absl::StatusOr<IcpResult> inside = Align(source, target, Eigen::Matrix4d::Identity(), options);
  ASSERT_TRUE(inside.ok()) << inside.status();
  PointCloud source_cached = source, target_cached = target;
  NormalOptions normals;
  normals.k = options.neighbours;
  ASSERT_TRUE(EstimateCovariances(&source_cached, normals).ok());
  ASSERT_TRUE(EstimateCovariances(&target_cached, normals).ok());
  absl::StatusOr<IcpResult> cached =
      Align(source_cached, target_cached, Eigen::Matrix4d::Identity(), options);
  ASSERT_TRUE(cached.ok()) << cached.status();
  EXPECT_TRUE(inside->converged);
  EXPECT_EQ(cached->iterations, inside->iterations);
  EXPECT_LT((cached->T_target_source - inside->T_target_source).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(RotationErrorRad(inside->T_target_source, T), 0.1 * M_PI / 180);
  // Two threads split the sums differently, nothing more.
  options.threads = 2;
  absl::StatusOr<IcpResult> two = Align(source, target, Eigen::Matrix4d::Identity(), options);
  ASSERT_TRUE(two.ok());
  EXPECT_LT((two->T_target_source - inside->T_target_source).cwiseAbs().maxCoeff(), 1e-9);
}

// The list's answer, whenever it claims one, is the true nearest point
// (brute force over the whole cloud), for queries up to 0.5 m off a real
// scan's points with the previous match anywhere in its neighbourhood;
// and it claims one often enough to matter.
TEST(NeighbourTableTest, ListAnswersAreTheBruteForceNearest) {
  GTB_REQUIRE_SHARED_DATA("scans/small_gicp/source.ply");
  absl::StatusOr<PointCloud> raw =
      ReadPointCloudFile(::gtbench::testing::SharedDataPath("scans/small_gicp/source.ply"));
  ASSERT_TRUE(raw.ok()) << raw.status();
  const PointCloud cloud = *VoxelGridDownsample(*raw, 0.25);
  const KdTree tree(cloud.points);
  NeighbourTable table;
  NeighbourhoodCovariances(cloud.points, tree, 20, 1, 0.0, &table);
  ASSERT_EQ(table.k, 20u);
  std::mt19937 rng(7);
  std::uniform_int_distribution<size_t> pick(0, cloud.size() - 1);
  std::uniform_int_distribution<size_t> slot(0, table.k - 1);
  std::normal_distribution<double> noise(0, 0.2);
  int answered = 0;
  const int queries = 4000;
  for (int n = 0; n < queries; ++n) {
    const size_t near = pick(rng);
    const Eigen::Vector3d q = cloud.points[near] + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    uint32_t j = table.indices[near * table.k + slot(rng)];  // a previous match nearby
    double best = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& p : cloud.points) best = std::min(best, (q - p).squaredNorm());
    double sq = -1;
    if (!NearestFromList(table, cloud.points, q, (q - cloud.points[j]).squaredNorm(), &j, &sq)) {
      continue;
    }
    ++answered;
    ASSERT_EQ(sq, best) << n;
    ASSERT_EQ((q - cloud.points[j]).squaredNorm(), best) << n;
  }
  std::printf("answered from the list: %d of %d\n", answered, queries);
  EXPECT_GT(answered, queries / 4);
  // No list, or one that proves nothing: the caller searches.
  table.radius_sq.assign(cloud.size(), -1);
  uint32_t j = 0;
  double sq;
  EXPECT_FALSE(NearestFromList(table, cloud.points, cloud.points[0], 0.0, &j, &sq));
}

// After the first iteration most correspondences come from the target's
// k-NN lists (kept from its covariances), each proved exact by the
// triangle inequality; with covariances given there are no lists and the
// tree answers every search. On a real LiDAR pair, from a start 3 deg and
// 0.5 m off, both paths must take the same steps to the same answer.
TEST(RegistrationTest, NeighbourListCorrespondencesEqualTheTreeSearch) {
  GTB_REQUIRE_SHARED_DATA("scans/small_gicp/source.ply");
  auto load = [](const char* name) {
    absl::StatusOr<PointCloud> raw =
        ReadPointCloudFile(::gtbench::testing::SharedDataPath(name));
    EXPECT_TRUE(raw.ok()) << raw.status();
    return *VoxelGridDownsample(*raw, 0.25);
  };
  const PointCloud source = load("scans/small_gicp/source.ply");
  const PointCloud target = load("scans/small_gicp/target.ply");
  IcpOptions options;
  options.method = RegistrationMethod::kGicp;
  options.max_corr_dist_m = {1.0};
  const Eigen::Matrix4d init = MakeTransform({0.2, 0.3, 1}, 3.0 * M_PI / 180, {0.5, -0.2, 0.1});
  absl::StatusOr<IcpResult> lists = Align(source, target, init, options);
  ASSERT_TRUE(lists.ok()) << lists.status();
  PointCloud target_cached = target;
  NormalOptions normals;
  normals.k = options.neighbours;
  ASSERT_TRUE(EstimateCovariances(&target_cached, normals).ok());
  absl::StatusOr<IcpResult> tree = Align(source, target_cached, init, options);
  ASSERT_TRUE(tree.ok()) << tree.status();
  EXPECT_TRUE(lists->converged);
  EXPECT_GT(lists->iterations, 2);
  EXPECT_EQ(lists->iterations, tree->iterations);
  EXPECT_EQ(lists->inliers, tree->inliers);
  EXPECT_EQ(lists->fitness, tree->fitness);
  EXPECT_LT((lists->T_target_source - tree->T_target_source).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(lists->final_error, tree->final_error, 1e-9 * tree->final_error);
}

TEST(RegistrationTest, CoarseToFineDistancesHalveDownToTheFinest) {
  EXPECT_EQ(CoarseToFineDistances(0.5), (std::vector<double>{8.0, 4.0, 2.0, 1.0, 0.5}));
  EXPECT_EQ(CoarseToFineDistances(2.0, 1), (std::vector<double>{2.0}));
  EXPECT_EQ(CoarseToFineDistances(1.0, 0).size(), 1u);   // clamped
  EXPECT_EQ(CoarseToFineDistances(1.0, 99).size(), 16u);
}

TEST(RegistrationTest, GicpRejectsTooFewNeighboursForCovariances) {
  const PointCloud scene = MakeScene(100);
  IcpOptions options;
  options.neighbours = 2;
  const absl::Status status = Align(scene, scene, Eigen::Matrix4d::Identity(), options).status();
  EXPECT_NE(status.message().find("neighbours >= 3"), std::string::npos) << status;
}

}  // namespace
}  // namespace gtbench::registration
