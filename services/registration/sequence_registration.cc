#include "services/registration/sequence_registration.h"

#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "services/registration/filters.h"

namespace gtbench::registration {
namespace {

Eigen::Matrix4d Inverse(const Eigen::Matrix4d& T) {
  Eigen::Matrix4d out = Eigen::Matrix4d::Identity();
  out.topLeftCorner<3, 3>() = T.topLeftCorner<3, 3>().transpose();
  out.topRightCorner<3, 1>() = -out.topLeftCorner<3, 3>() * T.topRightCorner<3, 1>();
  return out;
}

PoseEdge EdgeOf(const PairOutcome& pair, const Eigen::Matrix<double, 6, 6>& information) {
  PoseEdge edge;
  edge.i = pair.i;
  edge.j = pair.j;
  edge.T_i_j = pair.T_i_j;
  edge.information = information;
  return edge;
}

absl::Status Report(const SequenceOptions& options, double done, size_t i, size_t j) {
  if (!options.progress) return absl::OkStatus();
  return options.progress(done, StrCat("registering scan ", j, " onto scan ", i));
}

}  // namespace

absl::StatusOr<SequenceResult> RegisterSequence(std::vector<PointCloud> scans,
                                                const std::vector<Eigen::Matrix4d>& init,
                                                const SequenceOptions& options) {
  if (scans.size() < 2) return absl::InvalidArgumentError("a sequence needs at least 2 scans");
  if (init.size() != scans.size()) {
    return absl::InvalidArgumentError(
        StrCat(scans.size(), " scans but ", init.size(), " initial poses"));
  }
  const size_t n = scans.size();
  NormalOptions normal_options;
  normal_options.k = options.icp.neighbours;
  normal_options.threads = options.icp.threads;
  normal_options.knn_eps = options.icp.covariance_knn_eps;
  // Only covariances are kept per scan, not the k-NN lists Align keeps
  // for one pair's target (NeighbourTable): 84 bytes a point, 1.7 GB at
  // the service's 2e7-point budget. Pairs here search the tree instead.
  for (size_t k = 0; k < n; ++k) {
    absl::Status estimated = absl::OkStatus();
    if (options.icp.method == RegistrationMethod::kPointToPlane && !scans[k].has_normals()) {
      estimated = EstimateNormalsAndCovariances(&scans[k], normal_options);
    } else if (options.icp.method == RegistrationMethod::kGicp && !scans[k].has_covariances()) {
      estimated = EstimateCovariances(&scans[k], normal_options);
    }
    if (!estimated.ok()) {
      return absl::InvalidArgumentError(StrCat("scan ", k, ": ", estimated.message()));
    }
  }
  // A pair that overlaps well but stopped at the iteration cap (slow along
  // a corridor, say) is still a usable edge: its fitness is the judge. Its
  // information is the ICP's J^T W J, so pairs with more and better
  // constrained matches weigh more, as LUM weighs its pairs.
  auto align = [&](size_t i, size_t j,
                   const Eigen::Matrix4d& guess) -> absl::StatusOr<std::pair<PairOutcome, PoseEdge>> {
    GTB_ASSIGN_OR_RETURN(const IcpResult r, Align(scans[j], scans[i], guess, options.icp));
    PairOutcome pair;
    pair.i = i;
    pair.j = j;
    pair.consecutive = j == i + 1;
    pair.T_i_j = r.T_target_source;
    pair.converged = r.converged;
    pair.iterations = r.iterations;
    pair.fitness = r.fitness;
    pair.inlier_rmse = r.inlier_rmse;
    pair.used = r.fitness >= options.min_fitness;
    return std::make_pair(pair, EdgeOf(pair, r.information));
  };
  SequenceResult result;
  result.sequential.push_back(init[0]);
  for (size_t k = 1; k < n; ++k) {
    GTB_RETURN_IF_ERROR(Report(options, 0.5 * double(k - 1) / double(n - 1), k - 1, k));
    GTB_ASSIGN_OR_RETURN(auto aligned, align(k - 1, k, Inverse(init[k - 1]) * init[k]));
    const PairOutcome& pair = aligned.first;
    if (!pair.used) {
      return absl::FailedPreconditionError(
          StrCat("scan ", k, " did not register onto scan ", k - 1, ": fitness ", pair.fitness,
                 pair.converged ? "" : ", not converged"));
    }
    result.sequential.push_back(result.sequential.back() * pair.T_i_j);
    result.edges.push_back(aligned.second);
    result.pairs.push_back(pair);
  }
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 2; j < n; ++j) {
      const Eigen::Matrix4d guess = Inverse(result.sequential[i]) * result.sequential[j];
      if (options.pair_distance_m > 0 &&
          guess.topRightCorner<3, 1>().norm() > options.pair_distance_m) {
        continue;
      }
      GTB_RETURN_IF_ERROR(Report(options, 0.5 + 0.5 * double(i) / double(n), i, j));
      GTB_ASSIGN_OR_RETURN(auto aligned, align(i, j, guess));
      if (aligned.first.used) result.edges.push_back(aligned.second);
      result.pairs.push_back(aligned.first);
    }
  }
  GTB_ASSIGN_OR_RETURN(result.optimized, OptimizePoseGraph(result.sequential, result.edges));
  return result;
}

}  // namespace gtbench::registration
