// The only translation unit of the service core that includes PCL.
#include "services/registration/global_registration.h"

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <vector>

#include <pcl/features/fpfh.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/sample_consensus_prerejective.h>
#include <pcl/search/kdtree.h>

#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "services/registration/filters.h"
#include "services/registration/kdtree.h"

namespace gtbench::registration {
namespace {

using PclCloud = pcl::PointCloud<pcl::PointNormal>;
using Features = pcl::PointCloud<pcl::FPFHSignature33>;

PclCloud::Ptr ToPcl(const PointCloud& cloud) {
  PclCloud::Ptr out(new PclCloud);
  out->resize(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    pcl::PointNormal& p = (*out)[i];
    p.x = float(cloud.points[i].x());
    p.y = float(cloud.points[i].y());
    p.z = float(cloud.points[i].z());
    p.normal_x = float(cloud.normals[i].x());
    p.normal_y = float(cloud.normals[i].y());
    p.normal_z = float(cloud.normals[i].z());
    p.curvature = 0;
  }
  return out;
}

Features::Ptr ComputeFpfh(const PclCloud::Ptr& cloud, double radius) {
  pcl::FPFHEstimation<pcl::PointNormal, pcl::PointNormal, pcl::FPFHSignature33> fpfh;
  fpfh.setInputCloud(cloud);
  fpfh.setInputNormals(cloud);
  fpfh.setSearchMethod(pcl::search::KdTree<pcl::PointNormal>::Ptr(
      new pcl::search::KdTree<pcl::PointNormal>));
  fpfh.setRadiusSearch(radius);
  Features::Ptr features(new Features);
  fpfh.compute(*features);
  return features;
}

}  // namespace

double MedianSpacing(const PointCloud& cloud) {
  if (cloud.size() < 2) return 0;
  const KdTree tree(cloud.points);
  std::vector<double> d(cloud.size());
  uint32_t idx[2];
  double sq[2];
  for (size_t i = 0; i < cloud.size(); ++i) {
    tree.Knn(cloud.points[i], 2, idx, sq);
    d[i] = std::sqrt(sq[1]);
  }
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

absl::StatusOr<GlobalResult> AlignGlobal(const PointCloud& source, const PointCloud& target,
                                         const GlobalOptions& options) {
  if (source.size() < 10 || target.size() < 10) {
    return absl::InvalidArgumentError(
        StrCat("global registration needs at least 10 points in each cloud, got ",
               source.size(), " (source) and ", target.size(), " (target)"));
  }
  GTB_RETURN_IF_ERROR(ValidatePointCloud(source, "source"));
  GTB_RETURN_IF_ERROR(ValidatePointCloud(target, "target"));
  GlobalResult result;
  result.spacing_m = std::max(MedianSpacing(source), MedianSpacing(target));
  const double s = result.spacing_m;
  const double feature_radius = options.feature_radius_m > 0 ? options.feature_radius_m : 6 * s;
  const double inlier_dist = options.inlier_dist_m > 0 ? options.inlier_dist_m : 1.5 * s;
  if (!(feature_radius > 0)) return absl::InvalidArgumentError("clouds have zero spacing");

  // Normals from a fixed neighbourhood, oriented towards the sensor origin.
  PointCloud src = source, tgt = target;
  NormalOptions normal_options;
  normal_options.k = 15;
  normal_options.threads = options.threads;
  GTB_RETURN_IF_ERROR(EstimateNormalsAndCovariances(&src, normal_options));
  GTB_RETURN_IF_ERROR(EstimateNormalsAndCovariances(&tgt, normal_options));
  try {
    const PclCloud::Ptr pcl_src = ToPcl(src), pcl_tgt = ToPcl(tgt);
    const Features::Ptr f_src = ComputeFpfh(pcl_src, feature_radius);
    const Features::Ptr f_tgt = ComputeFpfh(pcl_tgt, feature_radius);
    pcl::SampleConsensusPrerejective<pcl::PointNormal, pcl::PointNormal, pcl::FPFHSignature33>
        ransac;
    ransac.setInputSource(pcl_src);
    ransac.setSourceFeatures(f_src);
    ransac.setInputTarget(pcl_tgt);
    ransac.setTargetFeatures(f_tgt);
    ransac.setMaximumIterations(options.max_iterations);
    ransac.setNumberOfSamples(3);
    ransac.setCorrespondenceRandomness(options.correspondence_randomness);
    ransac.setSimilarityThreshold(float(options.similarity_threshold));
    ransac.setMaxCorrespondenceDistance(inlier_dist);
    ransac.setInlierFraction(float(options.inlier_fraction));
    // PCL samples with std::rand, one global state: a server registering
    // two pairs at once would interleave the draws and lose the seed's
    // reproducibility, so the seeded search runs one at a time.
    static std::mutex rand_mutex;
    std::lock_guard lock(rand_mutex);
    std::srand(options.seed);
    PclCloud aligned;
    ransac.align(aligned);
    result.found = ransac.hasConverged();
    result.T_target_source = ransac.getFinalTransformation().cast<double>();
    result.inlier_fraction = double(ransac.getInliers().size()) / double(source.size());
  } catch (const std::exception& e) {
    return absl::InternalError(StrCat("PCL global registration failed: ", e.what()));
  }
  // float -> double leaves R slightly off orthonormal; project it back.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(result.T_target_source.topLeftCorner<3, 3>(),
                                        Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1;
    R = U * svd.matrixV().transpose();
  }
  result.T_target_source.topLeftCorner<3, 3>() = R;
  result.T_target_source.row(3) << 0, 0, 0, 1;
  return result;
}

}  // namespace gtbench::registration
