// RPE pair selection on the estimate, as evo's filters.filter_pairs_by_index,
// filter_pairs_by_path and filter_pairs_by_angle choose them.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "common/geometry/rotation.h"
#include "common/trajectory/fresh_memory.h"
#include "services/scoring/metrics.h"

namespace gtbench {
namespace {

using Pairs = std::vector<std::pair<size_t, size_t>>;

// First index in [lo, hi) where `pred` turns false; pred holds on a prefix.
template <typename Pred>
size_t FirstWhereNot(size_t lo, size_t hi, Pred pred) {
  while (lo < hi) {
    const size_t mid = lo + (hi - lo) / 2;
    if (pred(mid)) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  return lo;
}

Pairs PairsByIndex(size_t n, size_t delta, bool all_pairs) {
  Pairs pairs;
  if (delta >= n) return pairs;
  if (all_pairs) {
    pairs.reserve(n - delta);
    internal::AdviseFreshBuffer(pairs);
    for (size_t i = 0; i + delta < n; ++i) pairs.emplace_back(i, i + delta);
  } else {
    pairs.reserve((n - 1) / delta);
    internal::AdviseFreshBuffer(pairs);
    for (size_t i = 0; i + delta < n; i += delta) pairs.emplace_back(i, i + delta);
  }
  return pairs;
}

Pairs PairsByPath(const std::vector<Eigen::Vector3d>& p, double delta, double tol,
                  bool all_pairs) {
  Pairs pairs;
  const size_t n = p.size();
  if (!all_pairs) {
    // A pose is chosen when the path walked since the last chosen one reaches
    // delta; pose 0 walks nothing, so it is never chosen. Successive chosen
    // poses pair up.
    double path = 0.0;
    size_t previous_id = 0;
    bool have_previous = false;
    for (size_t i = 0; i < n; ++i) {
      if (i > 0) path += (p[i] - p[i - 1]).norm();
      if (path >= delta) {
        if (have_previous) pairs.emplace_back(previous_id, i);
        previous_id = i;
        have_previous = true;
        path = 0.0;
      }
    }
    return pairs;
  }

  // D: accumulated distances in numpy's cumsum order. For each i, evo takes
  // argmin over j > i of |(D_j - D_i) - delta| (first on a tie). Both that
  // difference and the residual are monotone in j, so the minimum sits where
  // the signed residual crosses zero; binary searches find it.
  std::vector<double> D(n, 0.0);
  for (size_t k = 1; k < n; ++k) D[k] = D[k - 1] + (p[k - 1] - p[k]).norm();
  for (size_t i = 0; i + 1 < n; ++i) {
    auto signed_residual = [&](size_t j) { return (D[j] - D[i]) - delta; };
    // k: the first j > i whose residual is >= 0.
    const size_t k = FirstWhereNot(i + 1, n, [&](size_t j) { return signed_residual(j) < 0.0; });
    size_t best = k;
    if (k > i + 1) {
      // Below zero the best is the value just before k, at its first index.
      const double below = signed_residual(k - 1);
      const size_t m =
          FirstWhereNot(i + 1, k, [&](size_t j) { return signed_residual(j) < below; });
      if (k == n || -below <= signed_residual(k)) best = m;
    }
    if (std::abs(signed_residual(best)) > tol) continue;
    pairs.emplace_back(i, best);
  }
  return pairs;
}

Pairs PairsByAngle(const std::vector<Eigen::Matrix3d>& R, double delta_rad, double tol_rad,
                   bool all_pairs) {
  Pairs pairs;
  const size_t n = R.size();
  if (!all_pairs) {
    // Angles between successive poses accumulate from pose 0; a pair closes
    // when the sum reaches delta and the next one starts where it closed.
    double accumulated = 0.0;
    size_t start = 0;
    for (size_t i = 0; i + 1 < n; ++i) {
      accumulated += RotationAngleRad(R[i].transpose() * R[i + 1]);
      if (accumulated >= delta_rad) {
        pairs.emplace_back(start, i + 1);
        accumulated = 0.0;
        start = i + 1;
      }
    }
    return pairs;
  }

  // Every pair whose direct relative angle is within tolerance: O(n^2) by
  // definition, as evo. Quaternions once per pose, as scipy composes them.
  const double lower = delta_rad - tol_rad;
  const double upper = delta_rad + tol_rad;
  std::vector<Eigen::Quaterniond> quats(n);
  for (size_t k = 0; k < n; ++k) quats[k] = QuaternionFromMatrix(R[k]);
  for (size_t i = 0; i + 1 < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      const double angle = RelativeAngleRad(quats[i], quats[j]);
      if (lower <= angle && angle <= upper) pairs.emplace_back(i, j);
    }
  }
  return pairs;
}

}  // namespace

absl::StatusOr<Pairs> SelectRpePairs(const Trajectory& est, const RpeOptions& options) {
  const double delta = options.delta;
  const std::string_view unit = DeltaUnitName(options.delta_unit);
  if (!std::isfinite(delta) || delta <= 0.0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("RPE delta must be a positive number, got %g (%s)", delta, unit));
  }
  if (!std::isfinite(options.rel_delta_tol) || options.rel_delta_tol < 0.0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "RPE rel_delta_tol must be a non-negative number, got %g", options.rel_delta_tol));
  }

  Pairs pairs;
  switch (options.delta_unit) {
    case DeltaUnit::kFrames: {
      if (delta != std::floor(delta)) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "RPE delta must be a whole number of frames, got %g", delta));
      }
      const size_t frames = delta >= static_cast<double>(est.size())
                                ? est.size()
                                : static_cast<size_t>(delta);
      pairs = PairsByIndex(est.size(), frames, options.all_pairs);
      break;
    }
    case DeltaUnit::kMeters:
      pairs = PairsByPath(est.positions, delta, delta * options.rel_delta_tol, options.all_pairs);
      break;
    case DeltaUnit::kDegrees:
    case DeltaUnit::kRadians: {
      // Angle-axis angles lie in [0, pi]; evo rejects a delta outside it.
      const bool degrees = options.delta_unit == DeltaUnit::kDegrees;
      const double bound = degrees ? 180.0 : std::numbers::pi;
      if (delta > bound) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "RPE delta angle must be within (0, %g] %s, got %g", bound, unit, delta));
      }
      const double to_rad = degrees ? std::numbers::pi / 180.0 : 1.0;
      pairs = PairsByAngle(est.rotations, delta * to_rad, delta * options.rel_delta_tol * to_rad,
                           options.all_pairs);
      break;
    }
  }

  if (pairs.empty()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "RPE delta = %g (%s) produced no pose pairs among %d poses; try a smaller delta%s", delta,
        unit, est.size(), options.all_pairs ? " or a larger rel_delta_tol" : ""));
  }
  return pairs;
}

}  // namespace gtbench
