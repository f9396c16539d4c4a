// The EKF forward pass and Rauch-Tung-Striebel backward pass on a manifold
// state (a Model supplies the group: Plus/Minus in the tangent space, the
// motion model with its Jacobian). One node per distinct stamp; every
// measurement is an update at the current node.
//
// The backward pass uses what the forward pass stored: the predicted prior
// x_{k+1|k}, P_{k+1|k}, and the gain G_k = P_k|k F_k^T P_{k+1|k}^-1 with F_k
// the Jacobian at the stored filtered mean x_k|k (the forward pass's own
// linearisation point, so the same F_k; computing it again there costs less
// than storing 8x8 gains, which were a third of the memory). Means stay in
// double; covariances are stored as float (~1e-7 relative, far below any
// covariance's own accuracy).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "common/trajectory/fresh_memory.h"

namespace gtbench::fusion {

template <class Model>
class RtsSmoother {
 public:
  static constexpr int N = Model::kDim;
  static constexpr int kTri = N * (N + 1) / 2;
  using State = typename Model::State;
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  using Params = typename Model::Params;

  // Bytes stored per node: stamp, two means and two triangles.
  static constexpr size_t kBytesPerNode =
      sizeof(int64_t) + 2 * sizeof(State) + 2 * kTri * sizeof(float);

  explicit RtsSmoother(const Params& params) : params_(params) {}

  // The node arrays are written front to back once: advised as fresh
  // buffers, they are backed in one go instead of a page fault per 4 KiB
  // (a fifth of the time at 10^6 nodes on this VM).
  void Reserve(size_t nodes) {
    stamps_.reserve(nodes);
    x_filt_.reserve(nodes);
    x_pred_.reserve(nodes);
    P_filt_.reserve(nodes);
    P_pred_.reserve(nodes);
    internal::AdviseFreshBuffer(stamps_);
    internal::AdviseFreshBuffer(x_filt_);
    internal::AdviseFreshBuffer(x_pred_);
    internal::AdviseFreshBuffer(P_filt_);
    internal::AdviseFreshBuffer(P_pred_);
  }

  void Start(int64_t stamp_ns, const State& x0, const Mat& P0) {
    x_ = x0;
    P_ = P0;
    stamps_.assign(1, stamp_ns);
    x_pred_.assign(1, x0);
    P_pred_.assign(1, Pack(P0));
    x_filt_.clear();
    P_filt_.clear();
  }

  // Predicts to stamp_ns, adding a node when it is later than the current one.
  // Precondition: stamp_ns >= the current stamp.
  void AdvanceTo(int64_t stamp_ns) {
    if (stamp_ns == stamps_.back()) return;
    const double dt = 1e-9 * static_cast<double>(stamp_ns - stamps_.back());
    Mat F, Q;
    const State x_pred = Model::Predict(x_, dt, params_, &F, &Q);
    if (has_extra_noise_) {
      Q += extra_noise_;
      has_extra_noise_ = false;
    }
    // lazyProduct: Eigen sends fixed products of 8 and up through its blocked
    // GEMM, 3-4x slower than the plain loops at these sizes.
    Mat P_pred = F.lazyProduct(P_).lazyProduct(F.transpose()) + Q;
    P_pred = 0.5 * (P_pred + P_pred.transpose()).eval();
    x_filt_.push_back(x_);
    P_filt_.push_back(Pack(P_));
    stamps_.push_back(stamp_ns);
    x_pred_.push_back(x_pred);
    P_pred_.push_back(Pack(P_pred));
    x_ = x_pred;
    P_ = P_pred;
  }

