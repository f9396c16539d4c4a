#include "services/fusion/fuse.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <type_traits>

#include "common/geometry/angles.h"
#include "common/stats/distributions.h"
#include "common/strings/str_cat.h"
#include "services/fusion/planar_model.h"
#include "services/fusion/rts_smoother.h"
#include "services/fusion/spatial_model.h"

namespace gtbench::fusion {
namespace {

enum class Kind : uint8_t { kPose3, kPose6, kWheel, kTwist };

// One measurement on the reference clock. 24 bytes; one per input row.
struct Event {
  int64_t t_ns;
  uint32_t row;
  uint32_t node;    // set by the forward pass
  uint32_t source;  // index into the report's sources
  uint16_t index;   // within its kind
  Kind kind;
};

enum Decision : uint8_t { kGate, kAccept, kReject };

// Everything the passes share, built once from the inputs.
struct Prepared {
  std::vector<Event> events;
  std::vector<std::vector<WheelSpeeds>> wheel_speeds;  // [wheel source][row]; row 0 unused
  std::vector<SourceReport> reports;
  std::vector<int64_t> input_stamps;  // every mapped row stamp, sorted
};

void Prepare(const FuseInputs& in, Prepared* p) {
  size_t total = 0;
  for (const auto& s : in.pose3) total += s.rows.size();
  for (const auto& s : in.pose6) total += s.rows.size();
  for (const auto& s : in.wheels) total += s.rows.size();
  for (const auto& s : in.twists) total += s.rows.size();
  p->events.reserve(total);
  p->input_stamps.reserve(total);
  auto add_report = [&](const std::string& name, const char* kind, size_t rows,
                        const ClockModel& clock) {
    SourceReport r;
    r.name = name;
    r.kind = kind;
    r.rows = rows;
    r.clock = clock;
    p->reports.push_back(std::move(r));
    return static_cast<uint32_t>(p->reports.size() - 1);
  };
  for (size_t i = 0; i < in.pose3.size(); ++i) {
    const auto& s = in.pose3[i];
    const uint32_t id = add_report(s.name, "pose3", s.rows.size(), s.clock);
    for (size_t r = 0; r < s.rows.size(); ++r) {
      const int64_t t = s.clock.ToReferenceNs(s.rows[r].stamp_ns);
      p->events.push_back({t, static_cast<uint32_t>(r), 0, id, static_cast<uint16_t>(i), Kind::kPose3});
      p->input_stamps.push_back(t);
    }
  }
  for (size_t i = 0; i < in.pose6.size(); ++i) {
    const auto& s = in.pose6[i];
    const uint32_t id = add_report(s.name, "pose6", s.rows.size(), s.clock);
    for (size_t r = 0; r < s.rows.size(); ++r) {
      const int64_t t = s.clock.ToReferenceNs(s.rows[r].stamp_ns);
      p->events.push_back({t, static_cast<uint32_t>(r), 0, id, static_cast<uint16_t>(i), Kind::kPose6});
      p->input_stamps.push_back(t);
    }
  }
  p->wheel_speeds.resize(in.wheels.size());
  for (size_t i = 0; i < in.wheels.size(); ++i) {
    const WheelSource& s = in.wheels[i];
    const uint32_t id = add_report(s.name, "wheel", s.rows.size(), s.clock);
    const double metres_per_tick =
        std::numbers::pi * s.geometry.wheel_diameter_m / s.geometry.ticks_per_revolution;
    auto& speeds = p->wheel_speeds[i];
    speeds.resize(s.rows.size());
    int64_t previous = 0;
    for (size_t r = 0; r < s.rows.size(); ++r) {
      const int64_t t = s.clock.ToReferenceNs(s.rows[r].stamp_ns);
      p->input_stamps.push_back(t);
      if (r > 0 && t > previous) {
        // A mean speed over the interval, placed at its middle where it is
        // the velocity of a constant-acceleration motion.
        const double dt = 1e-9 * static_cast<double>(t - previous);
        WheelSpeeds& w = speeds[r];
        w.left_mps = metres_per_tick * static_cast<double>(s.rows[r].left_ticks -
                                                           s.rows[r - 1].left_ticks) / dt;
        w.right_mps = metres_per_tick * static_cast<double>(s.rows[r].right_ticks -
                                                            s.rows[r - 1].right_ticks) / dt;
        w.nominal_base_m = s.geometry.wheel_base_m;
        w.tick_mps = metres_per_tick / dt;
        p->events.push_back({previous + (t - previous) / 2, static_cast<uint32_t>(r), 0, id,
                             static_cast<uint16_t>(i), Kind::kWheel});
      }
      previous = t;
    }
  }
  for (size_t i = 0; i < in.twists.size(); ++i) {
    const auto& s = in.twists[i];
    const uint32_t id = add_report(s.name, "twist", s.rows.size(), s.clock);
    int64_t previous = 0;
    for (size_t r = 0; r < s.rows.size(); ++r) {
      const int64_t t = s.clock.ToReferenceNs(s.rows[r].stamp_ns);
      p->input_stamps.push_back(t);
      const int64_t mid = r > 0 && t > previous ? previous + (t - previous) / 2 : t;
      p->events.push_back({mid, static_cast<uint32_t>(r), 0, id, static_cast<uint16_t>(i), Kind::kTwist});
      previous = t;
    }
  }
  std::stable_sort(p->events.begin(), p->events.end(),
                   [](const Event& a, const Event& b) { return a.t_ns < b.t_ns; });
  std::sort(p->input_stamps.begin(), p->input_stamps.end());
  p->input_stamps.erase(std::unique(p->input_stamps.begin(), p->input_stamps.end()),
                        p->input_stamps.end());
}

PlanarPose PlanarOf(int64_t t, const SE3& T) { return {t, T.t.x(), T.t.y(), YawOf(T.R)}; }

template <class Model>
class Fusion {
 public:
  using Smoother = RtsSmoother<Model>;
  using State = typename Model::State;
  using Mat = typename Model::Mat;
  static constexpr int N = Model::kDim;

