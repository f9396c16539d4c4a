// The only translation unit that includes PCL's surface module (MLS and
// Poisson are precompiled in libpcl_surface for these point types, so only
// the declarations are parsed here).
#include "services/registration/surface.h"

#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <vector>

#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/surface/mls.h>
#include <pcl/surface/poisson.h>

#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "services/registration/filters.h"

namespace gtbench::registration {
namespace {

// Beyond this a coordinate does not survive the cast to PCL's float32.
constexpr double kMaxCoordinate = 1e30;

absl::Status CheckInputCloud(const PointCloud& cloud, std::string_view what) {
  if (cloud.empty()) return absl::InvalidArgumentError(StrCat(what, ": the cloud is empty"));
  GTB_RETURN_IF_ERROR(ValidatePointCloud(cloud, what));
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.points[i].cwiseAbs().maxCoeff() > kMaxCoordinate) {
      return absl::InvalidArgumentError(StrCat(what, ": point ", i, " lies beyond float range (",
                                               cloud.points[i].x(), ", ", cloud.points[i].y(), ", ",
                                               cloud.points[i].z(), ")"));
    }
  }
  return absl::OkStatus();
}

absl::Status CheckThreads(int threads) {
  if (threads < 1 || threads > 256) {
    return absl::InvalidArgumentError(StrCat("threads must be in [1, 256], got ", threads));
  }
  return absl::OkStatus();
}

// PCL's Poisson code printf()s diagnostics ("Vertex pair not in list") to
// stdout, where the commands print their one JSON object, and PCL's console
// warns on stderr. For the lifetime of this guard fd 1 goes to /dev/null and
// PCL's console is quiet; our own status reports what went wrong. Process-
// wide, as is PCL's Poisson state: not for concurrent calls.
class QuietPcl {
 public:
  QuietPcl() : level_(pcl::console::getVerbosityLevel()) {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    std::fflush(stdout);
    saved_stdout_ = ::dup(STDOUT_FILENO);
    const int null_fd = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved_stdout_ >= 0 && null_fd >= 0) ::dup2(null_fd, STDOUT_FILENO);
    if (null_fd >= 0) ::close(null_fd);
  }
  ~QuietPcl() {
    std::fflush(stdout);
    if (saved_stdout_ >= 0) {
      ::dup2(saved_stdout_, STDOUT_FILENO);
      ::close(saved_stdout_);
    }
    pcl::console::setVerbosityLevel(level_);
  }
  QuietPcl(const QuietPcl&) = delete;
  QuietPcl& operator=(const QuietPcl&) = delete;

 private:
  pcl::console::VERBOSITY_LEVEL level_;
  int saved_stdout_ = -1;
};

Eigen::Vector3d TowardsViewpoint(const Eigen::Vector3d& point, Eigen::Vector3d normal,
                                 const Eigen::Vector3d& viewpoint) {
  if (normal.dot(viewpoint - point) < 0) normal = -normal;
  return normal;
}

}  // namespace

absl::Status ValidateMlsOptions(const MlsOptions& options) {
  if (!(options.search_radius_m > 0) || !std::isfinite(options.search_radius_m)) {
    return absl::InvalidArgumentError(
        StrCat("MLS search radius must be a finite number > 0, got ", options.search_radius_m));
  }
  if (options.polynomial_order < 0 || options.polynomial_order > 5) {
    return absl::InvalidArgumentError(
        StrCat("MLS polynomial order must be in [0, 5], got ", options.polynomial_order));
  }
  if (!options.viewpoint.allFinite()) {
    return absl::InvalidArgumentError("MLS viewpoint is not finite");
  }
  return CheckThreads(options.threads);
}

