// Pairwise rigid registration, our own fast core: ICP point-to-point,
// point-to-plane and GICP, Gauss-Newton (or Levenberg-Marquardt) on SE(3),
// nearest neighbours from a KD-tree, robust kernels or trimming, and a
// schedule of correspondence distances run in phases. No PCL.
#pragma once

#include <vector>

#include "absl/status/statusor.h"
#include <Eigen/Core>

#include "common/pointcloud/point_cloud.h"

namespace gtbench::registration {

enum class RegistrationMethod { kPointToPoint, kPointToPlane, kGicp };
enum class RobustKernel { kNone, kHuber, kCauchy };

struct IcpOptions {
  RegistrationMethod method = RegistrationMethod::kGicp;
  // One phase per distance, run in order (Irma3D: 2.5 m, then 1.0 m); each
  // phase starts where the previous one stopped. Metres, > 0.
  std::vector<double> max_corr_dist_m = {1.0};
  int max_iterations = 64;  // per phase
  // Converged when one update moves less than both (as small_gicp).
  double rotation_eps_rad = 0.1 * 3.14159265358979 / 180.0;
  double translation_eps_m = 1e-3;
  RobustKernel kernel = RobustKernel::kNone;
  double kernel_width = 1.0;  // in residual units (m; Mahalanobis for GICP)
  // Keep only this fraction of the correspondences, the closest (1: all).
  double trim_fraction = 1.0;
  bool levenberg_marquardt = false;
  int threads = 1;
  // Neighbours for normals / covariances the method needs and the clouds
  // lack.
  int neighbours = 20;
  // GICP covariances from (1 + eps)-approximate neighbours (>= 0; see
  // KdTree::ApproxKnnWithin). 0, exact, by default: eps 1 and 2 saved time
  // only on one pair and lost translation accuracy on two
  // (services/registration/README.md).
  double covariance_knn_eps = 0;
};

struct IcpResult {
  Eigen::Matrix4d T_target_source = Eigen::Matrix4d::Identity();
  // The last update was below both eps in the last phase, with enough
  // correspondences. Hitting max_iterations is not convergence.
  bool converged = false;
  int iterations = 0;  // in all phases
  // Open3D's definitions at the final transform, with the last phase's
  // distance: inlier correspondences / source points, and the RMSE of the
  // inliers' point-to-point distances (m).
  double fitness = 0;
  double inlier_rmse = 0;
  size_t inliers = 0;
  // J^T W J at the solution for the perturbation T * exp(d), d = (rotation,
  // translation), the method's own weighting: the information of the
  // estimate up to the residuals' noise scale.
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
  double final_error = 0;  // the cost at the end, sum of squared residuals
};

// Registers `source` onto `target` starting from `T_init_target_source`.
// Preconditions (checked): finite points, at least 6 points in each cloud
// (point-to-plane needs 6 constraints), target normals for point-to-plane
// and covariances for GICP, computed here from `neighbours` when absent.
// Clouds that do not overlap come back with converged = false.
absl::StatusOr<IcpResult> Align(const PointCloud& source, const PointCloud& target,
                                const Eigen::Matrix4d& T_init_target_source,
                                const IcpOptions& options);

// The coarse-to-fine distance schedule of the robust configuration:
// `phases` distances halving down to `finest_m` (5: 16x, 8x, 4x, 2x, 1x).
// Measured (services/registration/README.md): from starts 30-45 deg and
// 10-20 % of the scene diagonal off, GICP recovers 11/20 on the car pair
// with it and 0/20 with the finest distance alone. `phases` in [1, 16].
std::vector<double> CoarseToFineDistances(double finest_m, int phases = 5);

// OK when T is a rigid transform: finite, R^T R = I within `tolerance`,
// det R = +1 within `tolerance`, last row 0 0 0 1.
absl::Status CheckRigidTransform(const Eigen::Matrix4d& T, double tolerance = 1e-6);

}  // namespace gtbench::registration