  Fusion(const FuseInputs& in, const FuseSettings& settings, Prepared* prep)
      : in_(in), settings_(settings), prep_(*prep), smoother_(settings.motion) {
    for (int dof = 1; dof <= 6; ++dof) {
      gate_[dof] = gtbench::ChiSquareQuantile(settings.gate_probability, dof);
    }
  }

  absl::StatusOr<FuseOutput> Run() {
    std::vector<Event>& events = prep_.events;
    const auto first_pose = std::find_if(events.begin(), events.end(), [](const Event& e) {
      return e.kind == Kind::kPose3 || e.kind == Kind::kPose6;
    });
    if (first_pose == events.end()) {
      return absl::FailedPreconditionError(
          "fusion needs at least one pose row (--pose3 or --pose6) to anchor the trajectory");
    }
    x0_ = InitialState(*first_pose);
    std::vector<uint8_t> decision(events.size(), kGate), used(events.size(), 0);
    FuseOutput out;
    Pass(decision, &used, &out.report);
    if (settings_.regate_with_smoothed) {
      std::vector<float> d2(events.size(), 0.0f);
      std::vector<uint8_t> dof(events.size(), 0);
      for (size_t i = 0; i < events.size(); ++i) {
        const Event& e = events[i];
        WithMeasurement(e, smoother_.node_state(e.node), [&](const auto& m) {
          const double d = Mahalanobis2(m, smoother_.node_covariance(e.node));
          decision[i] = d <= Gate(m) ? kAccept : kReject;
          d2[i] = static_cast<float>(d);
          dof[i] = static_cast<uint8_t>(Rows(m.y));
        });
      }
      if (settings_.regate_window_s > 0) RejectInconsistentRuns(d2, dof, &decision);
      Pass(decision, &used, &out.report);
    }
    Report(used, &out.report);
    Output(&out);
    return out;
  }

 private:
  template <class M>
  static constexpr int Rows(const M&) {
    return static_cast<int>(M::RowsAtCompileTime);
  }
  template <class L>
  double Gate(const L& m) const {
    return gate_[Rows(m.y)];
  }
  template <class L>
  static double Mahalanobis2(const L& m, const Mat& P) {
    const auto S = (m.H * P * m.H.transpose() + m.R).eval();
    return m.y.dot(S.ldlt().solve(m.y));
  }