  // One update at the current node. Returns the squared Mahalanobis distance
  // of the innovation; skips the update when it exceeds gate_d2.
  template <int M>
  double Update(const Eigen::Matrix<double, M, 1>& y, const Eigen::Matrix<double, M, N>& H,
                const Eigen::Matrix<double, M, M>& R, double gate_d2, bool* applied) {
    const Eigen::Matrix<double, N, M> PHt = P_ * H.transpose();
    const Eigen::Matrix<double, M, M> S = H * PHt + R;
    const Eigen::LDLT<Eigen::Matrix<double, M, M>> S_ldlt(S);
    const double d2 = y.dot(S_ldlt.solve(y));
    *applied = d2 <= gate_d2;
    if (!*applied) return d2;
    const Eigen::Matrix<double, N, M> K = S_ldlt.solve(PHt.transpose()).transpose();
    x_ = Model::Plus(x_, K * y);
    // Joseph form: stays symmetric and PSD under rounding.
    const Mat IKH = Mat::Identity() - K.lazyProduct(H);
    P_ = IKH.lazyProduct(P_).lazyProduct(IKH.transpose()) + K * R * K.transpose();
    return d2;
  }

  // Extra process noise for the next prediction: how the caller says the
  // filter has lost track (its stored prior, and so the smoother, see it).
  void AddNoiseToNextPrediction(const Mat& Q) {
    extra_noise_ = has_extra_noise_ ? (extra_noise_ + Q).eval() : Q;
    has_extra_noise_ = true;
  }

  const State& state() const { return x_; }
  const Mat& covariance() const { return P_; }

  // Stores the last node's filtered estimate; call after the last update.
  void Finish() {
    x_filt_.push_back(x_);
    P_filt_.push_back(Pack(P_));
  }

  // Backward pass in place: afterwards state(i)/covariance(i) are smoothed.
  void Smooth() {
    for (size_t k = stamps_.size() - 1; k-- > 0;) {
      // x_filt_[k] is still the filtered mean here (it is smoothed below).
      const double dt = 1e-9 * static_cast<double>(stamps_[k + 1] - stamps_[k]);
      Mat F, Q;
      Model::Predict(x_filt_[k], dt, params_, &F, &Q);
      const Mat P_k = Unpack(P_filt_[k]);
      const Mat P_pred = Unpack(P_pred_[k + 1]);
      // G = P F^T P_pred^-1, i.e. P_pred G^T = F P.
      const Mat G = Eigen::LDLT<Mat>(P_pred).solve(F.lazyProduct(P_k)).transpose();
      const Vec dx = Model::Minus(x_filt_[k + 1], x_pred_[k + 1]);  // angles wrapped
      const Mat dP = Unpack(P_filt_[k + 1]) - P_pred;
      x_filt_[k] = Model::Plus(x_filt_[k], G * dx);
      Mat P = P_k + G.lazyProduct(dP).lazyProduct(G.transpose());
      P_filt_[k] = Pack(0.5 * (P + P.transpose()));
    }
  }

  size_t size() const { return stamps_.size(); }
  int64_t stamp(size_t i) const { return stamps_[i]; }
  const std::vector<int64_t>& stamps() const { return stamps_; }
  const State& node_state(size_t i) const { return x_filt_[i]; }
  Mat node_covariance(size_t i) const { return Unpack(P_filt_[i]); }

 private:
  using Tri = std::array<float, kTri>;

  static Tri Pack(const Mat& P) {
    Tri t;
    int k = 0;
    for (int r = 0; r < N; ++r) {
      for (int c = r; c < N; ++c) t[k++] = static_cast<float>(P(r, c));
    }
    return t;
  }
  static Mat Unpack(const Tri& t) {
    Mat P;
    int k = 0;
    for (int r = 0; r < N; ++r) {
      for (int c = r; c < N; ++c) P(r, c) = P(c, r) = t[k++];
    }
    return P;
  }

  Params params_;
  Mat extra_noise_ = Mat::Zero();
  bool has_extra_noise_ = false;
  State x_;
  Mat P_;
  std::vector<int64_t> stamps_;
  std::vector<State> x_filt_, x_pred_;  // x_filt_ holds smoothed means after Smooth()
  std::vector<Tri> P_filt_, P_pred_;
};

}  // namespace gtbench::fusion
