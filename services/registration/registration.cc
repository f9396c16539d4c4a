// The ICP / GICP loop. One pass per iteration finds correspondences (in
// parallel), an optional trim drops the farthest, a second pass sums the
// Gauss-Newton system; the update is applied on the right, T <- T exp(d).
#include "services/registration/registration.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "services/registration/filters.h"
#include "services/registration/kdtree.h"
#include "services/registration/neighbour_table.h"
#include "services/registration/parallel.h"
#include "services/registration/smallest_eigenvector.h"

namespace gtbench::registration {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();

Eigen::Matrix4d ExpRight(const Eigen::Matrix4d& T, const Vector6d& delta) {
  Eigen::Matrix4d step = Eigen::Matrix4d::Identity();
  const Eigen::Vector3d w = delta.head<3>();
  const double angle = w.norm();
  if (angle > 0) step.topLeftCorner<3, 3>() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  step.topRightCorner<3, 1>() = delta.tail<3>();
  Eigen::Matrix4d out = T * step;
  // Keep R orthonormal over many products.
  const Eigen::Quaterniond q(Eigen::Matrix3d(out.topLeftCorner<3, 3>()));
  out.topLeftCorner<3, 3>() = q.normalized().toRotationMatrix();
  return out;
}

// GICP's "plane" regularisation (Segal et al.; fast_gicp, small_gicp):
// eigenvalues (1, 1, eps) on the neighbourhood's eigenvectors, so each
// point is a small disc whatever the sampling density. With orthonormal
// eigenvectors that covariance is I - (1 - eps) n n^T for the normal n (the
// smallest eigenvalue's vector), so only n is kept: the loop rotates one
// vector per point instead of a 3x3 matrix.
constexpr double kPlaneEps = 1e-3;
std::vector<Eigen::Vector3d> PlaneNormals(const std::vector<Eigen::Matrix3d>& covariances,
                                          int threads) {
  std::vector<Eigen::Vector3d> out(covariances.size());
  ParallelForRanges(threads, covariances.size(), [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      out[i] = SmallestEigenvector(covariances[i]);
    }
  });
  return out;
}

// (R^T C_t R + C_s)^-1 for the plane covariances of normals m = R^T n_t
// and s = n_s: 2I - (1 - eps)(m m^T + s s^T), inverted by its six
// distinct cofactors. A sum of two regularised covariances (eigenvalues >=
// eps each), so well conditioned: no pivoting needed.
Eigen::Matrix3d FusedPlaneInverse(const Eigen::Vector3d& m, const Eigen::Vector3d& s) {
  const double k = 1 - kPlaneEps;
  const double a = 2 - k * (m.x() * m.x() + s.x() * s.x());
  const double b = -k * (m.x() * m.y() + s.x() * s.y());
  const double c = -k * (m.x() * m.z() + s.x() * s.z());
  const double d = 2 - k * (m.y() * m.y() + s.y() * s.y());
  const double e = -k * (m.y() * m.z() + s.y() * s.z());
  const double f = 2 - k * (m.z() * m.z() + s.z() * s.z());
  const double m00 = d * f - e * e, m01 = c * e - b * f, m02 = b * e - c * d;
  const double m11 = a * f - c * c, m12 = b * c - a * e, m22 = a * d - b * b;
  const double inv_det = 1.0 / (a * m00 + b * m01 + c * m02);
  Eigen::Matrix3d W;
  W << m00, m01, m02, m01, m11, m12, m02, m12, m22;
  return W * inv_det;
}

struct System {
  Matrix6d H = Matrix6d::Zero();
  Vector6d g = Vector6d::Zero();
  double error = 0;
  void Add(const System& o) {
    H += o.H;
    g += o.g;
    error += o.error;
  }
};

double KernelWeight(RobustKernel kernel, double width, double r) {
  switch (kernel) {
    case RobustKernel::kNone: return 1.0;
    case RobustKernel::kHuber: return r <= width ? 1.0 : width / r;
    case RobustKernel::kCauchy: return 1.0 / (1.0 + (r / width) * (r / width));
  }
  return 1.0;
}