  // The run test of FuseSettings::regate_window_s. The yardstick is each
  // source's own median d^2 / dof (over the median of chi^2(dof) / dof, so a
  // typical window scores ~1), not the chi^2: distances against the smoothed
  // estimate run below it (the estimate took each row in), a source's stated
  // noise can be generous throughout (the wheels' slip allowance is ~30x the
  // real variance in the simulation, hiding a slip completely), and
  // neighbouring residuals are correlated, so a window sum is not chi^2
  // anyway. The median is not moved by the runs it is meant to find.
  // Simulation: healthy windows score ~1-2 (90 % quantile; pose sources' at
  // most ~4), the wheel slip's ~80; a car's wheels in turns up to ~45.
  void RejectInconsistentRuns(const std::vector<float>& d2, const std::vector<uint8_t>& dof,
                              std::vector<uint8_t>* decision) const {
    const std::vector<Event>& events = prep_.events;
    const int64_t half_ns = static_cast<int64_t>(0.5e9 * settings_.regate_window_s);
    std::vector<std::vector<size_t>> rows_of(prep_.reports.size());
    for (size_t i = 0; i < events.size(); ++i) {
      if ((*decision)[i] == kAccept) rows_of[events[i].source].push_back(i);
    }
    std::vector<uint8_t> out = *decision;
    for (const std::vector<size_t>& rows : rows_of) {
      if (rows.size() < 20) continue;  // too few for a typical misfit
      std::vector<double> per_dof;
      per_dof.reserve(rows.size());
      for (const size_t i : rows) per_dof.push_back(d2[i] / dof[i]);
      std::nth_element(per_dof.begin(), per_dof.begin() + per_dof.size() / 2, per_dof.end());
      const int k = dof[rows.front()];  // one kind per source
      const double scale = per_dof[per_dof.size() / 2] / (gtbench::ChiSquareQuantile(0.5, k) / k);
      if (!(scale > 0)) continue;
      // Window [lo, hi) of the source's accepted rows around row r.
      size_t lo = 0, hi = 0;
      double sum = 0;
      int sum_dof = 0;
      for (size_t r = 0; r < rows.size(); ++r) {
        const int64_t t = events[rows[r]].t_ns;
        while (hi < rows.size() && events[rows[hi]].t_ns <= t + half_ns) {
          sum += d2[rows[hi]] / scale;
          sum_dof += dof[rows[hi]];
          ++hi;
        }
        while (events[rows[lo]].t_ns < t - half_ns) {
          sum -= d2[rows[lo]] / scale;
          sum_dof -= dof[rows[lo]];
          ++lo;
        }
        if (hi - lo >= 3 && sum > settings_.regate_window_ratio * sum_dof) out[rows[r]] = kReject;
      }
    }
    *decision = std::move(out);
  }

  template <class Fn>
  void WithMeasurement(const Event& e, const State& x, Fn&& fn) const {
    switch (e.kind) {
      case Kind::kPose3: fn(Model::Pose3(x, in_.pose3[e.index].rows[e.row])); break;
      case Kind::kPose6: fn(Model::Pose6(x, in_.pose6[e.index].rows[e.row])); break;
      case Kind::kWheel:
        fn(Model::Wheels(x, prep_.wheel_speeds[e.index][e.row], settings_.odometry));
        break;
      case Kind::kTwist: fn(Model::Twist(x, in_.twists[e.index].rows[e.row], settings_.odometry)); break;
    }
  }

  State InitialState(const Event& e) const {
    if (e.kind == Kind::kPose3) {
      const Pose3Row& r = in_.pose3[e.index].rows[e.row];
      return Model::FromPlanar(r.x, r.y, r.theta);
    }
    const SE3& T = in_.pose6[e.index].rows[e.row].T_world_body;
    if constexpr (std::is_same_v<Model, SpatialModel>) {
      State x;
      x.T = T;
      return x;
    } else {
      return Model::FromPlanar(T.t.x(), T.t.y(), YawOf(T.R));
    }
  }

  Mat InitialCovariance() const {
    Mat P = Mat::Zero();
    const double wheel = settings_.wheel_param_prior_std * settings_.wheel_param_prior_std;
    const double pi2 = std::numbers::pi * std::numbers::pi;
    if constexpr (std::is_same_v<Model, SpatialModel>) {
      P.diagonal() << 100, 100, 100, 1, 1, pi2, 4, 4, 4, 1, 1, 1, 0, 0;
    } else {
      P.diagonal() << 100, 100, pi2, 4, 1, 1, 0, 0;
    }
    P(N - 2, N - 2) = settings_.odometry.estimate_wheel_scale ? wheel : 1e-10;
    P(N - 1, N - 1) = settings_.odometry.estimate_wheel_base ? wheel : 1e-10;
    return P;
  }

