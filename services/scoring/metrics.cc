// APE and RPE error series with evo's pose relations (metrics.APE, metrics.RPE).
// Pair selection for RPE lives in rpe_pairs.cc.
#include "services/scoring/metrics.h"

#include <algorithm>

#include <cmath>
#include <numbers>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "common/geometry/rotation.h"
#include "common/trajectory/fresh_memory.h"
#include "common/status/status_macros.h"

namespace gtbench {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

using PosePairs = std::vector<std::pair<size_t, size_t>>;

// A rigid motion as a rotation block and a translation: E and the relative
// poses are never needed as 4x4 matrices.
struct Motion {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
};

// evo's relative_se3(a, b) = se3_inverse(a) * b, with the inverse's rotation
// the transpose (not a general inverse), as evo takes it.
Motion Relative(const Eigen::Matrix3d& Ra, const Eigen::Vector3d& ta, const Eigen::Matrix3d& Rb,
                const Eigen::Vector3d& tb) {
  const Eigen::Matrix3d RaT = Ra.transpose();
  return {RaT * Rb, RaT * tb - RaT * ta};
}

double RotationPartError(const Eigen::Matrix3d& R) {
  return (R - Eigen::Matrix3d::Identity()).norm();
}

// |E - I|_F over the 4x4 matrix: the bottom row contributes nothing.
double FullError(const Motion& E) {
  return std::sqrt((E.R - Eigen::Matrix3d::Identity()).squaredNorm() + E.t.squaredNorm());
}

absl::Status CheckSameSize(const Trajectory& ref, const Trajectory& est, const char* metric) {
  if (ref.size() != est.size()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s needs associated trajectories of equal size: reference has %d poses, estimate "
        "has %d",
        metric, ref.size(), est.size()));
  }
  if (ref.empty()) return absl::InvalidArgumentError(absl::StrFormat("%s: no poses", metric));
  return absl::OkStatus();
}

// The estimate's stamps as evo reports them, the reference's when only it has
// any, none otherwise.
const std::vector<int64_t>* SeriesStamps(const Trajectory& ref, const Trajectory& est) {
  if (est.has_stamps()) return &est.stamps_ns;
  if (ref.has_stamps()) return &ref.stamps_ns;
  return nullptr;
}

void Finish(ErrorSeries* series) { series->stats = ComputeErrorStats(series->errors); }

// A fresh 8 MB series costs 2000 page faults at 4 KiB pages; ask for huge
// pages before the first write (resize writes).
template <typename T>
void ResizeFresh(std::vector<T>& v, size_t n) {
  v.reserve(n);
  internal::AdviseFreshBuffer(v);
  v.resize(n);
}

// One error per pose: error(i).
template <typename ErrorFn>
ErrorSeries CollectPerPose(size_t n, const std::vector<int64_t>* stamps, ErrorFn error) {
  ErrorSeries series;
  ResizeFresh(series.errors, n);
  for (size_t i = 0; i < n; ++i) series.errors[i] = error(i);
  if (stamps != nullptr) {
    ResizeFresh(series.stamps_ns, stamps->size());
    std::copy(stamps->begin(), stamps->end(), series.stamps_ns.begin());
  }
  Finish(&series);
  return series;
}

// One error per pair: error(i, j); stamped with the pair's first pose.
template <typename ErrorFn>
ErrorSeries CollectPerPair(const PosePairs& pairs,
                           const std::vector<int64_t>* stamps, ErrorFn error) {
  ErrorSeries series;
  ResizeFresh(series.errors, pairs.size());
  for (size_t k = 0; k < pairs.size(); ++k) {
    series.errors[k] = error(pairs[k].first, pairs[k].second);
  }
  if (stamps != nullptr) {
    ResizeFresh(series.stamps_ns, pairs.size());
    for (size_t k = 0; k < pairs.size(); ++k) series.stamps_ns[k] = (*stamps)[pairs[k].first];
  }
  Finish(&series);
  return series;
}

}  // namespace

namespace {

// APE per pose on the estimate as moved by T_ref_est (when `kAligned`), so
// an aligned estimate never has to be copied (~100 MB at 10^6 poses). The
// moved pose is computed exactly as TransformTrajectory would store it.
template <bool kAligned>
absl::StatusOr<ErrorSeries> ApeSeries(const Trajectory& ref, const Trajectory& est,
                                      PoseRelation relation, const Sim3& T) {
  const std::vector<int64_t>* stamps = SeriesStamps(ref, est);
  const size_t n = ref.size();
  const auto& Rr = ref.rotations;
  const auto& pr = ref.positions;
  auto Re = [&](size_t i) -> Eigen::Matrix3d {
    if constexpr (kAligned) return T.rotation * est.rotations[i];
    return est.rotations[i];
  };
  auto pe = [&](size_t i) -> Eigen::Vector3d {
    if constexpr (kAligned) return T * est.positions[i];
    return est.positions[i];
  };
  switch (relation) {
    case PoseRelation::kTranslation:
    case PoseRelation::kPointDistance:
      return CollectPerPose(n, stamps, [&](size_t i) { return (pe(i) - pr[i]).norm(); });
    case PoseRelation::kRotationPart:
      return CollectPerPose(n, stamps, [&](size_t i) {
        return RotationPartError(Re(i).transpose() * Rr[i]);
      });
    case PoseRelation::kFull:
      return CollectPerPose(n, stamps, [&](size_t i) {
        return FullError(Relative(Re(i), pe(i), Rr[i], pr[i]));
      });
    case PoseRelation::kAngleRad:
      return CollectPerPose(n, stamps, [&](size_t i) {
        return RotationAngleRad(Re(i).transpose() * Rr[i]);
      });
    case PoseRelation::kAngleDeg:
      return CollectPerPose(n, stamps, [&](size_t i) {
        return RotationAngleRad(Re(i).transpose() * Rr[i]) * kRadToDeg;
      });
    case PoseRelation::kPointDistanceErrorRatio:
      break;
  }
  return absl::InvalidArgumentError(absl::StrFormat(
      "pose relation %s is defined for RPE only", PoseRelationName(relation)));
}

}  // namespace

