// How sure a score is, given the GT's own uncertainty: the metric re-run on
// GT draws (each pose perturbed within its covariance) against the same
// submission with the same settings, and the spread of the results. Sampling
// rather than linearising, because the metrics pass through association,
// alignment and order statistics (median, max) that have no useful Jacobian.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "common/trajectory/trajectory.h"
#include "services/scoring/model.h"

namespace gtbench {

struct ScoreIntervalOptions {
  int draws = 32;  // K GT draws per sequence; <= 0 turns intervals off
  // Cost bound: draws x GT poses per sequence. A longer GT gets
  // max_draw_poses / poses draws, but never fewer than min_draws (so at
  // 10^6 poses still 8 draws; the percentiles are then coarser).
  int64_t max_draw_poses = 32 * 100'000;
  int min_draws = 8;
  double low_percentile = 2.5;
  double high_percentile = 97.5;
};

// The number of draws for a GT of `gt_poses` poses under `options`.
int DrawCount(size_t gt_poses, const ScoreIntervalOptions& options);

// The RNG seed of a (submission, sequence, GT version): a re-score draws the
// same GTs and so gives the same interval; a new GT version draws new ones.
uint64_t IntervalSeed(int64_t submission_id, std::string_view sequence_id, int64_t gt_version);

// Draws GTs from a GT and its per-pose covariances. The factor of each block
// is computed once (Cholesky, or the eigen-decomposition when the block is
// only semi-definite), so a draw costs one small matrix-vector product and
// one Exp per pose. The RNG is our own (SplitMix64 + Box-Muller), so a seed
// gives the same draws with any standard library.
class GroundTruthSampler {
 public:
  // Precondition: ValidatePoseCovariances(covariances, gt.size()) passed and
  // covariances.dim != 0. `gt` must outlive the sampler.
  GroundTruthSampler(const Trajectory& gt, const PoseCovariances& covariances);

  // Draw `draw_index` of `seed`: pose i is T_i Exp(eps_i), eps_i ~ N(0,
  // Sigma_i) (6-D: right SE(3) tangent (rho, phi)); planar: x, y and the yaw
  // theta perturbed in the world frame (p + (ex, ey, 0), Rz(etheta) R).
  // Stamps are the GT's.
  Trajectory Draw(uint64_t seed, int draw_index) const;

 private:
  const Trajectory& gt_;
  int dim_;
  std::vector<double> factors_;  // dim x dim per pose, column-major lower factors
};

// Where the score against the true trajectory lies, given the score
// against the GT (`point`) and the scores against GT draws: the basic
// bootstrap interval [2 point - p_high, 2 point - p_low] of the draws'
// percentiles (linear between order statistics, numpy's default). GT noise
// biases error statistics upward (an exact estimate scores 0 against the
// truth and more against a noisy GT), and drawing around the GT adds that
// bias once more, so the reflection puts the interval where the truth's
// score is: mostly at or below the point. Widened to contain the point, and
// not below 0 for non-negative statistics. Nothing when `draws` is empty.
std::optional<ScoreInterval> BootstrapInterval(std::vector<double> draws, double point,
                                               const ScoreIntervalOptions& options = {});

}  // namespace gtbench
