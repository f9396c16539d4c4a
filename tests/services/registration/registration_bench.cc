// gtbench-registration-bench: our ICP, point-to-plane and GICP against
// PCL 1.13's same method on the same voxel-filtered points, same start and
// same stopping rule (64 iterations, 0.1 deg / 1 mm update), on the real
// pairs of ../shared/data/scans. First prints the error against each pair's
// known transform, then (with --robustness) success rates from perturbed
// starts, then runs the Google Benchmark timings. --covariance_eps=X sets
// IcpOptions::covariance_knn_eps for our GICP (to measure it).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>

#include "common/pointcloud/formats.h"
#include "services/registration/filters.h"
#include "services/registration/registration.h"
#include "tests/services/registration/synthetic_scene.h"

namespace gtbench::registration {
namespace {

using testing::RotationErrorRad;
using testing::TranslationErrorM;

constexpr double kDeg = M_PI / 180.0;
const std::string kData = std::string(GTBENCH_SHARED_DATA_DIR) + "/scans/";

struct Pair {
  std::string name;
  PointCloud source, target;  // with normals (for point-to-plane) computed once
  Eigen::Matrix4d init = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d truth = Eigen::Matrix4d::Identity();
  bool has_truth = false;
  double max_corr_m = 1.0;
  pcl::PointCloud<pcl::PointXYZ>::Ptr pcl_source, pcl_target;
  pcl::PointCloud<pcl::PointNormal>::Ptr pcl_source_n, pcl_target_n;
};

Eigen::Matrix4d Rows(std::initializer_list<double> v) {
  Eigen::Matrix4d T;
  auto it = v.begin();
  for (int r = 0; r < 4; ++r) for (int c = 0; c < 4; ++c) T(r, c) = *it++;
  return T;
}

PointCloud LoadCloud(const std::string& file, double voxel) {
  absl::StatusOr<PointCloud> cloud = ReadPointCloudFile(kData + file);
  if (!cloud.ok()) {
    std::fprintf(stderr, "%s\n", std::string(cloud.status().message()).c_str());
    std::exit(1);
  }
  cloud->normals.clear();
  PointCloud out = voxel > 0 ? *VoxelGridDownsample(*cloud, voxel) : *cloud;
  for (Eigen::Vector3d& p : out.points) p = p.cast<float>().cast<double>();
  NormalOptions normals;
  (void)EstimateNormalsAndCovariances(&out, normals);
  for (Eigen::Vector3d& n : out.normals) n = n.cast<float>().cast<double>();
  out.covariances.clear();  // each method estimates its own, inside the timing
  return out;
}

void ToPcl(Pair* pair) {
  pair->pcl_source.reset(new pcl::PointCloud<pcl::PointXYZ>);
  pair->pcl_target.reset(new pcl::PointCloud<pcl::PointXYZ>);
  pair->pcl_source_n.reset(new pcl::PointCloud<pcl::PointNormal>);
  pair->pcl_target_n.reset(new pcl::PointCloud<pcl::PointNormal>);
  for (auto [cloud, xyz, pn] : {std::tuple{&pair->source, pair->pcl_source, pair->pcl_source_n},
                                std::tuple{&pair->target, pair->pcl_target, pair->pcl_target_n}}) {
    for (size_t i = 0; i < cloud->size(); ++i) {
      const Eigen::Vector3f p = cloud->points[i].cast<float>();
      xyz->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
      pcl::PointNormal q;
      q.getVector3fMap() = p;
      q.getNormalVector3fMap() = cloud->normals[i].cast<float>();
      pn->push_back(q);
    }
  }
}

std::vector<Pair>& Pairs() {
  static std::vector<Pair> pairs = [] {
    std::vector<Pair> out;
    Pair small;
    small.name = "small_gicp";
    small.source = LoadCloud("small_gicp/source.ply", 0.25);
    small.target = LoadCloud("small_gicp/target.ply", 0.25);
    small.truth = Rows({0.999925, 0.0121483, -0.00177009, 0.488882, -0.0121523, 0.999924,
                        -0.00228657, 0.121214, 0.00174218, 0.00230791, 0.999996, -0.0253342, 0,
                        0, 0, 1});
    small.has_truth = true;
    out.push_back(std::move(small));
    Pair car;
    car.name = "car400_401";
    car.source = LoadCloud("libpointmatcher/car_cloud401.csv", 0.25);
    car.target = LoadCloud("libpointmatcher/car_cloud400.csv", 0.25);
    car.truth = Rows({0.981715, 0.169605, -0.0864239, 0.0614127, -0.152902, 0.973034, 0.172703,
                      0.191433, 0.113385, -0.15633, 0.981175, -0.0338571, 0, 0, 0, 1});
    car.has_truth = true;
    out.push_back(std::move(car));
    Pair bunny;
    bunny.name = "bun0_bun4";
    bunny.source = LoadCloud("pcl_test/bun0.pcd", 0);
    bunny.target = LoadCloud("pcl_test/bun4.pcd", 0);
    bunny.truth = Rows({0.825336, 0, -0.564642, 0.037267, 0, 1, 0, 0, 0.564642, 0, 0.825336,
                        0.038325, 0, 0, 0, 1});
    bunny.has_truth = true;
    // Identity is 34 deg off (ICP's local minimum); start 10 deg off instead.
    bunny.init = testing::MakeTransform({0.3, 1, 0.2}, 10 * kDeg, {0.005, -0.005, 0.005}) *
                 bunny.truth;
    bunny.max_corr_m = 0.02;
    out.push_back(std::move(bunny));
    Pair room;
    room.name = "room_scans";
    room.source = LoadCloud("pcl_data_tutorials/room_scan2.pcd", 0.2);
    room.target = LoadCloud("pcl_data_tutorials/room_scan1.pcd", 0.2);
    room.init = testing::MakeTransform({0, 0, 1}, 0.6931, {1.79387, 0.720047, 0});
    room.max_corr_m = 0.5;
    out.push_back(std::move(room));
    for (Pair& p : out) ToPcl(&p);
    return out;
  }();
  return pairs;
}

// --covariance_eps=X overrides IcpOptions::covariance_knn_eps (to measure it).
double g_covariance_eps = -1;

const char* kMethodNames[] = {"icp", "plane", "gicp"};

IcpOptions OurOptions(const Pair& pair, int method, int threads) {
  IcpOptions o;
  o.method = RegistrationMethod(method);
  o.max_corr_dist_m = {pair.max_corr_m};
  o.max_iterations = 64;
  o.rotation_eps_rad = 0.1 * kDeg;
  o.translation_eps_m = 1e-3;
  o.threads = threads;
  if (g_covariance_eps >= 0) o.covariance_knn_eps = g_covariance_eps;
  return o;
}

Eigen::Matrix4d RunOurs(const Pair& pair, int method, int threads, const Eigen::Matrix4d& init,
                        double max_corr, bool schedule = false) {
  IcpOptions o = OurOptions(pair, method, threads);
  o.max_corr_dist_m = {max_corr};
  // Coarse to fine: a wider basin first, the same final distance.
  if (schedule) o.max_corr_dist_m = CoarseToFineDistances(max_corr);
  PointCloud source = pair.source, target = pair.target;
  if (method != 1) source.normals.clear(), target.normals.clear();
  absl::StatusOr<IcpResult> r = Align(source, target, init, o);
  return r.ok() ? r->T_target_source : init;
}

// PCL's stopping rule set to ours: translation increment^2 < 1e-6 m^2,
// rotation increment cos > cos(0.1 deg); GICP's own epsilons likewise.
Eigen::Matrix4d RunPcl(const Pair& pair, int method, const Eigen::Matrix4d& init, double max_corr) {
  const Eigen::Matrix4f guess = init.cast<float>();
  if (method == 0) {
    pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
    icp.setInputSource(pair.pcl_source);
    icp.setInputTarget(pair.pcl_target);
    icp.setMaxCorrespondenceDistance(max_corr);
    icp.setMaximumIterations(64);
    icp.setTransformationEpsilon(1e-6);
    icp.setTransformationRotationEpsilon(1 - std::cos(0.1 * kDeg));
    icp.setEuclideanFitnessEpsilon(1e-12);
    pcl::PointCloud<pcl::PointXYZ> out;
    icp.align(out, guess);
    return icp.getFinalTransformation().cast<double>();
  }
  if (method == 1) {
    pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> icp;
    icp.setInputSource(pair.pcl_source_n);
    icp.setInputTarget(pair.pcl_target_n);
    icp.setMaxCorrespondenceDistance(max_corr);
    icp.setMaximumIterations(64);
    icp.setTransformationEpsilon(1e-6);
    icp.setTransformationRotationEpsilon(1 - std::cos(0.1 * kDeg));
    icp.setEuclideanFitnessEpsilon(1e-12);
    pcl::PointCloud<pcl::PointNormal> out;
    icp.align(out, guess);
    return icp.getFinalTransformation().cast<double>();
  }
  pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
  gicp.setInputSource(pair.pcl_source);
  gicp.setInputTarget(pair.pcl_target);
  gicp.setMaxCorrespondenceDistance(max_corr);
  gicp.setCorrespondenceRandomness(20);
  gicp.setMaximumIterations(64);
  gicp.setTransformationEpsilon(1e-3);
  gicp.setRotationEpsilon(0.1 * kDeg);
  gicp.setEuclideanFitnessEpsilon(1e-12);
  pcl::PointCloud<pcl::PointXYZ> out;
  gicp.align(out, guess);
  return gicp.getFinalTransformation().cast<double>();
}

void BM_Register(benchmark::State& state, int pair_index, int method, int threads /*0: PCL*/) {
  const Pair& pair = Pairs()[pair_index];
  Eigen::Matrix4d T;
  for (auto _ : state) {
    T = threads == 0 ? RunPcl(pair, method, pair.init, pair.max_corr_m)
                     : RunOurs(pair, method, threads, pair.init, pair.max_corr_m);
    benchmark::DoNotOptimize(T);
  }
  if (pair.has_truth) {
    state.counters["rot_err_deg"] = RotationErrorRad(T, pair.truth) / kDeg;
    state.counters["trans_err_m"] = TranslationErrorM(T, pair.truth);
  }
  state.counters["points"] = double(pair.source.size());
}

// Starts drawn around the truth: rotation about a random axis by an angle
// in the bin, translation of a random direction with a length in the bin
// (a fraction of the scene's bounding-box diagonal).
void RobustnessSweep(int trials) {
  struct Bin {
    const char* name;
    double deg_lo, deg_hi, frac_lo, frac_hi;
  };
  const Bin bins[] = {{"easy", 0, 15, 0.0, 0.05}, {"medium", 15, 30, 0.05, 0.1},
                      {"hard", 30, 45, 0.1, 0.2}};
  std::printf("\nrobustness (GICP, %d starts per bin; success: < 2.5 deg and < 2%% of the "
              "scene diagonal from the known transform)\n",
              trials);
  std::printf("%-12s %-8s %10s %10s %16s\n", "pair", "bin", "ours", "pcl", "ours_16-8-4-2-1x");
  for (int pi : {2, 1}) {
    const Pair& pair = Pairs()[pi];
    Eigen::Vector3d lo = pair.target.points[0], hi = lo;
    for (const auto& p : pair.target.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const double diag = (hi - lo).norm();
    // A wide basin: a third of the scene for the bunny, 2 m for LiDAR.
    const double max_corr = pi == 2 ? 0.05 : 2.0;
    std::mt19937 rng(1234);
    std::uniform_real_distribution<double> u(0, 1);
    std::normal_distribution<double> g(0, 1);
    for (const Bin& bin : bins) {
      int ok_ours = 0, ok_pcl = 0, ok_sched = 0;
      for (int k = 0; k < trials; ++k) {
        const Eigen::Vector3d axis(g(rng), g(rng), g(rng));
        const Eigen::Vector3d dir = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
        const double deg = bin.deg_lo + (bin.deg_hi - bin.deg_lo) * u(rng);
        const double len = diag * (bin.frac_lo + (bin.frac_hi - bin.frac_lo) * u(rng));
        const Eigen::Matrix4d init = testing::MakeTransform(axis, deg * kDeg, len * dir) * pair.truth;
        auto success = [&](const Eigen::Matrix4d& T) {
          return RotationErrorRad(T, pair.truth) < 2.5 * kDeg &&
                 TranslationErrorM(T, pair.truth) < 0.02 * diag;
        };
        ok_ours += success(RunOurs(pair, 2, 2, init, max_corr));
        ok_pcl += success(RunPcl(pair, 2, init, max_corr));
        ok_sched += success(RunOurs(pair, 2, 2, init, max_corr, true));
      }
      std::printf("%-12s %-8s %6d/%-3d %6d/%-3d %12d/%-3d\n", pair.name.c_str(), bin.name, ok_ours,
                  trials, ok_pcl, trials, ok_sched, trials);
    }
  }
}

void PrintErrors() {
  std::printf("error against the known transform (same start, same stopping rule)\n");
  std::printf("%-12s %-6s %7s %12s %12s %12s %12s\n", "pair", "method", "points", "ours_deg",
              "ours_m", "pcl_deg", "pcl_m");
  for (size_t pi = 0; pi < Pairs().size(); ++pi) {
    const Pair& pair = Pairs()[pi];
    for (int m = 0; m < 3; ++m) {
      const Eigen::Matrix4d ours = RunOurs(pair, m, 1, pair.init, pair.max_corr_m);
      const Eigen::Matrix4d theirs = RunPcl(pair, m, pair.init, pair.max_corr_m);
      const Eigen::Matrix4d& ref = pair.has_truth ? pair.truth : theirs;
      std::printf("%-12s %-6s %7zu %12.4f %12.5f %12.4f %12.5f%s\n", pair.name.c_str(),
                  kMethodNames[m], pair.source.size(), RotationErrorRad(ours, ref) / kDeg,
                  TranslationErrorM(ours, ref), RotationErrorRad(theirs, ref) / kDeg,
                  TranslationErrorM(theirs, ref), pair.has_truth ? "" : "  (no truth: vs PCL)");
    }
  }
}

}  // namespace
}  // namespace gtbench::registration

int main(int argc, char** argv) {
  using namespace gtbench::registration;
  bool robustness = false;
  int trials = 20;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--robustness") == 0) {
      robustness = true;
    } else if (std::strncmp(argv[i], "--covariance_eps=", 17) == 0) {
      g_covariance_eps = std::atof(argv[i] + 17);
    } else if (std::strncmp(argv[i], "--trials=", 9) == 0) {
      trials = std::atoi(argv[i] + 9);
    } else {
      rest.push_back(argv[i]);
    }
  }
  PrintErrors();
  if (robustness) RobustnessSweep(trials);
  for (size_t pi = 0; pi < Pairs().size(); ++pi) {
    for (int m = 0; m < 3; ++m) {
      for (int threads : {1, 2, 0}) {
        const std::string name = Pairs()[pi].name + "/" + kMethodNames[m] + "/" +
                                 (threads == 0 ? "pcl" : "ours_t" + std::to_string(threads));
        benchmark::RegisterBenchmark(name.c_str(), BM_Register, int(pi), m, threads)
            ->Unit(benchmark::kMillisecond)
            ->MinTime(0.2);
      }
    }
  }
  int n = int(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
