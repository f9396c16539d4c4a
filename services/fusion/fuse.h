// Fusion of independent GT sources into one smoothed trajectory with
// per-pose covariance: time alignment, an EKF + RTS smoother on the manifold
// (planar or 3D), chi-square gating with a second pass re-gated against the
// smoothed estimate, and the report curators judge the GT by.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/geometry/se3.h"
#include "services/fusion/motion_models.h"
#include "services/fusion/sources.h"
#include "services/fusion/time_alignment.h"
#include "services/fusion/validation.h"

namespace gtbench::fusion {

struct FuseSettings {
  bool planar = true;             // SE(2) + (v, omega); else SE(3) + twist
  double gate_probability = 0.99;  // a row whose innovation is beyond this chi^2 quantile is gated
  bool regate_with_smoothed = true;
  // Re-gating also looks at runs: a source's rows within regate_window_s of
  // a row, each passing on its own, can still be jointly off (a wheel slip:
  // 15 % on one wheel is ~1.5 sigma of the slip allowance per reading, yet
  // fitted as it is it biased the wheel scale by 0.3 % over the whole run).
  // A run whose mean d^2 / dof is above regate_window_ratio times the
  // source's typical one is rejected for pass 2. 0 s: single rows only.
  // 40: the simulated slip scores ~80, a car's wheels in sharp turns up to
  // ~45 (KITTI 00 at ~10 m/s: 38 healthy rows rejected at 40, 700 at 8).
  double regate_window_s = 1.0;
  double regate_window_ratio = 40.0;
  MotionNoise motion;
  OdometryNoise odometry;
  double wheel_param_prior_std = 0.02;  // of the wheel scale and base factor (1 nominal)
  int64_t validation_max_gap_ns = 250'000'000;  // for a source alone
  // Lost track: when this many pose rows in a row, over at least
  // recover_after_ns, are all gated, the pose uncertainty is widened by
  // recover_position_std_m / recover_heading_std_rad so the filter can
  // re-acquire instead of gating every later row.
  int recover_after_rows = 10;
  int64_t recover_after_ns = 1'000'000'000;
  double recover_position_std_m = 1.0;
  double recover_heading_std_rad = 0.3;
  // Smoother nodes at most (one per distinct event stamp, ~480 B planar,
  // ~1.3 kB in 3D): a longer input is refused with RESOURCE_EXHAUSTED rather
  // than exhausting memory; fuse it in shorter spans.
  size_t max_nodes = 10'000'000;
};

struct FuseInputs {
  std::vector<Source<Pose3Row>> pose3;
  std::vector<Source<Pose6Row>> pose6;
  std::vector<WheelSource> wheels;
  std::vector<Source<TwistRow>> twists;
  std::vector<PlanarPose> validation;  // reference clock
  // Reference-clock stamps to output at; empty: every (mapped) input stamp.
  std::vector<int64_t> output_stamps_ns;
};

struct SourceReport {
  std::string name;
  std::string kind;  // "pose3", "pose6", "wheel", "twist"
  size_t rows = 0;
  size_t rows_used = 0;
  size_t rows_gated = 0;
  ClockModel clock;
  // Against the final smoothed estimate, over the rows used: mean of
  // d^2 / dof (about 1 when the covariances are honest) and RMS of each
  // residual component (m, rad, m/s as the source measures).
  double nis_mean = 0;
  std::vector<double> residual_rms;
  std::optional<ValidationStats> validation;  // pose sources alone
};

struct FuseReport {
  std::vector<SourceReport> sources;
  std::optional<ValidationStats> filter, smoother;
  size_t nodes = 0;
  size_t bytes_per_node = 0;
  size_t output_stamps_skipped = 0;  // outside the fused span
  size_t recoveries = 0;             // lost-track widenings in the final pass
  Eigen::Vector2d wheel_scale_and_base = Eigen::Vector2d::Ones();  // estimated, at the end
};

struct FuseOutput {
  std::vector<int64_t> stamps_ns;
  std::vector<SE3> poses;  // T_world_body; planar: z = 0, yaw only
  // Row-major per pose: planar 3x3 of world (x, y, theta); 3D 6x6 of the
  // right tangent (rho, phi), the 6-DoF input convention.
  int covariance_dim = 3;
  std::vector<double> covariances;
  FuseReport report;
};

// FAILED_PRECONDITION without any pose row (nothing anchors the trajectory).
absl::StatusOr<FuseOutput> FuseSources(const FuseInputs& inputs, const FuseSettings& settings);

}  // namespace gtbench::fusion
