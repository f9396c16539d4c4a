// Surfaces from point clouds on PCL: Moving Least Squares smoothing (a local
// polynomial fit per point, the point projected onto it, with its normal)
// and screened Poisson reconstruction of a cloud with normals to a closed
// triangle mesh. The only translation unit of the registration service that
// includes PCL's surface module; this header is PCL-free.
#pragma once

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include <Eigen/Core>

#include "common/pointcloud/point_cloud.h"
#include "services/registration/triangle_mesh.h"

namespace gtbench::registration {

struct MlsOptions {
  double search_radius_m = 0;  // the neighbourhood of each fit; required, finite > 0
  int polynomial_order = 2;    // 0..5; 0 and 1 project onto the local tangent plane
  // Output normals point towards this point (PCL leaves their sign arbitrary).
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();
  int threads = 1;  // 1..256
};

// INVALID_ARGUMENT naming the option, before any cloud is read.
absl::Status ValidateMlsOptions(const MlsOptions& options);

// Each point moved onto its local MLS surface, with that surface's normal.
// A point with fewer than 3 neighbours within the radius is dropped (PCL's
// rule), so the output may be smaller; intensities follow their points,
// covariances are dropped. INVALID_ARGUMENT on an empty cloud, a non-finite
// coordinate, or coordinates beyond float range; FAILED_PRECONDITION when
// no point keeps 3 neighbours (the radius is too small for the spacing).
absl::StatusOr<PointCloud> SmoothMls(const PointCloud& cloud, const MlsOptions& options);

struct PoissonOptions {
  int depth = 8;  // octree depth 1..12: the grid has at most 2^depth cells a side
  // Screening: how strongly the surface is pulled through the points
  // (>= 0; 0 is the original, unscreened Poisson reconstruction).
  double point_weight = 4;
  // Minimum points per octree leaf, 1..1000: 1-5 for clean samples, 15-20
  // smooths noisy ones.
  double samples_per_node = 1;
  double scale = 1.1;  // reconstruction cube / bounding cube of the points, 1..10
  // Normals, only when the cloud has none: k nearest neighbours (3..1000),
  // oriented towards the viewpoint, as the scanner at `viewpoint` saw them.
  int normals_k = 20;
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();
  int threads = 1;  // 1..256
};

absl::Status ValidatePoissonOptions(const PoissonOptions& options);

// The zero level set of the indicator function whose gradient fits the
// oriented points (Kazhdan & Hoppe 2013), as a triangle mesh. Uses the
// cloud's normals when it has them (they must be non-zero; their direction
// decides inside from outside), else estimates them. Needs >= 3 points
// spanning a non-zero box. PCL's Poisson keeps global state, and both calls
// point stdout at /dev/null while PCL runs (its Poisson printf()s there):
// calls must not run concurrently with each other or with output to stdout.
absl::StatusOr<TriangleMesh> ReconstructPoisson(const PointCloud& with_normals,
                                                const PoissonOptions& options);

}  // namespace gtbench::registration