class Problem {
 public:
  // `tree` is built on target.points; `source_order` visits the source
  // points in a spatially coherent order (a source tree's leaf order) or
  // is empty for index order. `neighbours`: the target's k-NN lists, or
  // empty (k 0).
  Problem(const PointCloud& source, const PointCloud& target, const IcpOptions& options,
          std::vector<Eigen::Vector3d> source_normals, std::vector<Eigen::Vector3d> target_normals,
          const KdTree& tree, NeighbourTable neighbours, std::vector<uint32_t> source_order)
      : source_(source),
        target_(target),
        options_(options),
        source_normals_(std::move(source_normals)),
        target_normals_(std::move(target_normals)),
        tree_(tree),
        neighbours_(std::move(neighbours)),
        order_(std::move(source_order)),
        corr_(source.size(), kNone),
        sq_dist_(source.size(), 0) {
    if (order_.empty()) {
      order_.resize(source.size());
      for (size_t i = 0; i < order_.size(); ++i) order_[i] = uint32_t(i);
    }
  }

  // Nearest target point of each transformed source point within max_dist;
  // returns how many have one. With trim < 1, keeps only the closest share.
  size_t Correspond(const Eigen::Matrix4d& T, double max_dist, double trim) {
    const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = T.topRightCorner<3, 1>();
    const double max_sq = max_dist * max_dist;
    const size_t found = ParallelReduce<size_t>(
        options_.threads, source_.size(), 0,
        [&](size_t begin, size_t end, size_t* count) {
          for (size_t s = begin; s < end; ++s) {
            const uint32_t i = order_[s];
            const Eigen::Vector3d q = R * source_.points[i] + t;
            // Last iteration's match bounds this one's distance: the search
            // then skips every branch farther than it. The margin keeps
            // that match itself inside the bound whatever the rounding.
            double bound = max_sq;
            if (corr_[i] != kNone) {
              const double previous = (q - target_.points[corr_[i]]).squaredNorm();
              // Iterations after the first move each point a little: its
              // match's list (20 distances) mostly answers, and proves it.
              if (NearestFromList(neighbours_, target_.points, q, previous, &corr_[i],
                                  &sq_dist_[i])) {
                if (sq_dist_[i] < max_sq) {
                  ++*count;
                } else {
                  corr_[i] = kNone;
                }
                continue;
              }
              bound = std::min(max_sq, previous * (1 + 1e-9) + 1e-300);
            }
            uint32_t j;
            double sq;
            if (tree_.NearestWithin(q, bound, &j, &sq)) {
              corr_[i] = j;
              sq_dist_[i] = sq;
              ++*count;
            } else {
              corr_[i] = kNone;
            }
          }
        },
        [](size_t* a, size_t b) { *a += b; });
    if (trim >= 1.0 || found == 0) return found;
    std::vector<double> dists;
    dists.reserve(found);
    for (size_t i = 0; i < corr_.size(); ++i) {
      if (corr_[i] != kNone) dists.push_back(sq_dist_[i]);
    }
    const size_t keep = std::max<size_t>(1, size_t(std::ceil(trim * double(found))));
    std::nth_element(dists.begin(), dists.begin() + (keep - 1), dists.end());
    const double cut = dists[keep - 1];
    size_t kept = 0;
    for (size_t i = 0; i < corr_.size(); ++i) {
      if (corr_[i] == kNone) continue;
      // Ties at the cut may keep a few more than `keep`; harmless.
      if (sq_dist_[i] > cut) {
        corr_[i] = kNone;
      } else {
        ++kept;
      }
    }
    return kept;
  }

