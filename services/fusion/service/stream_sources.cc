#include "services/fusion/service/stream_sources.h"

#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <vector>

#include "common/geometry/angles.h"
#include "common/geometry/se3.h"
#include "common/geometry/so3.h"
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "common/strings/text_safety.h"
#include "services/fusion/station_chain.h"

namespace gtbench::fusion {
namespace {

constexpr int64_t kDefaultTripletWindowNs = 2'000'000'000;
constexpr double kDefaultPrismSigmaM = 0.002;

std::string Where(const v1::FusionSource& source, const v1::Acquisition& a) {
  return StrCat(source.stream(), ": sequence number ", a.sequence_number());
}

// A covariance of `dim` x `dim`, finite, symmetric within 1e-9 relative, with
// non-negative variances (the smoother checks definiteness).
template <int D>
absl::StatusOr<Eigen::Matrix<double, D, D>> ReadCovariance(const v1::Covariance& c,
                                                           std::string_view where) {
  if (c.values_size() != D * D) {
    return absl::InvalidArgumentError(
        StrCat(where, ": covariance has ", c.values_size(), " values, not ", D * D));
  }
  Eigen::Matrix<double, D, D> m;
  for (int r = 0; r < D; ++r) {
    for (int k = 0; k < D; ++k) m(r, k) = c.values(r * D + k);
  }
  if (!m.allFinite()) return absl::InvalidArgumentError(StrCat(where, ": covariance not finite"));
  const double scale = std::max(1e-300, m.diagonal().cwiseAbs().maxCoeff());
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale || m.diagonal().minCoeff() < 0) {
    return absl::InvalidArgumentError(
        StrCat(where, ": covariance not symmetric with non-negative variances"));
  }
  return m;
}

template <int D>
absl::StatusOr<Eigen::Matrix<double, D, D>> CovarianceOrDefault(const v1::Covariance& c,
                                                                const v1::FusionSource& source,
                                                                std::string_view where) {
  if (c.values_size() > 0) return ReadCovariance<D>(c, where);
  if (source.default_covariance().values_size() == 0) {
    return absl::InvalidArgumentError(
        StrCat(where, ": no covariance, and the source gives no default_covariance"));
  }
  return ReadCovariance<D>(source.default_covariance(),
                           StrCat(source.stream(), ": default_covariance"));
}

// Rows on one stamp: the first is kept (two gateways recording one device).
template <typename Row>
void DropRepeatedStamps(std::vector<Row>* rows) {
  std::vector<Row> kept;
  kept.reserve(rows->size());
  for (Row& row : *rows) {
    if (!kept.empty() && row.stamp_ns <= kept.back().stamp_ns) continue;
    kept.push_back(std::move(row));
  }
  *rows = std::move(kept);
}

// T_tracked_body of the source (identity when unset), checked.
absl::StatusOr<std::optional<SE3>> TrackedToBody(const v1::FusionSource& source) {
  if (!source.has_tracked_to_body()) return std::optional<SE3>();
  const v1::Pose& p = source.tracked_to_body();
  const Eigen::Vector4d q(p.qw(), p.qx(), p.qy(), p.qz());
  if (!q.allFinite() || std::abs(q.norm() - 1) > 1e-6 ||
      !Eigen::Vector3d(p.x(), p.y(), p.z()).allFinite()) {
    return absl::InvalidArgumentError(
        StrCat(source.stream(), ": tracked_to_body must be finite with a unit quaternion"));
  }
  SE3 T;
  T.R = Eigen::Quaterniond(p.qw(), p.qx(), p.qy(), p.qz()).toRotationMatrix();
  T.t = {p.x(), p.y(), p.z()};
  return std::optional<SE3>(T);
}

// Z = T Exp(e) gives Z X = (T X) Exp(Ad_{X^-1} e): the covariance follows.
void ApplyTrackedToBody(const std::optional<SE3>& X, std::vector<Pose6Row>* rows) {
  if (!X) return;
  const Matrix6d Ad = AdjointSE3(X->Inverse());
  for (Pose6Row& row : *rows) {
    row.T_world_body = row.T_world_body * *X;
    row.covariance = Ad * row.covariance * Ad.transpose();
  }
}

template <typename Row>
absl::StatusOr<Source<Row>> StartSource(const v1::FusionSource& source,
                                        std::span<const v1::Acquisition> acquisitions) {
  Source<Row> out;
  out.name = source.stream();
  GTB_ASSIGN_OR_RETURN(out.clock, MapClock(source, acquisitions));
  out.rows.reserve(acquisitions.size());
  return out;
}

// Poses after each station change re-expressed in the first station's
// frame, from the handover (the last pose before the move, the first after).
absl::Status ChainStationChanges(const v1::FusionSource& source,
                                 std::vector<StampedPose>* poses) {
  const auto& changes = source.prism_rig().station_change_ns();
  if (changes.empty()) return absl::OkStatus();
  std::vector<StationHandover> handovers;
  std::vector<size_t> first_of_station = {0};
  size_t i = 0;
  for (int c = 0; c < changes.size(); ++c) {
    if (c > 0 && changes[c] <= changes[c - 1]) {
      return absl::InvalidArgumentError(StrCat(source.stream(),
                                               ": prism_rig.station_change_ns must ascend"));
    }
    while (i < poses->size() && (*poses)[i].stamp_ns < changes[c]) ++i;
    if (i == first_of_station.back() || i == poses->size()) {
      return absl::InvalidArgumentError(
          StrCat(source.stream(), ": prism_rig.station_change_ns[", c, "] = ", changes[c],
                 ": no usable triplet ", i == poses->size() ? "after" : "before",
                 " it to hand the pose over between the stations"));
    }
    handovers.push_back({(*poses)[i - 1].T, (*poses)[i].T});
    first_of_station.push_back(i);
  }
  const std::vector<SE3> T_first = ChainStations(handovers);
  for (size_t k = 1; k < first_of_station.size(); ++k) {
    const size_t end = k + 1 < first_of_station.size() ? first_of_station[k + 1] : poses->size();
    for (size_t j = first_of_station[k]; j < end; ++j) (*poses)[j].T = T_first[k] * (*poses)[j].T;
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<ClockModel> MapClock(const v1::FusionSource& source,
                                    std::span<const v1::Acquisition> acquisitions) {
  if (source.latency_ns() < 0 || source.latency_ns() > int64_t{3600} * 1'000'000'000) {
    return absl::InvalidArgumentError(
        StrCat(source.stream(), ": latency_ns must be in [0, 1 h]"));
  }
  ClockModel identity;
  identity.latency_ns = source.latency_ns();
  if (source.clock() != v1::CLOCK_MAPPING_UNSPECIFIED &&
      source.clock() != v1::CLOCK_MAPPING_FIT_RECEIVE) {
    return identity;
  }
  std::vector<int64_t> device, receive;
  device.reserve(acquisitions.size());
  receive.reserve(acquisitions.size());
  for (const v1::Acquisition& a : acquisitions) {
    device.push_back(a.device_time_ns());
    receive.push_back(a.receive_time_ns());
  }
  auto fitted = FitClock(device, receive, source.latency_ns());
  if (!fitted.ok()) {
    return absl::InvalidArgumentError(
        StrCat(source.stream(), ": clock fit: ", fitted.status().message()));
  }
  return fitted;
}

int64_t RowStamp(const v1::FusionSource& source, const v1::Acquisition& a) {
  return source.clock() == v1::CLOCK_MAPPING_RECEIVE ? a.receive_time_ns() : a.device_time_ns();
}

absl::StatusOr<Source<Pose6Row>> Pose6Source(const v1::FusionSource& source,
                                             std::span<const v1::Acquisition> acquisitions) {
  GTB_ASSIGN_OR_RETURN(Source<Pose6Row> out, StartSource<Pose6Row>(source, acquisitions));
  for (const v1::Acquisition& a : acquisitions) {
    const v1::Pose& p = a.pose().pose();
    Pose6Row row;
    row.stamp_ns = RowStamp(source, a);
    row.T_world_body.t = Eigen::Vector3d(p.x(), p.y(), p.z());
    row.T_world_body.R =
        Eigen::Quaterniond(p.qw(), p.qx(), p.qy(), p.qz()).normalized().toRotationMatrix();
    GTB_ASSIGN_OR_RETURN(const Matrix6d fixed_axes,
                         CovarianceOrDefault<6>(a.pose().covariance(), source, Where(source, a)));
    // Z = Exp(e_fixed) T = T Exp(e_body) with e_body = (R^T rho, R^T phi) to
    // first order.
    Matrix6d to_body = Matrix6d::Zero();
    to_body.topLeftCorner<3, 3>() = row.T_world_body.R.transpose();
    to_body.bottomRightCorner<3, 3>() = row.T_world_body.R.transpose();
    row.covariance = to_body * fixed_axes * to_body.transpose();
    out.rows.push_back(std::move(row));
  }
  DropRepeatedStamps(&out.rows);
  GTB_ASSIGN_OR_RETURN(const std::optional<SE3> X, TrackedToBody(source));
  ApplyTrackedToBody(X, &out.rows);
  return out;
}

absl::StatusOr<Source<Pose3Row>> Pose3Source(const v1::FusionSource& source,
                                             std::span<const v1::Acquisition> acquisitions) {
  GTB_ASSIGN_OR_RETURN(Source<Pose3Row> out, StartSource<Pose3Row>(source, acquisitions));
  for (const v1::Acquisition& a : acquisitions) {
    const v1::PlanarPosePayload& p = a.planar_pose();
    Pose3Row row;
    row.stamp_ns = RowStamp(source, a);
    row.x = p.x_m();
    row.y = p.y_m();
    row.theta = WrapAngle(p.theta_rad());
    GTB_ASSIGN_OR_RETURN(row.covariance,
                         CovarianceOrDefault<3>(p.covariance(), source, Where(source, a)));
    out.rows.push_back(row);
  }
  DropRepeatedStamps(&out.rows);
  return out;
}

absl::StatusOr<WheelSource> WheelStreamSource(const v1::FusionSource& source,
                                              std::span<const v1::Acquisition> acquisitions) {
  const v1::WheelSpec& w = source.wheels();
  if (!(w.wheel_diameter_m() > 0 && w.wheel_diameter_m() < 100) ||
      !(w.wheel_base_m() > 0 && w.wheel_base_m() < 100) || w.ticks_per_revolution() <= 0 ||
      w.ticks_per_revolution() > (int64_t{1} << 32) || w.counter_bits() < 0 ||
      w.counter_bits() > 32) {
    return absl::InvalidArgumentError(
        StrCat(source.stream(), ": wheels: wheel_diameter_m and wheel_base_m in (0, 100) m, "
                                "ticks_per_revolution in [1, 2^32] and counter_bits in [0, 32] "
                                "are required"));
  }
  const int bits = w.counter_bits() == 0 ? 32 : w.counter_bits();
  const int64_t modulus = int64_t{1} << bits;
  WheelSource out;
  out.name = source.stream();
  out.geometry = {w.wheel_diameter_m(), w.ticks_per_revolution(), w.wheel_base_m()};
  GTB_ASSIGN_OR_RETURN(out.clock, MapClock(source, acquisitions));
  std::vector<int64_t> left, right;
  for (const v1::Acquisition& a : acquisitions) {
    if (a.odometry().left_count() >= modulus || a.odometry().right_count() >= modulus) {
      return absl::InvalidArgumentError(
          StrCat(Where(source, a), ": a counter beyond the ", bits, "-bit range"));
    }
    left.push_back(a.odometry().left_count());
    right.push_back(a.odometry().right_count());
  }
  // Encoders wrap their counters; the smoother wants cumulative ticks.
  const std::vector<int64_t> left_ticks = UnwrapCounter(left, modulus);
  const std::vector<int64_t> right_ticks = UnwrapCounter(right, modulus);
  for (size_t i = 0; i < acquisitions.size(); ++i) {
    out.rows.push_back({RowStamp(source, acquisitions[i]), left_ticks[i], right_ticks[i]});
  }
  DropRepeatedStamps(&out.rows);
  return out;
}

std::optional<Eigen::Vector3d> PrismPosition(const v1::PrismPayload& prism) {
  if (prism.has_coordinates()) {
    Eigen::Vector3d p(prism.e_m(), prism.n_m(), prism.h_m());
    if (p.allFinite()) return p;
    return std::nullopt;
  }
  const double s = prism.slope_distance_m();
  if (prism.angles_only() || !std::isfinite(s) || s <= 0 || !std::isfinite(prism.hz_rad()) ||
      !std::isfinite(prism.v_rad())) {
    return std::nullopt;
  }
  const double horizontal = s * std::sin(prism.v_rad());
  return Eigen::Vector3d(horizontal * std::sin(prism.hz_rad()),
                         horizontal * std::cos(prism.hz_rad()), s * std::cos(prism.v_rad()));
}

absl::StatusOr<PrismStreamResult> PrismSource(const v1::FusionSource& source,
                                              std::span<const v1::Acquisition> acquisitions) {
  const v1::PrismRigSpec& spec = source.prism_rig();
  PrismRig rig;
  if (spec.d01_m() != 0) rig.d01_m = spec.d01_m();
  if (spec.d12_m() != 0) rig.d12_m = spec.d12_m();
  if (spec.d20_m() != 0) rig.d20_m = spec.d20_m();
  if (spec.tolerance_m() != 0) rig.tolerance_m = spec.tolerance_m();
  rig.correct_order = !spec.reject_swapped_order();
  const int64_t window =
      spec.triplet_window_ns() != 0 ? spec.triplet_window_ns() : kDefaultTripletWindowNs;
  const double sigma = spec.prism_sigma_m() != 0 ? spec.prism_sigma_m() : kDefaultPrismSigmaM;
  for (double d : {rig.d01_m, rig.d12_m, rig.d20_m, rig.tolerance_m, sigma}) {
    if (!(d > 0 && d < 100)) {
      return absl::InvalidArgumentError(
          StrCat(source.stream(), ": prism_rig: distances, tolerance and prism_sigma_m must be "
                                  "in (0, 100) m"));
    }
  }
  if (window <= 0) {
    return absl::InvalidArgumentError(
        StrCat(source.stream(), ": prism_rig.triplet_window_ns must be positive"));
  }

  PrismStreamResult out;
  out.poses.name = source.stream();
  GTB_ASSIGN_OR_RETURN(out.poses.clock, MapClock(source, acquisitions));
  std::vector<PrismTriplet> triplets;
  // The latest reading of each prism: (stamp, position).
  std::array<std::optional<std::pair<int64_t, Eigen::Vector3d>>, 3> held;
  for (const v1::Acquisition& a : acquisitions) {
    const v1::PrismPayload& prism = a.prism();
    int index = -1;
    if (prism.target() == "p0") index = 0;
    if (prism.target() == "p1") index = 1;
    if (prism.target() == "p2") index = 2;
    if (index < 0) {
      return absl::InvalidArgumentError(
          StrCat(Where(source, a), ": prism target ", QuoteForMessage(prism.target()),
                 " is not p0, p1 or p2"));
    }
    const std::optional<Eigen::Vector3d> position = PrismPosition(prism);
    if (prism.return_code() != 0 || !position) {
      ++out.readings_skipped;
      continue;
    }
    const int64_t stamp = RowStamp(source, a);
    held[index] = std::make_pair(stamp, *position);
    for (auto& h : held) {
      if (h && stamp - h->first > window) h.reset();
    }
    if (held[0] && held[1] && held[2]) {
      triplets.push_back({stamp, {held[0]->second, held[1]->second, held[2]->second}});
      held = {};
    }
  }
  PrismSession session = ProcessPrismSession(triplets, rig);
  out.report = session.report;
  GTB_RETURN_IF_ERROR(ChainStationChanges(source, &session.poses));
  // The centroid of three prisms of std sigma has std sigma / sqrt(3) per
  // axis; the frame's axes are differences of prisms about 0.5 m apart, so
  // each tilts by about sigma * sqrt(2) / distance.
  const double min_distance = std::min({rig.d01_m, rig.d12_m, rig.d20_m});
  const double angle_std = sigma * std::sqrt(2.0) / min_distance;
  Matrix6d covariance = Matrix6d::Zero();
  covariance.topLeftCorner<3, 3>().diagonal().setConstant(sigma * sigma / 3);
  covariance.bottomRightCorner<3, 3>().diagonal().setConstant(angle_std * angle_std);
  for (const StampedPose& pose : session.poses) {
    out.poses.rows.push_back({pose.stamp_ns, pose.T, covariance});
  }
  DropRepeatedStamps(&out.poses.rows);
  GTB_ASSIGN_OR_RETURN(const std::optional<SE3> X, TrackedToBody(source));
  ApplyTrackedToBody(X, &out.poses.rows);
  return out;
}

}  // namespace gtbench::fusion

namespace gtbench::fusion {
namespace {

constexpr int64_t kDefaultFrameWindowNs = 50'000'000;

PlanarScan ScanOf(const v1::PlanarScanPayload& p) {
  PlanarScan scan;
  scan.angle_min_rad = p.angle_min_rad();
  scan.angle_increment_rad = p.angle_increment_rad();
  scan.range_min_m = p.range_min_m();
  scan.range_max_m = p.range_max_m();
  scan.ranges_m.assign(p.ranges_m().begin(), p.ranges_m().end());
  return scan;
}

// The index of the scan of `scans` nearest to `stamp`, within `window`.
std::optional<size_t> Nearest(const std::vector<v1::Acquisition>& scans,
                              const v1::FusionSource& source, int64_t stamp, int64_t window,
                              size_t* cursor) {
  // Both sequences are in time order: walk the cursor forward.
  while (*cursor + 1 < scans.size() && RowStamp(source, scans[*cursor + 1]) <= stamp) ++*cursor;
  std::optional<size_t> best;
  int64_t best_gap = window + 1;
  for (size_t i = *cursor; i < std::min(scans.size(), *cursor + 2); ++i) {
    const int64_t gap = std::abs(RowStamp(source, scans[i]) - stamp);
    if (gap < best_gap) {
      best_gap = gap;
      best = i;
    }
  }
  return best;
}

}  // namespace

absl::StatusOr<GtLaserStreamResult> GtLaserSource(
    const v1::FusionSource& source, std::span<const std::vector<v1::Acquisition>> lasers) {
  const v1::GtLaserSpec& spec = source.gtlaser();
  const size_t n = lasers.size();
  if (n == 0 || spec.laser_x_m_size() != static_cast<int>(n) ||
      spec.laser_y_m_size() != static_cast<int>(n) ||
      spec.laser_theta_rad_size() != static_cast<int>(n)) {
    return absl::InvalidArgumentError(
        StrCat(source.stream(), ": gtlaser: one laser_x_m, laser_y_m and laser_theta_rad per "
                                "laser stream (", n, " streams)"));
  }
  std::vector<SE2> T_world_lasers;
  for (size_t l = 0; l < n; ++l) {
    T_world_lasers.push_back(
        SE2{{spec.laser_x_m(l), spec.laser_y_m(l)}, WrapAngle(spec.laser_theta_rad(l))});
  }
  GtLaserOptions options;
  options.hull.length_m = spec.hull_length_m();
  options.hull.width_m = spec.hull_width_m();
  options.hull.center_body_m = {spec.hull_center_x_m(), spec.hull_center_y_m()};
  const SE2 initial{{spec.initial_x_m(), spec.initial_y_m()},
                    WrapAngle(spec.initial_theta_rad())};
  const int64_t window =
      spec.frame_window_ns() != 0 ? spec.frame_window_ns() : kDefaultFrameWindowNs;
  if (window <= 0) {
    return absl::InvalidArgumentError(StrCat(source.stream(), ": gtlaser.frame_window_ns must be positive"));
  }

  GtLaserStreamResult out;
  out.poses.name = source.stream();
  GTB_ASSIGN_OR_RETURN(out.poses.clock, MapClock(source, lasers[0]));
  std::vector<GtLaserFrame> frames;
  std::vector<size_t> cursors(n, 0);
  int64_t last_stamp = std::numeric_limits<int64_t>::min();
  for (const v1::Acquisition& anchor : lasers[0]) {
    const int64_t stamp = RowStamp(source, anchor);
    if (stamp <= last_stamp) continue;  // a repeat (another gateway)
    GtLaserFrame frame;
    frame.stamp_ns = stamp;
    frame.scans.push_back(ScanOf(anchor.planar_scan()));
    for (size_t l = 1; l < n && frame.scans.size() == l; ++l) {
      if (auto i = Nearest(lasers[l], source, stamp, window, &cursors[l])) {
        frame.scans.push_back(ScanOf(lasers[l][*i].planar_scan()));
      }
    }
    if (frame.scans.size() != n) {
      ++out.incomplete_frames;
      continue;
    }
    last_stamp = stamp;
    frames.push_back(std::move(frame));
  }
  out.frames = frames.size();
  auto track = TrackGtLaser(frames, T_world_lasers, initial, options);
  if (!track.ok()) {
    return absl::Status(track.status().code(),
                        StrCat(source.stream(), ": gtlaser: ", track.status().message()));
  }
  for (const GtLaserOutcome& o : track->outcomes) {
    if (o.failure != GtLaserFailure::kNone) ++out.failures[std::string(GtLaserFailureName(o.failure))];
  }
  out.poses.rows = ToPose3Rows(track->outcomes);
  return out;
}

}  // namespace gtbench::fusion
