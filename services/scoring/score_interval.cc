#include "services/scoring/score_interval.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "common/geometry/se3.h"

namespace gtbench {
namespace {

uint64_t SplitMix64(uint64_t* state) {
  uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Standard normal deviates, two per Box-Muller step.
class NormalSource {
 public:
  explicit NormalSource(uint64_t seed) : state_(seed) {}
  double Next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    // u1 in (0, 1], so the log is finite.
    const double u1 = (static_cast<double>(SplitMix64(&state_) >> 11) + 1.0) * 0x1.0p-53;
    const double u2 = static_cast<double>(SplitMix64(&state_) >> 11) * 0x1.0p-53;
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 2.0 * std::numbers::pi * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }

 private:
  uint64_t state_;
  double spare_ = 0;
  bool has_spare_ = false;
};

template <int D>
void Factor(const double* block, double* out) {
  using Matrix = Eigen::Matrix<double, D, D, Eigen::RowMajor>;
  const Matrix sigma = Eigen::Map<const Matrix>(block);
  Eigen::Map<Eigen::Matrix<double, D, D>> L(out);
  if (sigma.isZero(0)) {
    L.setZero();
    return;
  }
  const Eigen::LLT<Eigen::Matrix<double, D, D>> llt(sigma);
  if (llt.info() == Eigen::Success) {
    L = llt.matrixL();
    return;
  }
  // Semi-definite: V sqrt(max(lambda, 0)), also a square root of sigma.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, D, D>> eigen(sigma);
  L = eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

template <int D>
Eigen::Matrix<double, D, 1> Sample(const double* factor, NormalSource& normal) {
  Eigen::Matrix<double, D, 1> z;
  for (int k = 0; k < D; ++k) z(k) = normal.Next();
  return Eigen::Map<const Eigen::Matrix<double, D, D>>(factor) * z;
}

double Percentile(const std::vector<double>& sorted, double percent) {
  const double h = (static_cast<double>(sorted.size()) - 1) * percent / 100.0;
  const size_t lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(sorted.size() - 1, lo + 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

}  // namespace

int DrawCount(size_t gt_poses, const ScoreIntervalOptions& options) {
  if (options.draws <= 0) return 0;
  if (gt_poses == 0 || options.max_draw_poses <= 0) return options.draws;
  const int64_t affordable = options.max_draw_poses / static_cast<int64_t>(gt_poses);
  const int64_t floor = std::min<int64_t>(options.draws, std::max(options.min_draws, 1));
  return static_cast<int>(std::clamp<int64_t>(affordable, floor, options.draws));
}

uint64_t IntervalSeed(int64_t submission_id, std::string_view sequence_id, int64_t gt_version) {
  // FNV-1a over the three, then mixed: stable across builds and platforms.
  uint64_t h = 0xCBF29CE484222325ull;
  auto mix = [&h](uint8_t byte) { h = (h ^ byte) * 0x100000001B3ull; };
  for (int k = 0; k < 8; ++k) mix(static_cast<uint8_t>(static_cast<uint64_t>(submission_id) >> (8 * k)));
  for (char c : sequence_id) mix(static_cast<uint8_t>(c));
  mix(0);
  for (int k = 0; k < 8; ++k) mix(static_cast<uint8_t>(static_cast<uint64_t>(gt_version) >> (8 * k)));
  return SplitMix64(&h);
}

GroundTruthSampler::GroundTruthSampler(const Trajectory& gt, const PoseCovariances& covariances)
    : gt_(gt), dim_(covariances.dim) {
  const size_t block = static_cast<size_t>(dim_ * dim_);
  factors_.resize(gt.size() * block);
  for (size_t i = 0; i < gt.size(); ++i) {
    if (dim_ == 3) Factor<3>(covariances.values.data() + i * block, factors_.data() + i * block);
    else Factor<6>(covariances.values.data() + i * block, factors_.data() + i * block);
  }
}

Trajectory GroundTruthSampler::Draw(uint64_t seed, int draw_index) const {
  uint64_t stream = seed ^ (0xD1B54A32D192ED03ull * static_cast<uint64_t>(draw_index + 1));
  NormalSource normal(SplitMix64(&stream));
  Trajectory out = gt_;
  const size_t block = static_cast<size_t>(dim_ * dim_);
  for (size_t i = 0; i < out.size(); ++i) {
    const double* factor = factors_.data() + i * block;
    if (dim_ == 3) {
      const Eigen::Vector3d e = Sample<3>(factor, normal);
      out.positions[i].x() += e(0);
      out.positions[i].y() += e(1);
      out.rotations[i] = Eigen::AngleAxisd(e(2), Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                         out.rotations[i];
    } else {
      const SE3 E = ExpSE3(Sample<6>(factor, normal));
      out.positions[i] += out.rotations[i] * E.t;
      out.rotations[i] = out.rotations[i] * E.R;
    }
  }
  return out;
}

std::optional<ScoreInterval> BootstrapInterval(std::vector<double> draws, double point,
                                               const ScoreIntervalOptions& options) {
  if (draws.empty()) return std::nullopt;
  std::sort(draws.begin(), draws.end());
  const double low_draw = Percentile(draws, options.low_percentile);
  const double high_draw = Percentile(draws, options.high_percentile);
  ScoreInterval interval{2 * point - high_draw, 2 * point - low_draw};
  // Error statistics are not negative: neither is their interval.
  if (point >= 0 && draws.front() >= 0) interval.low = std::max(interval.low, 0.0);
  interval.low = std::min(interval.low, point);
  interval.high = std::max(interval.high, point);
  return interval;
}

}  // namespace gtbench
