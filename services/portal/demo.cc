#include "services/portal/demo.h"

#include <cmath>
#include <fstream>
#include <numbers>

#include "common/strings/str_cat.h"
#include "common/status/status_macros.h"
#include "common/time/clock.h"
#include "common/trajectory/formats.h"
#include "common/trajectory/pose_covariances.h"

namespace gtbench {
namespace {

// A ground vehicle path at 10 Hz: `figure8` crosses itself, `loop` does not.
Trajectory MakeGroundTruth(bool figure8, size_t n) {
  Trajectory t;
  t.Reserve(n, true);
  const int64_t start_ns = int64_t{1'700'000'000} * 1'000'000'000;
  for (size_t i = 0; i < n; ++i) {
    const double s = 2 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n);
    const Eigen::Vector3d p = figure8 ? Eigen::Vector3d(20 * std::sin(s), 10 * std::sin(2 * s), 0.5)
                                      : Eigen::Vector3d(25 * std::cos(s), 15 * std::sin(s),
                                                        0.3 * std::sin(3 * s));
    const Eigen::Vector3d v = figure8 ? Eigen::Vector3d(20 * std::cos(s), 20 * std::cos(2 * s), 0)
                                      : Eigen::Vector3d(-25 * std::sin(s), 15 * std::cos(s), 0);
    const double yaw = std::atan2(v.y(), v.x());
    t.stamps_ns.push_back(start_ns + static_cast<int64_t>(i) * 100'000'000);
    t.positions.push_back(p);
    t.rotations.push_back(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  }
  return t;
}

// A drifting estimate: heading error grows linearly, plus deterministic
// pseudo-noise, in an arbitrary start frame.
Trajectory MakeEstimate(const Trajectory& gt, double drift_rad_per_pose, uint32_t seed) {
  Trajectory est = gt;
  uint32_t state = seed;
  auto noise = [&state] {
    state = state * 1664525u + 1013904223u;
    return (static_cast<double>(state >> 8) / double(1 << 24) - 0.5) * 0.04;
  };
  Eigen::Vector3d drifted = gt.positions[0];
  for (size_t i = 1; i < gt.size(); ++i) {
    const Eigen::Matrix3d drift =
        Eigen::AngleAxisd(drift_rad_per_pose * static_cast<double>(i), Eigen::Vector3d::UnitZ())
            .toRotationMatrix();
    drifted += drift * (gt.positions[i] - gt.positions[i - 1]);
    est.positions[i] = drifted + Eigen::Vector3d(noise(), noise(), noise() * 0.2);
    est.rotations[i] = drift * gt.rotations[i];
  }
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (size_t i = 0; i < est.size(); ++i) {
    est.positions[i] = R * est.positions[i] + Eigen::Vector3d(5, -3, 0);
    est.rotations[i] = R * est.rotations[i];
  }
  return est;
}

// What a fusion smoother reports for a mocap-plus-odometry GT: 6-D blocks
// over (rho, phi), position sigma 3 cm growing to 8 cm mid-way between two
// fixes (every 300 poses), heading sigma 0.3 degrees. Enough to make methods
// a few centimetres apart indistinguishable, as the demo leaderboard shows.
PoseCovariances MakeGroundTruthCovariances(size_t n) {
  PoseCovariances c;
  c.dim = 6;
  c.values.assign(n * 36, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const double gap = std::sin(std::numbers::pi * static_cast<double>(i % 300) / 300.0);
    const double position_m = 0.03 + 0.05 * gap;
    const double angle_rad = 0.3 * std::numbers::pi / 180;
    double* block = c.values.data() + i * 36;
    for (int k = 0; k < 3; ++k) block[k * 7] = position_m * position_m;
    for (int k = 3; k < 6; ++k) block[k * 7] = angle_rad * angle_rad;
  }
  return c;
}

MetricDefinition Metric(std::string name, MetricKind kind, AlignmentMode mode, double delta,
                        DeltaUnit unit, PoseRelation relation) {
  MetricDefinition m;
  m.name = std::move(name);
  m.spec.metric = kind;
  m.spec.relation = relation;
  m.spec.alignment.mode = mode;
  m.spec.rpe.delta = delta;
  m.spec.rpe.delta_unit = unit;
  return m;
}

}  // namespace

absl::Status SeedDemo(ScoringStore& store, const Principal& curator,
                      const std::filesystem::path& dir) {
  if (store.GetBenchmark(kDemoBenchmarkId).ok()) return absl::OkStatus();
  Benchmark b;
  b.id = kDemoBenchmarkId;
  b.display_name = "gtbench demo";
  b.description =
      "Generated 10 Hz ground-vehicle paths. 'loop' is public, 'figure8' hidden. Submit "
      "the *_est.tum files from the demo folder, or your own.";
  b.metrics = {
      Metric("ape_trans_se3", MetricKind::kApe, AlignmentMode::kSe3, 1, DeltaUnit::kFrames,
             PoseRelation::kTranslation),
      Metric("rpe_trans_10m", MetricKind::kRpe, AlignmentMode::kNone, 10, DeltaUnit::kMeters,
             PoseRelation::kTranslation),
      Metric("rpe_rot_deg_10m", MetricKind::kRpe, AlignmentMode::kNone, 10, DeltaUnit::kMeters,
             PoseRelation::kAngleDeg),
  };
  b.primary_metric = "ape_trans_se3";
  b.create_time_ns = NowNs();
  GTB_RETURN_IF_ERROR(store.CreateBenchmark(b));

  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  std::vector<std::pair<std::string, Trajectory>> baseline, close_a, close_b;
  for (const bool figure8 : {false, true}) {
    const std::string id = figure8 ? "figure8" : "loop";
    const Trajectory gt = MakeGroundTruth(figure8, figure8 ? 1500 : 1200);
    Sequence s;
    s.benchmark_id = b.id;
    s.id = id;
    s.description = figure8 ? "hidden figure eight, 150 s" : "public loop, 120 s";
    s.hidden = figure8;
    s.create_time_ns = NowNs();
    const PoseCovariances covariances = MakeGroundTruthCovariances(gt.size());
    GTB_RETURN_IF_ERROR(store.CreateSequence(s, gt, covariances).status());
    if (!figure8) {
      GTB_RETURN_IF_ERROR(WriteTrajectoryFile((dir / (id + "_gt.tum")).string(), gt,
                                              TrajectoryFormat::kTum));
      std::ofstream cov(dir / (id + "_gt.cov.csv"), std::ios::binary | std::ios::trunc);
      cov << FormatCovarianceCsv(gt.stamps_ns, covariances);
      if (!cov.flush()) {
        return absl::InternalError(StrCat("cannot write ", (dir / (id + "_gt.cov.csv")).string()));
      }
    }
    GTB_RETURN_IF_ERROR(WriteTrajectoryFile((dir / (id + "_est.tum")).string(),
                                            MakeEstimate(gt, 2e-5, figure8 ? 11 : 7),
                                            TrajectoryFormat::kTum));
    baseline.emplace_back(id, MakeEstimate(gt, 8e-5, figure8 ? 5 : 3));
    close_a.emplace_back(id, MakeEstimate(gt, 1.0e-5, figure8 ? 21 : 23));
    close_b.emplace_back(id, MakeEstimate(gt, 1.1e-5, figure8 ? 22 : 24));
  }
  Submission s;
  s.benchmark_id = b.id;
  s.submitter_id = curator.id;
  s.method_name = "dead-reckoning-baseline";
  s.description = "wheel odometry with a heading drift, for comparison";
  s.baseline = true;
  GTB_RETURN_IF_ERROR(store.CreateSubmission(s, baseline, 0, 0, NowNs()).status());
  // Two references whose scores differ by less than the GT's uncertainty:
  // the leaderboard ranks them but marks them tied.
  s.method_name = "lidar-odometry-a";
  s.description = "reference: LiDAR odometry, small heading drift";
  GTB_RETURN_IF_ERROR(store.CreateSubmission(s, close_a, 0, 0, NowNs()).status());
  s.method_name = "lidar-odometry-b";
  s.description = "reference: the same pipeline, slightly more drift";
  return store.CreateSubmission(s, close_b, 0, 0, NowNs()).status();
}

}  // namespace gtbench