// evo's APE: E = se3_inverse(P_est) * P_ref; translation-like relations use
// the position difference directly, as evo does.
absl::StatusOr<ErrorSeries> ComputeApe(const Trajectory& ref, const Trajectory& est,
                                       PoseRelation relation) {
  GTB_RETURN_IF_ERROR(CheckSameSize(ref, est, "APE"));
  return ApeSeries<false>(ref, est, relation, Sim3{});
}

absl::StatusOr<ErrorSeries> ComputeApe(const Trajectory& ref, const Trajectory& est,
                                       PoseRelation relation, const Sim3& T_ref_est) {
  GTB_RETURN_IF_ERROR(CheckSameSize(ref, est, "APE"));
  return ApeSeries<true>(ref, est, relation, T_ref_est);
}

// evo's RPE: E_ij = relative_se3(Q_rel, P_rel), Q_rel = relative_se3(Q_i, Q_j)
// on the reference, P_rel likewise on the estimate; pairs from the estimate.
absl::StatusOr<ErrorSeries> ComputeRpe(const Trajectory& ref, const Trajectory& est,
                                       PoseRelation relation, const RpeOptions& options) {
  GTB_RETURN_IF_ERROR(CheckSameSize(ref, est, "RPE"));
  GTB_ASSIGN_OR_RETURN(const PosePairs pairs, SelectRpePairs(est, options));
  const std::vector<int64_t>* stamps = SeriesStamps(ref, est);
  const auto& Rq = ref.rotations;
  const auto& q = ref.positions;
  const auto& Rp = est.rotations;
  const auto& p = est.positions;
  auto error_motion = [&](size_t i, size_t j) {
    const Motion Q_rel = Relative(Rq[i], q[i], Rq[j], q[j]);
    const Motion P_rel = Relative(Rp[i], p[i], Rp[j], p[j]);
    return Relative(Q_rel.R, Q_rel.t, P_rel.R, P_rel.t);
  };

  switch (relation) {
    case PoseRelation::kTranslation:
      return CollectPerPair(pairs, stamps, [&](size_t i, size_t j) {
        // t(E) = A^T (b - a) with A = Rq_i^T Rq_j, a = t(Q_rel), b = t(P_rel):
        // evo's product regrouped as Rq_j^T (Rq_i w), which is the same
        // matrix algebra (no orthonormality assumed) without 3x3 products.
        const Eigen::Vector3d a = Rq[i].transpose() * (q[j] - q[i]);
        const Eigen::Vector3d b = Rp[i].transpose() * (p[j] - p[i]);
        return (Rq[j].transpose() * (Rq[i] * (b - a))).norm();
      });
    case PoseRelation::kRotationPart:
      return CollectPerPair(pairs, stamps, [&](size_t i, size_t j) {
        return RotationPartError(error_motion(i, j).R);
      });
    case PoseRelation::kFull:
      return CollectPerPair(pairs, stamps,
                            [&](size_t i, size_t j) { return FullError(error_motion(i, j)); });
    case PoseRelation::kAngleRad:
      return CollectPerPair(pairs, stamps, [&](size_t i, size_t j) {
        return RotationAngleRad(error_motion(i, j).R);
      });
    case PoseRelation::kAngleDeg:
      return CollectPerPair(pairs, stamps, [&](size_t i, size_t j) {
        return RotationAngleRad(error_motion(i, j).R) * kRadToDeg;
      });
    case PoseRelation::kPointDistance:
      return CollectPerPair(pairs, stamps, [&](size_t i, size_t j) {
        return std::abs((q[i] - q[j]).norm() - (p[i] - p[j]).norm());
      });
    case PoseRelation::kPointDistanceErrorRatio: {
      // Pairs whose reference points coincide have no ratio and are left out.
      ErrorSeries series;
      series.errors.reserve(pairs.size());
      for (const auto& [i, j] : pairs) {
        const double ref_distance = (q[i] - q[j]).norm();
        if (ref_distance == 0.0) continue;
        series.errors.push_back(std::abs(ref_distance - (p[i] - p[j]).norm()) / ref_distance *
                                100.0);
        if (stamps != nullptr) series.stamps_ns.push_back((*stamps)[i]);
      }
      if (series.errors.empty()) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "point_distance_error_ratio: all %d pose pairs have zero reference distance",
            pairs.size()));
      }
      Finish(&series);
      return series;
    }
  }
  return absl::InvalidArgumentError("unknown pose relation");
}

}  // namespace gtbench