  // The Gauss-Newton system (or only its error) at T for the current
  // correspondences. Residual e = T p - q (point-to-plane: n . (T p - q)).
  System Linearize(const Eigen::Matrix4d& T, bool error_only, bool robust) const {
    const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
    const Eigen::Matrix3d Rt = R.transpose();
    const Eigen::Vector3d t = T.topRightCorner<3, 1>();
    const RegistrationMethod method = options_.method;
    System system = ParallelReduce<System>(
        options_.threads, source_.size(), System{},
        [&](size_t begin, size_t end, System* sys) {
          for (size_t s = begin; s < end; ++s) {
            const uint32_t i = order_[s];
            const uint32_t j = corr_[i];
            if (j == kNone) continue;
            const Eigen::Vector3d& p = source_.points[i];
            const Eigen::Vector3d e = R * p + t - target_.points[j];
            if (method == RegistrationMethod::kPointToPlane) {
              const Eigen::Vector3d& n = target_.normals[j];
              const double r = n.dot(e);
              const double w = robust ? KernelWeight(options_.kernel, options_.kernel_width,
                                                     std::fabs(r))
                                      : 1.0;
              sys->error += w * r * r;
              if (error_only) continue;
              // n^T R A = [(p x n')^T, n'^T] for n' = R^T n (A as below);
              // the lower triangle of its outer product only.
              const Eigen::Vector3d np = Rt * n;
              Vector6d Jn;
              Jn << p.cross(np), np;
              for (int col = 0; col < 6; ++col) {
                for (int row = col; row < 6; ++row) sys->H(row, col) += w * Jn[row] * Jn[col];
              }
              sys->g.noalias() += w * r * Jn;
            } else if (method == RegistrationMethod::kGicp) {
              // In the source frame: J = R A with A = [-[p]x, I], so
              // J^T W J = A^T W' A for W' = R^T W R = (R^T C_t R + C_s)^-1,
              // whose blocks are W', M = [p]x W' and -[p]x W' [p]x: half
              // the generic 6x6 product's work.
              const Eigen::Matrix3d Wp =
                  FusedPlaneInverse(Rt * target_normals_[j], source_normals_[i]);
              const Eigen::Vector3d ep = Rt * e;
              const Eigen::Vector3d We = Wp * ep;
              const double r2 = ep.dot(We);
              const double w = robust ? KernelWeight(options_.kernel, options_.kernel_width,
                                                     std::sqrt(r2))
                                      : 1.0;
              sys->error += w * r2;
              if (error_only) continue;
              // M = w [p]x W' and -M [p]x with the skew's zeros left out
              // (two products per entry, not three), the latter's lower
              // triangle only.
              const double x = p.x(), y = p.y(), z = p.z();
              Eigen::Matrix3d M;
              for (int c = 0; c < 3; ++c) {
                M(0, c) = w * (y * Wp(2, c) - z * Wp(1, c));
                M(1, c) = w * (z * Wp(0, c) - x * Wp(2, c));
                M(2, c) = w * (x * Wp(1, c) - y * Wp(0, c));
              }
              Matrix6d& H = sys->H;
              for (int r = 0; r < 3; ++r) {
                H(r, 0) -= M(r, 1) * z - M(r, 2) * y;
                if (r >= 1) H(r, 1) -= M(r, 2) * x - M(r, 0) * z;
                if (r >= 2) H(r, 2) -= M(r, 0) * y - M(r, 1) * x;
              }
              for (int r = 0; r < 3; ++r) {
                for (int c = 0; c < 3; ++c) H(3 + r, c) += M(c, r);
                for (int c = 0; c <= r; ++c) H(3 + r, 3 + c) += w * Wp(r, c);
              }
              sys->g.head<3>().noalias() += M * ep;
              sys->g.tail<3>() += w * We;
            } else {
              const double r2 = e.squaredNorm();
              const double w = robust ? KernelWeight(options_.kernel, options_.kernel_width,
                                                     std::sqrt(r2))
                                      : 1.0;
              sys->error += w * r2;
              if (error_only) continue;
              // In the source frame, as GICP's: J = R A with A = [-[p]x, I],
              // so J^T J = A^T A = [|p|^2 I - p p^T, [p]x; -[p]x, I] and J^T e
              // = [p x e', e'] for e' = R^T e, without the 3x6 products (the
              // lower triangle only): bunny ICP 0.61 -> 0.32 ms, car 125 -> 93.
              const Eigen::Vector3d ep = Rt * e;
              const double x = p.x(), y = p.y(), z = p.z();
              const double wx = w * x, wy = w * y, wz = w * z;
              Matrix6d& H = sys->H;
              H(0, 0) += wy * y + wz * z;
              H(1, 0) -= wx * y;
              H(1, 1) += wx * x + wz * z;
              H(2, 0) -= wx * z;
              H(2, 1) -= wy * z;
              H(2, 2) += wx * x + wy * y;
              H(3, 1) += wz, H(3, 2) -= wy;
              H(4, 0) -= wz, H(4, 2) += wx;
              H(5, 0) += wy, H(5, 1) -= wx;
              H(3, 3) += w, H(4, 4) += w, H(5, 5) += w;
              sys->g.head<3>() += w * p.cross(ep);
              sys->g.tail<3>() += w * ep;
            }
          }
        },
        [](System* a, const System& b) { a->Add(b); });
    // Every method's sums fill only H's lower triangle (LDLT reads no
    // more); the information matrix is reported whole.
    for (int r = 0; r < 6; ++r) {
      for (int c = r + 1; c < 6; ++c) system.H(r, c) = system.H(c, r);
    }
    return system;
  }

  double InlierSquaredSum() const {
    double sum = 0;
    for (size_t i = 0; i < corr_.size(); ++i) {
      if (corr_[i] != kNone) sum += sq_dist_[i];
    }
    return sum;
  }

