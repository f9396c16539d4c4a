#include "services/registration/service/registration_proto.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "common/pointcloud/cloud_payload.h"
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"

namespace gtbench::registration {
namespace {

absl::Status Bad(std::string_view field, std::string_view what) {
  return absl::InvalidArgumentError(StrCat(field, ": ", what));
}

}  // namespace

absl::StatusOr<PairSettings> SettingsFromProto(const v1::RegistrationSettings& s,
                                               int max_threads, std::string_view field) {
  PairSettings out;
  switch (s.method()) {
    case v1::REGISTRATION_METHOD_UNSPECIFIED:
    case v1::REGISTRATION_METHOD_GICP: out.icp.method = RegistrationMethod::kGicp; break;
    case v1::REGISTRATION_METHOD_ICP: out.icp.method = RegistrationMethod::kPointToPoint; break;
    case v1::REGISTRATION_METHOD_PLANE: out.icp.method = RegistrationMethod::kPointToPlane; break;
    default:
      return Bad(StrCat(field, ".method"), StrCat("unknown value ", static_cast<int>(s.method())));
  }
  if (s.max_correspondence_distance_m_size() > kMaxPhases) {
    return Bad(StrCat(field, ".max_correspondence_distance_m"),
               StrCat(s.max_correspondence_distance_m_size(), " phases; at most ", kMaxPhases));
  }
  if (s.max_correspondence_distance_m_size() > 0) {
    out.icp.max_corr_dist_m.clear();
    for (int i = 0; i < s.max_correspondence_distance_m_size(); ++i) {
      const double d = s.max_correspondence_distance_m(i);
      if (!(std::isfinite(d) && d > 0)) {
        return Bad(StrCat(field, ".max_correspondence_distance_m[", i, "]"),
                   "must be a finite distance > 0");
      }
      out.icp.max_corr_dist_m.push_back(d);
    }
  }
  if (s.max_iterations() < 0 || s.max_iterations() > kMaxIterationsPerPhase) {
    return Bad(StrCat(field, ".max_iterations"),
               StrCat(s.max_iterations(), " is outside 0..", kMaxIterationsPerPhase));
  }
  out.icp.max_iterations = s.max_iterations() == 0 ? 64 : s.max_iterations();
  if (!(std::isfinite(s.voxel_m()) && s.voxel_m() >= 0)) {
    return Bad(StrCat(field, ".voxel_m"), "must be finite and >= 0");
  }
  out.voxel_m = s.voxel_m();
  out.global = s.global();
  if (s.threads() < 0) return Bad(StrCat(field, ".threads"), "must be >= 0");
  out.icp.threads = std::clamp(s.threads() == 0 ? 1 : s.threads(), 1, std::max(1, max_threads));
  switch (s.kernel()) {
    case v1::ROBUST_KERNEL_UNSPECIFIED: out.icp.kernel = RobustKernel::kNone; break;
    case v1::ROBUST_KERNEL_HUBER: out.icp.kernel = RobustKernel::kHuber; break;
    case v1::ROBUST_KERNEL_CAUCHY: out.icp.kernel = RobustKernel::kCauchy; break;
    default:
      return Bad(StrCat(field, ".kernel"), StrCat("unknown value ", static_cast<int>(s.kernel())));
  }
  if (!(std::isfinite(s.kernel_width()) && s.kernel_width() >= 0)) {
    return Bad(StrCat(field, ".kernel_width"), "must be finite and >= 0");
  }
  out.icp.kernel_width = s.kernel_width() == 0 ? 1.0 : s.kernel_width();
  if (!(s.trim_fraction() >= 0 && s.trim_fraction() <= 1)) {
    return Bad(StrCat(field, ".trim_fraction"), "must be in [0, 1]");
  }
  out.icp.trim_fraction = s.trim_fraction() == 0 ? 1.0 : s.trim_fraction();
  return out;
}

absl::StatusOr<Eigen::Matrix4d> TransformFromProto(const v1::Transform& transform,
                                                   std::string_view field) {
  if (transform.matrix_size() == 0) return Eigen::Matrix4d::Identity();
  if (transform.matrix_size() != 16) {
    return Bad(field, StrCat("expected 16 numbers (a 4x4 matrix, row-major), found ",
                             transform.matrix_size()));
  }
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) T(r, c) = transform.matrix(4 * r + c);
  }
  const absl::Status rigid = CheckRigidTransform(T, 1e-6);
  if (!rigid.ok()) return Bad(field, StrCat("not a rigid transform: ", rigid.message()));
  return T;
}

v1::Transform TransformToProto(const Eigen::Matrix4d& T) {
  v1::Transform out;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out.add_matrix(T(r, c));
  }
  return out;
}

v1::Pose PoseFromTransform(const Eigen::Matrix4d& T) {
  Eigen::Quaterniond q(Eigen::Matrix3d(T.topLeftCorner<3, 3>()));
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  v1::Pose p;
  p.set_x(T(0, 3));
  p.set_y(T(1, 3));
  p.set_z(T(2, 3));
  p.set_qw(q.w());
  p.set_qx(q.x());
  p.set_qy(q.y());
  p.set_qz(q.z());
  return p;
}

absl::StatusOr<PointCloud> InlineCloudFromProto(const v1::InlineCloud& cloud,
                                                std::string_view field) {
  if (cloud.point_count() > kMaxInlinePoints) {
    return absl::ResourceExhaustedError(
        StrCat(field, ".point_count: ", cloud.point_count(), " points; at most ",
               kMaxInlinePoints, " travel inline (store larger clouds through ingestion)"));
  }
  if (cloud.xyz().size() != cloud.point_count() * 12) {
    return Bad(StrCat(field, ".xyz"), StrCat(cloud.xyz().size(), " bytes for ",
                                            cloud.point_count(), " points (12 bytes each)"));
  }
  auto unpacked = UnpackCloudPayload(cloud.xyz(), cloud.point_count(), false, field);
  if (!unpacked.ok()) return absl::InvalidArgumentError(unpacked.status().message());
  return unpacked;
}

v1::PairRegistration PairReportToProto(const RegisterPairReport& report) {
  v1::PairRegistration out;
  const IcpResult& r = report.result;
  *out.mutable_target_from_source() = TransformToProto(r.T_target_source);
  *out.mutable_pose() = PoseFromTransform(r.T_target_source);
  out.set_converged(r.converged);
  out.set_iterations(r.iterations);
  out.set_fitness(r.fitness);
  out.set_inlier_rmse(r.inlier_rmse);
  for (int row = 0; row < 6; ++row) {
    for (int col = 0; col < 6; ++col) out.add_information(r.information(row, col));
  }
  out.set_seconds(report.seconds);
  out.set_source_points(report.source_points);
  out.set_target_points(report.target_points);
  out.set_global_used(report.global_found);
  return out;
}

}  // namespace gtbench::registration