absl::StatusOr<PointCloud> SmoothMls(const PointCloud& cloud, const MlsOptions& options) {
  GTB_RETURN_IF_ERROR(ValidateMlsOptions(options));
  GTB_RETURN_IF_ERROR(CheckInputCloud(cloud, "MLS input"));
  pcl::PointCloud<pcl::PointXYZ>::Ptr input(new pcl::PointCloud<pcl::PointXYZ>);
  input->resize(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    (*input)[i].getVector3fMap() = cloud.points[i].cast<float>();
  }
  pcl::PointCloud<pcl::PointNormal> output;
  std::vector<int> source_index;
  try {
    const QuietPcl quiet;
    pcl::MovingLeastSquares<pcl::PointXYZ, pcl::PointNormal> mls;
    mls.setInputCloud(input);
    mls.setSearchRadius(options.search_radius_m);
    mls.setPolynomialOrder(options.polynomial_order);
    mls.setComputeNormals(true);
    mls.setNumberOfThreads(static_cast<unsigned>(options.threads));
    mls.process(output);
    const pcl::PointIndicesPtr corresponding = mls.getCorrespondingIndices();
    if (corresponding)
      source_index.assign(corresponding->indices.begin(), corresponding->indices.end());
  } catch (const std::exception& e) {
    return absl::InternalError(StrCat("MLS failed: ", e.what()));
  }
  if (output.empty()) {
    return absl::FailedPreconditionError(StrCat("MLS: none of the ", cloud.size(),
                                                " points has 3 neighbours within ",
                                                options.search_radius_m, " m"));
  }
  if (source_index.size() != output.size()) {
    return absl::InternalError(StrCat("MLS returned ", output.size(), " points but ",
                                      source_index.size(), " source indices"));
  }
  PointCloud smoothed;
  smoothed.points.reserve(output.size());
  smoothed.normals.reserve(output.size());
  for (size_t i = 0; i < output.size(); ++i) {
    const pcl::PointNormal& p = output[i];
    const Eigen::Vector3d point = p.getVector3fMap().cast<double>();
    Eigen::Vector3d normal = p.getNormalVector3fMap().cast<double>();
    // A fit that failed (PCL keeps the input point) can leave a zero or NaN
    // normal; such points carry no surface information, so they go.
    const double norm = normal.norm();
    if (!point.allFinite() || !std::isfinite(norm) || norm < 1e-6) continue;
    const size_t source = static_cast<size_t>(source_index[i]);
    if (source >= cloud.size()) return absl::InternalError("MLS source index out of range");
    smoothed.points.push_back(point);
    smoothed.normals.push_back(TowardsViewpoint(point, normal / norm, options.viewpoint));
    if (cloud.has_intensities()) smoothed.intensities.push_back(cloud.intensities[source]);
  }
  if (smoothed.empty()) {
    return absl::FailedPreconditionError(
        StrCat("MLS: no point of ", cloud.size(), " got a valid surface fit"));
  }
  return smoothed;
}

absl::Status ValidatePoissonOptions(const PoissonOptions& options) {
  if (options.depth < 1 || options.depth > 12) {
    return absl::InvalidArgumentError(
        StrCat("Poisson depth must be in [1, 12], got ", options.depth));
  }
  if (!(options.point_weight >= 0) || !std::isfinite(options.point_weight)) {
    return absl::InvalidArgumentError(
        StrCat("Poisson point weight must be a finite number >= 0, got ", options.point_weight));
  }
  if (!(options.samples_per_node >= 1 && options.samples_per_node <= 1000)) {
    return absl::InvalidArgumentError(
        StrCat("Poisson samples per node must be in [1, 1000], got ", options.samples_per_node));
  }
  if (!(options.scale >= 1 && options.scale <= 10)) {
    return absl::InvalidArgumentError(
        StrCat("Poisson scale must be in [1, 10], got ", options.scale));
  }
  if (options.normals_k < 3 || options.normals_k > 1000) {
    return absl::InvalidArgumentError(
        StrCat("normal estimation k must be in [3, 1000], got ", options.normals_k));
  }
  if (!options.viewpoint.allFinite()) {
    return absl::InvalidArgumentError("Poisson viewpoint is not finite");
  }
  return CheckThreads(options.threads);
}