 private:
  const PointCloud& source_;
  const PointCloud& target_;
  const IcpOptions& options_;
  // GICP: the plane normals of the regularised covariances.
  std::vector<Eigen::Vector3d> source_normals_;
  std::vector<Eigen::Vector3d> target_normals_;
  const KdTree& tree_;
  NeighbourTable neighbours_;
  std::vector<uint32_t> order_;
  std::vector<uint32_t> corr_;
  std::vector<double> sq_dist_;
};

absl::Status CheckOptions(const IcpOptions& o) {
  if (o.max_corr_dist_m.empty()) {
    return absl::InvalidArgumentError("no maximum correspondence distance given");
  }
  for (double d : o.max_corr_dist_m) {
    if (!(d > 0) || !std::isfinite(d)) {
      return absl::InvalidArgumentError(
          StrCat("maximum correspondence distance must be positive, got ", d));
    }
  }
  if (o.max_iterations < 1) {
    return absl::InvalidArgumentError(StrCat("max iterations must be >= 1, got ", o.max_iterations));
  }
  if (!(o.trim_fraction > 0 && o.trim_fraction <= 1)) {
    return absl::InvalidArgumentError(
        StrCat("trim fraction must be in (0, 1], got ", o.trim_fraction));
  }
  if (o.kernel != RobustKernel::kNone && !(o.kernel_width > 0)) {
    return absl::InvalidArgumentError("robust kernel width must be positive");
  }
  if (!(o.covariance_knn_eps >= 0) || !std::isfinite(o.covariance_knn_eps)) {
    return absl::InvalidArgumentError(
        StrCat("covariance k-NN eps must be finite and >= 0, got ", o.covariance_knn_eps));
  }
  if (o.threads < 1) return absl::InvalidArgumentError(StrCat("threads must be >= 1, got ", o.threads));
  return absl::OkStatus();
}

// Solves H d = -g; false when H is not safely positive definite (too few or
// degenerate correspondences).
bool SolveStep(const Matrix6d& H, const Vector6d& g, Vector6d* delta) {
  const Eigen::LDLT<Matrix6d> ldlt(H);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return false;
  const double largest = ldlt.vectorD().cwiseAbs().maxCoeff();
  if (!(ldlt.vectorD().minCoeff() > 1e-12 * largest)) return false;
  *delta = ldlt.solve(-g);
  return delta->allFinite();
}

}  // namespace

std::vector<double> CoarseToFineDistances(double finest_m, int phases) {
  phases = std::clamp(phases, 1, 16);
  std::vector<double> out(static_cast<size_t>(phases));
  for (int i = 0; i < phases; ++i) out[size_t(i)] = std::ldexp(finest_m, phases - 1 - i);
  return out;
}

absl::Status CheckRigidTransform(const Eigen::Matrix4d& T, double tolerance) {
  if (!T.allFinite()) return absl::InvalidArgumentError("transform has non-finite entries");
  if (T(3, 0) != 0 || T(3, 1) != 0 || T(3, 2) != 0 || T(3, 3) != 1) {
    return absl::InvalidArgumentError(StrCat("last row must be 0 0 0 1, got ", T(3, 0), " ",
                                             T(3, 1), " ", T(3, 2), " ", T(3, 3)));
  }
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (off > tolerance) {
    return absl::InvalidArgumentError(
        StrCat("rotation is not orthonormal: |R^T R - I| reaches ", off, " (tolerance ",
               tolerance, ")"));
  }
  const double det = R.determinant();
  if (std::fabs(det - 1) > tolerance) {
    return absl::InvalidArgumentError(
        StrCat("rotation has determinant ", det, ", not +1 (a reflection?)"));
  }
  return absl::OkStatus();
}