  Mat RecoveryNoise() const {
    Mat Q = Mat::Zero();
    const double p2 = settings_.recover_position_std_m * settings_.recover_position_std_m;
    const double h2 = settings_.recover_heading_std_rad * settings_.recover_heading_std_rad;
    if constexpr (std::is_same_v<Model, SpatialModel>) {
      Q.diagonal().template head<6>() << p2, p2, p2, h2, h2, h2;
      Q.diagonal().template segment<6>(6).setConstant(0.25);
    } else {
      Q.diagonal().template head<6>() << p2, p2, h2, 0.25, 0.25, 0.25;
    }
    return Q;
  }

  void Pass(const std::vector<uint8_t>& decision, std::vector<uint8_t>* used, FuseReport* report) {
    std::vector<Event>& events = prep_.events;
    smoother_.Reserve(events.size());
    smoother_.Start(events.front().t_ns, x0_, InitialCovariance());
    size_t gated_run = 0;
    int64_t last_accepted_pose_ns = events.front().t_ns;
    report->recoveries = 0;
    for (size_t i = 0; i < events.size(); ++i) {
      Event& e = events[i];
      smoother_.AdvanceTo(e.t_ns);
      e.node = static_cast<uint32_t>(smoother_.size() - 1);
      if (decision[i] == kReject) {
        (*used)[i] = 0;
        continue;
      }
      WithMeasurement(e, smoother_.state(), [&](const auto& m) {
        const double gate =
            decision[i] == kAccept ? std::numeric_limits<double>::infinity() : Gate(m);
        bool applied = false;
        smoother_.Update(m.y, m.H, m.R, gate, &applied);
        (*used)[i] = applied;
      });
      if (e.kind != Kind::kPose3 && e.kind != Kind::kPose6) continue;
      if ((*used)[i]) {
        gated_run = 0;
        last_accepted_pose_ns = e.t_ns;
      } else if (++gated_run >= static_cast<size_t>(settings_.recover_after_rows) &&
                 e.t_ns - last_accepted_pose_ns >= settings_.recover_after_ns) {
        smoother_.AddNoiseToNextPrediction(RecoveryNoise());
        ++report->recoveries;
        gated_run = 0;
      }
    }
    smoother_.Finish();
    if (!in_.validation.empty()) report->filter = Validate(in_.validation, Interpolator());
    smoother_.Smooth();
    if (!in_.validation.empty()) report->smoother = Validate(in_.validation, Interpolator());
  }

  // Where node k <= t <= node k + 1: k and the fraction s, or nothing outside.
  bool Bracket(int64_t t, size_t* k, double* s) const {
    const std::vector<int64_t>& stamps = smoother_.stamps();
    if (stamps.empty() || t < stamps.front() || t > stamps.back()) return false;
    const auto it = std::upper_bound(stamps.begin(), stamps.end(), t);
    if (it == stamps.end()) {
      *k = stamps.size() - 1;
      *s = 0.0;
      return true;
    }
    *k = static_cast<size_t>(it - stamps.begin()) - 1;
    *s = static_cast<double>(t - stamps[*k]) / static_cast<double>(*it - stamps[*k]);
    return true;
  }

  State StateAt(size_t k, double s) const {
    if (s == 0.0) return smoother_.node_state(k);
    return Model::Interpolate(smoother_.node_state(k), smoother_.node_state(k + 1), s);
  }

  std::function<std::optional<PlanarPose>(int64_t)> Interpolator() const {
    return [this](int64_t t) -> std::optional<PlanarPose> {
      size_t k;
      double s;
      if (!Bracket(t, &k, &s)) return std::nullopt;
      return Model::ToPlanar(StateAt(k, s), t);
    };
  }