absl::StatusOr<TriangleMesh> ReconstructPoisson(const PointCloud& with_normals,
                                                const PoissonOptions& options) {
  GTB_RETURN_IF_ERROR(ValidatePoissonOptions(options));
  GTB_RETURN_IF_ERROR(CheckInputCloud(with_normals, "Poisson input"));
  if (with_normals.size() < 3) {
    return absl::InvalidArgumentError(
        StrCat("Poisson input: needs at least 3 points, got ", with_normals.size()));
  }
  Eigen::Vector3d min = with_normals.points[0];
  Eigen::Vector3d max = min;
  for (const Eigen::Vector3d& p : with_normals.points) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  // Poisson scales the points into a unit cube; a single point has no cube.
  if (!((max - min).cast<float>().norm() > 0)) {
    return absl::InvalidArgumentError("Poisson input: all points coincide");
  }
  PointCloud estimated;
  const PointCloud* oriented = &with_normals;
  if (!with_normals.has_normals()) {
    estimated.points = with_normals.points;
    NormalOptions normal_options;
    normal_options.k = std::min<int>(options.normals_k, static_cast<int>(estimated.size()));
    normal_options.threads = options.threads;
    normal_options.viewpoint = options.viewpoint;
    GTB_RETURN_IF_ERROR(EstimateNormalsAndCovariances(&estimated, normal_options));
    oriented = &estimated;
  }
  pcl::PointCloud<pcl::PointNormal>::Ptr input(new pcl::PointCloud<pcl::PointNormal>);
  input->resize(oriented->size());
  for (size_t i = 0; i < oriented->size(); ++i) {
    const double norm = oriented->normals[i].norm();
    if (!(norm > 1e-9)) {
      return absl::InvalidArgumentError(StrCat("Poisson input: normal ", i, " is zero"));
    }
    pcl::PointNormal& p = (*input)[i];
    p.getVector3fMap() = oriented->points[i].cast<float>();
    p.getNormalVector3fMap() = (oriented->normals[i] / norm).cast<float>();
    p.curvature = 0;
  }
  pcl::PointCloud<pcl::PointNormal> vertices;
  std::vector<pcl::Vertices> polygons;
  try {
    const QuietPcl quiet;
    pcl::Poisson<pcl::PointNormal> poisson;
    poisson.setInputCloud(input);
    poisson.setDepth(options.depth);
    // PCL's minimum depth (5) and solver/iso divides (8) assume depth >= 8;
    // below that they are clamped to the depth so shallow trees stay valid.
    poisson.setMinDepth(std::min(5, options.depth));
    poisson.setSolverDivide(std::min(8, options.depth));
    poisson.setIsoDivide(std::min(8, options.depth));
    poisson.setPointWeight(static_cast<float>(options.point_weight));
    poisson.setSamplesPerNode(static_cast<float>(options.samples_per_node));
    poisson.setScale(static_cast<float>(options.scale));
    poisson.setThreads(options.threads);
    poisson.reconstruct(vertices, polygons);
  } catch (const std::exception& e) {
    return absl::InternalError(StrCat("Poisson reconstruction failed: ", e.what()));
  }
  TriangleMesh mesh;
  mesh.vertices.reserve(vertices.size());
  for (const pcl::PointNormal& v : vertices) mesh.vertices.push_back(v.getVector3fMap());
  mesh.faces.reserve(polygons.size());
  for (size_t f = 0; f < polygons.size(); ++f) {
    const std::vector<pcl::index_t>& idx = polygons[f].vertices;
    if (idx.size() != 3) {
      return absl::InternalError(
          StrCat("Poisson returned a polygon with ", idx.size(), " vertices (face ", f, ")"));
    }
    std::array<uint32_t, 3> face;
    for (int k = 0; k < 3; ++k) {
      if (idx[static_cast<size_t>(k)] < 0) return absl::InternalError("Poisson: negative index");
      face[static_cast<size_t>(k)] = static_cast<uint32_t>(idx[static_cast<size_t>(k)]);
    }
    mesh.faces.push_back(face);
  }
  GTB_RETURN_IF_ERROR(ValidateTriangleMesh(mesh));
  return mesh;
}

}  // namespace gtbench::registration