absl::StatusOr<IcpResult> Align(const PointCloud& source, const PointCloud& target,
                                const Eigen::Matrix4d& T_init_target_source,
                                const IcpOptions& options) {
  GTB_RETURN_IF_ERROR(CheckOptions(options));
  GTB_RETURN_IF_ERROR(CheckRigidTransform(T_init_target_source, 1e-6));
  constexpr size_t kMinPoints = 6;
  if (source.size() < kMinPoints || target.size() < kMinPoints) {
    return absl::InvalidArgumentError(
        StrCat("registration needs at least ", kMinPoints, " points in each cloud, got ",
               source.size(), " (source) and ", target.size(), " (target)"));
  }
  GTB_RETURN_IF_ERROR(ValidatePointCloud(source, "source"));
  GTB_RETURN_IF_ERROR(ValidatePointCloud(target, "target"));

  PointCloud target_with_normals;
  const PointCloud* target_used = &target;
  NormalOptions normal_options;
  normal_options.k = options.neighbours;
  normal_options.threads = options.threads;
  if (options.method == RegistrationMethod::kPointToPlane && !target.has_normals()) {
    target_with_normals = target;
    GTB_RETURN_IF_ERROR(EstimateNormalsAndCovariances(&target_with_normals, normal_options));
    target_used = &target_with_normals;
  }
  // One target tree serves its covariances and every correspondence
  // search; the source tree (GICP) serves its covariances and gives the
  // order in which the loop visits the source points.
  std::optional<KdTree> target_tree;
  std::vector<Eigen::Vector3d> source_normals, target_normals;
  std::vector<uint32_t> source_order;
  NeighbourTable target_neighbours;
  if (options.method == RegistrationMethod::kGicp) {
    if ((!source.has_covariances() || !target.has_covariances()) && options.neighbours < 3) {
      return absl::InvalidArgumentError(
          StrCat("GICP covariances need neighbours >= 3, got ", options.neighbours));
    }
    // The two clouds' trees and covariances are independent: with two or
    // more threads each side takes half, which also parallelises clouds
    // too small to split (the bunny's 400 points).
    const int side_threads = std::max(1, options.threads / 2);
    auto source_side = [&] {
      if (source.has_covariances()) {
        source_normals = PlaneNormals(source.covariances, side_threads);
        return;
      }
      const KdTree source_tree(source.points);
      source_normals = PlaneNormals(
          NeighbourhoodCovariances(source.points, source_tree, options.neighbours, side_threads,
                                   options.covariance_knn_eps),
          side_threads);
      source_order = source_tree.leaf_order();
    };
    // The target's neighbour lists, kept from its covariances, answer
    // most correspondence searches after the first iteration.
    auto target_side = [&] {
      target_tree.emplace(target.points);
      target_normals = PlaneNormals(
          target.has_covariances()
              ? target.covariances
              : NeighbourhoodCovariances(target.points, *target_tree, options.neighbours,
                                         side_threads, options.covariance_knn_eps,
                                         &target_neighbours),
          side_threads);
    };
    ParallelInvoke(options.threads, source_side, target_side);
  } else {
    target_tree.emplace(target.points);
  }

  Problem problem(source, *target_used, options, std::move(source_normals),
                  std::move(target_normals),
                  *target_tree, std::move(target_neighbours), std::move(source_order));
  const size_t min_corr = 6;
  IcpResult result;
  Eigen::Matrix4d T = T_init_target_source;
  bool last_phase_converged = false;
  const bool robust = options.kernel != RobustKernel::kNone;
  for (double max_dist : options.max_corr_dist_m) {
    last_phase_converged = false;
    double lambda = 1e-4;
    for (int it = 0; it < options.max_iterations; ++it) {
      if (problem.Correspond(T, max_dist, options.trim_fraction) < min_corr) break;
      const System sys = problem.Linearize(T, false, robust);
      Vector6d delta;
      ++result.iterations;
      if (!options.levenberg_marquardt) {
        if (!SolveStep(sys.H, sys.g, &delta)) break;
        T = ExpRight(T, delta);
      } else {
        // Marquardt damping on the diagonal; accept a step only when it
        // lowers the cost on the same correspondences.
        bool accepted = false;
        for (int tries = 0; tries < 10 && !accepted; ++tries) {
          Matrix6d damped = sys.H;
          damped.diagonal() += lambda * sys.H.diagonal();
          if (!SolveStep(damped, sys.g, &delta)) break;
          const Eigen::Matrix4d candidate = ExpRight(T, delta);
          if (problem.Linearize(candidate, true, robust).error <= sys.error) {
            T = candidate;
            lambda = std::max(1e-10, lambda / 10);
            accepted = true;
          } else {
            lambda *= 10;
          }
        }
        if (!accepted) {
          // No step lowers the cost: a minimum for these correspondences.
          delta.setZero();
        }
      }
      if (delta.head<3>().norm() < options.rotation_eps_rad &&
          delta.tail<3>().norm() < options.translation_eps_m) {
        last_phase_converged = true;
        break;
      }
    }
  }
  // Open3D's fitness and RMSE: all correspondences within the last distance.
  result.T_target_source = T;
  result.inliers = problem.Correspond(T, options.max_corr_dist_m.back(), 1.0);
  result.fitness = double(result.inliers) / double(source.size());
  result.inlier_rmse =
      result.inliers > 0 ? std::sqrt(problem.InlierSquaredSum() / double(result.inliers)) : 0.0;
  const System final_system = problem.Linearize(T, false, false);
  result.information = final_system.H;
  result.final_error = final_system.error;
  result.converged = last_phase_converged && result.inliers >= min_corr;
  return result;
}

}  // namespace gtbench::registration