  void Report(const std::vector<uint8_t>& used, FuseReport* report) {
    std::vector<SourceReport>& sources = prep_.reports;
    std::vector<std::vector<double>> sum_sq(sources.size());
    std::vector<double> nis(sources.size(), 0.0);
    for (size_t i = 0; i < prep_.events.size(); ++i) {
      const Event& e = prep_.events[i];
      SourceReport& r = sources[e.source];
      if (!used[i]) {
        ++r.rows_gated;
        continue;
      }
      ++r.rows_used;
      WithMeasurement(e, smoother_.node_state(e.node), [&](const auto& m) {
        const int rows = Rows(m.y);
        nis[e.source] += Mahalanobis2(m, smoother_.node_covariance(e.node)) / rows;
        std::vector<double>& acc = sum_sq[e.source];
        acc.resize(rows, 0.0);
        for (int c = 0; c < rows; ++c) acc[c] += m.y(c) * m.y(c);
      });
    }
    for (size_t s = 0; s < sources.size(); ++s) {
      SourceReport& r = sources[s];
      if (r.rows_used > 0) {
        r.nis_mean = nis[s] / r.rows_used;
        for (double v : sum_sq[s]) r.residual_rms.push_back(std::sqrt(v / r.rows_used));
      }
    }
    if (!in_.validation.empty()) {
      size_t s = 0;
      for (const auto& src : in_.pose3) {
        std::vector<PlanarPose> rows;
        rows.reserve(src.rows.size());
        for (const Pose3Row& r : src.rows) {
          rows.push_back({src.clock.ToReferenceNs(r.stamp_ns), r.x, r.y, r.theta});
        }
        sources[s++].validation =
            ValidateRows(rows, in_.validation, settings_.validation_max_gap_ns);
      }
      for (const auto& src : in_.pose6) {
        std::vector<PlanarPose> rows;
        rows.reserve(src.rows.size());
        for (const Pose6Row& r : src.rows) {
          rows.push_back(PlanarOf(src.clock.ToReferenceNs(r.stamp_ns), r.T_world_body));
        }
        sources[s++].validation =
            ValidateRows(rows, in_.validation, settings_.validation_max_gap_ns);
      }
    }
    report->sources = sources;
    report->nodes = smoother_.size();
    report->bytes_per_node =
        Smoother::kBytesPerNode + (prep_.events.size() * sizeof(Event)) / smoother_.size();
    const State& last = smoother_.node_state(smoother_.size() - 1);
    report->wheel_scale_and_base = {last.wheel_scale, last.base_factor};
  }

  void Output(FuseOutput* out) const {
    const std::vector<int64_t>& stamps =
        in_.output_stamps_ns.empty() ? prep_.input_stamps : in_.output_stamps_ns;
    constexpr int D = Model::kOutputCovDim;
    out->covariance_dim = D;
    out->stamps_ns.reserve(stamps.size());
    out->poses.reserve(stamps.size());
    out->covariances.reserve(stamps.size() * D * D);
    for (const int64_t t : stamps) {
      size_t k;
      double s;
      if (!Bracket(t, &k, &s)) {
        ++out->report.output_stamps_skipped;
        continue;
      }
      const State x = StateAt(k, s);
      Mat P = smoother_.node_covariance(k);
      if (s != 0.0) P = (1.0 - s) * P + s * smoother_.node_covariance(k + 1);
      const Eigen::Matrix<double, D, D> C = Model::OutputCovariance(x, P);
      out->stamps_ns.push_back(t);
      out->poses.push_back(Model::ToSE3(x));
      for (int r = 0; r < D; ++r) {
        for (int c = 0; c < D; ++c) out->covariances.push_back(C(r, c));
      }
    }
  }

  const FuseInputs& in_;
  const FuseSettings& settings_;
  Prepared& prep_;
  Smoother smoother_;
  State x0_;
  std::array<double, 7> gate_{};
};

}  // namespace

absl::StatusOr<FuseOutput> FuseSources(const FuseInputs& inputs, const FuseSettings& settings) {
  if (!(settings.gate_probability > 0.0 && settings.gate_probability < 1.0)) {
    return absl::InvalidArgumentError("gate_probability must be in (0, 1)");
  }
  Prepared prep;
  Prepare(inputs, &prep);
  if (prep.events.size() > settings.max_nodes) {
    const size_t per_node = settings.planar ? RtsSmoother<PlanarModel>::kBytesPerNode
                                            : RtsSmoother<SpatialModel>::kBytesPerNode;
    return absl::ResourceExhaustedError(
        StrCat(prep.events.size(), " measurement events would make up to as many smoother nodes (",
               per_node, " B each, ", prep.events.size() * per_node >> 20,
               " MiB); the limit is max_nodes = ", settings.max_nodes,
               ": fuse a shorter span"));
  }
  if (settings.planar) return Fusion<PlanarModel>(inputs, settings, &prep).Run();
  return Fusion<SpatialModel>(inputs, settings, &prep).Run();
}

}  // namespace gtbench::fusion
