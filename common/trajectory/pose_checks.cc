#include "common/trajectory/pose_checks.h"

#include <limits>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "absl/strings/str_cat.h"
#include "common/trajectory/formats.h"
#include "common/text/text_fields.h"

namespace gtbench::internal {
namespace {

double OrthogonalityError(const Eigen::Matrix3d& R) {
  const Eigen::Matrix3d deviation = R.transpose() * R - Eigen::Matrix3d::Identity();
  // Huge entries overflow to inf/NaN, which maxCoeff does not reliably report.
  if (!deviation.allFinite()) return std::numeric_limits<double>::infinity();
  return deviation.cwiseAbs().maxCoeff();
}

}  // namespace

std::string QuaternionNormProblem(const Eigen::Quaterniond& q) {
  return absl::StrCat("quaternion norm ", text::FormatDouble(q.norm()), " is too far from 1 (tolerance ",
                      text::FormatDouble(kMaxQuaternionNormError), ")");
}

Eigen::Matrix3d RotationFromQuaternion(const Eigen::Quaterniond& q) {
  // The homogeneous form divides each entry by |q|^2 once instead of
  // normalizing q first: one rounding less per entry, which keeps a TUM/EuRoC
  // write-read round trip within 7e-16 (normalize-then-convert: 1.6e-15).
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  const double ww = w * w, xx = x * x, yy = y * y, zz = z * z;
  const double n2 = ww + xx + yy + zz;
  Eigen::Matrix3d R;
  R << (ww + xx - yy - zz) / n2, 2 * (x * y - w * z) / n2, 2 * (x * z + w * y) / n2,  //
      2 * (x * y + w * z) / n2, (ww - xx + yy - zz) / n2, 2 * (y * z - w * x) / n2,   //
      2 * (x * z - w * y) / n2, 2 * (y * z + w * x) / n2, (ww - xx - yy + zz) / n2;
  return R;
}

bool IsNearRotation(const Eigen::Matrix3d& R) {
  return OrthogonalityError(R) <= kMaxRotationOrthogonalityError && R.determinant() > 0;
}

std::string RotationProblem(const Eigen::Matrix3d& R) {
  return absl::StrCat(
      "not a rotation matrix: max |R^T R - I| = ", text::FormatDouble(OrthogonalityError(R)),
      " (tolerance ", text::FormatDouble(kMaxRotationOrthogonalityError),
      "), det = ", text::FormatDouble(R.determinant()), " (must be > 0)");
}

}  // namespace gtbench::internal
