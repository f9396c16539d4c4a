// Acquisitions to smoother sources: the clock mappings, the fixed-axes to
// body-frame covariance turn, wheel counters that wrap, prism positions
// from polar readings, triplets from three prism streams (with a swapped
// label corrected and a bad triplet rejected), and the refusals.
#include "services/fusion/service/stream_sources.h"

#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "tests/services/fusion/gtlaser_sim.h"
#include "tests/support/eth_prism_rig.h"

namespace gtbench::fusion {
namespace {

v1::Acquisition At(int64_t device_ns, int64_t receive_ns, uint64_t seq = 1) {
  v1::Acquisition a;
  a.set_device_time_ns(device_ns);
  a.set_receive_time_ns(receive_ns);
  a.set_sequence_number(seq);
  return a;
}

v1::FusionSource Named(const std::string& stream) {
  v1::FusionSource source;
  source.set_stream(stream);
  return source;
}

TEST(StreamSourcesTest, ClockMappingsFitReceiveOrTakeAStampAsIs) {
  // Receive = device + 2 s + 100 ppm drift.
  std::vector<v1::Acquisition> rows;
  for (int i = 0; i < 50; ++i) {
    const int64_t device = int64_t{1'000'000'000} * i;
    rows.push_back(At(device, device + 2'000'000'000 + device / 10'000));
  }
  v1::FusionSource source = Named("datasets/d/streams/s");
  auto fitted = MapClock(source, rows);
  ASSERT_TRUE(fitted.ok()) << fitted.status();
  EXPECT_NEAR(fitted->drift_ppm, 100, 1e-3);
  EXPECT_NEAR(static_cast<double>(fitted->ToReferenceNs(10'000'000'000)), 10'000'000'000 + 2e9 + 1e6, 2);

  source.set_clock(v1::CLOCK_MAPPING_DEVICE);
  source.set_latency_ns(5'000'000);
  auto device = MapClock(source, rows);
  ASSERT_TRUE(device.ok());
  EXPECT_EQ(device->ToReferenceNs(7), 7 - 5'000'000);
  EXPECT_EQ(RowStamp(source, rows[3]), rows[3].device_time_ns());
  source.set_clock(v1::CLOCK_MAPPING_RECEIVE);
  EXPECT_EQ(RowStamp(source, rows[3]), rows[3].receive_time_ns());

  // A device without a clock cannot be fitted: the error says which stream.
  source.set_clock(v1::CLOCK_MAPPING_FIT_RECEIVE);
  std::vector<v1::Acquisition> clockless = {At(0, 5), At(0, 9)};
  auto refused = MapClock(source, clockless);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(refused.status().message().find("datasets/d/streams/s"), std::string::npos);
  source.set_latency_ns(-1);
  EXPECT_FALSE(MapClock(source, rows).ok());
}

TEST(StreamSourcesTest, APoseCovarianceInFixedAxesIsTurnedIntoTheBodyFrame) {
  // Heading 90 deg; position std 1 cm along world x, 3 cm along world y.
  v1::Acquisition a = At(1, 1);
  v1::Pose* pose = a.mutable_pose()->mutable_pose();
  pose->set_qw(std::cos(M_PI / 4));
  pose->set_qz(std::sin(M_PI / 4));
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) {
      const double value = r != c ? 0 : r == 0 ? 1e-4 : r == 1 ? 9e-4 : 1e-6;
      a.mutable_pose()->mutable_covariance()->add_values(value);
    }
  }
  v1::FusionSource source = Named("s");
  source.set_clock(v1::CLOCK_MAPPING_DEVICE);
  std::vector<v1::Acquisition> rows = {a};
  auto out = Pose6Source(source, rows);
  ASSERT_TRUE(out.ok()) << out.status();
  ASSERT_EQ(out->rows.size(), 1u);
  // The body x axis is world y: its variance is world y's.
  EXPECT_NEAR(out->rows[0].covariance(0, 0), 9e-4, 1e-12);
  EXPECT_NEAR(out->rows[0].covariance(1, 1), 1e-4, 1e-12);

  // No covariance and no default: refused, naming the acquisition.
  a.mutable_pose()->clear_covariance();
  a.set_sequence_number(42);
  rows = {a};
  auto refused = Pose6Source(source, rows);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(refused.status().message().find("sequence number 42"), std::string::npos);
  for (int k = 0; k < 36; ++k) source.mutable_default_covariance()->add_values(k % 7 == 0 ? 1e-4 : 0);
  EXPECT_TRUE(Pose6Source(source, rows).ok());
  source.mutable_default_covariance()->set_values(1, std::nan(""));
  EXPECT_FALSE(Pose6Source(source, rows).ok());
}

TEST(StreamSourcesTest, Pose3RowsWrapThetaAndRefuseAsymmetricCovariances) {
  v1::Acquisition a = At(1, 1);
  a.mutable_planar_pose()->set_theta_rad(3 * M_PI / 2);
  for (double v : {1e-4, 0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, 0.0, 1e-4}) {
    a.mutable_planar_pose()->mutable_covariance()->add_values(v);
  }
  v1::Acquisition b = a;
  b.set_device_time_ns(1);  // same stamp (another gateway): dropped
  v1::FusionSource source = Named("s");
  source.set_clock(v1::CLOCK_MAPPING_DEVICE);
  std::vector<v1::Acquisition> rows = {a, b};
  auto out = Pose3Source(source, rows);
  ASSERT_TRUE(out.ok()) << out.status();
  ASSERT_EQ(out->rows.size(), 1u);
  EXPECT_NEAR(out->rows[0].theta, -M_PI / 2, 1e-12);
  a.mutable_planar_pose()->mutable_covariance()->set_values(1, 5e-5);
  rows = {a};
  EXPECT_FALSE(Pose3Source(source, rows).ok());
}

TEST(StreamSourcesTest, WheelCountersThatWrapBecomeCumulativeTicks) {
  v1::FusionSource source = Named("s");
  source.set_clock(v1::CLOCK_MAPPING_DEVICE);
  std::vector<v1::Acquisition> rows;
  const uint32_t starts[] = {4294967000u, 4294967290u, 100u, 600u};
  for (int i = 0; i < 4; ++i) {
    v1::Acquisition a = At(i * 10'000'000, 0);
    a.mutable_odometry()->set_left_count(starts[i]);
    a.mutable_odometry()->set_right_count(1000 + i);
    rows.push_back(a);
  }
  EXPECT_FALSE(WheelStreamSource(source, rows).ok());  // no wheel geometry
  source.mutable_wheels()->set_wheel_diameter_m(0.2);
  source.mutable_wheels()->set_wheel_base_m(0.5);
  source.mutable_wheels()->set_ticks_per_revolution(4096);
  auto out = WheelStreamSource(source, rows);
  ASSERT_TRUE(out.ok()) << out.status();
  ASSERT_EQ(out->rows.size(), 4u);
  EXPECT_EQ(out->rows[2].left_ticks - out->rows[1].left_ticks, 100 + 6);  // across the wrap
  EXPECT_EQ(out->rows[3].left_ticks - out->rows[0].left_ticks, 600 + 296);
  // A 12-bit encoder: counts above 4095 are refused.
  source.mutable_wheels()->set_counter_bits(12);
  EXPECT_EQ(WheelStreamSource(source, rows).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(StreamSourcesTest, APolarPrismReadingIsPlacedInTheStationFrame) {
  v1::PrismPayload p;
  p.set_hz_rad(M_PI / 2);  // east
  p.set_v_rad(M_PI / 2);   // horizontal
  p.set_slope_distance_m(10);
  auto east = PrismPosition(p);
  ASSERT_TRUE(east);
  EXPECT_NEAR(east->x(), 10, 1e-12);
  EXPECT_NEAR(east->y(), 0, 1e-12);
  EXPECT_NEAR(east->z(), 0, 1e-12);
  p.set_hz_rad(0);  // north, 30 deg above the horizon
  p.set_v_rad(M_PI / 3);
  auto north = PrismPosition(p);
  ASSERT_TRUE(north);
  EXPECT_NEAR(north->y(), 10 * std::sin(M_PI / 3), 1e-12);
  EXPECT_NEAR(north->z(), 5, 1e-12);
  p.set_angles_only(true);
  EXPECT_FALSE(PrismPosition(p));
  p.set_angles_only(false);
  p.set_slope_distance_m(std::nan(""));
  EXPECT_FALSE(PrismPosition(p));
}


v1::Acquisition Prism(int64_t t, const std::string& target, const Eigen::Vector3d& at) {
  v1::Acquisition a = At(t, t);
  a.mutable_prism()->set_target(target);
  a.mutable_prism()->set_has_coordinates(true);
  a.mutable_prism()->set_e_m(at.x());
  a.mutable_prism()->set_n_m(at.y());
  a.mutable_prism()->set_h_m(at.z());
  return a;
}

TEST(StreamSourcesTest, PrismReadingsBecomeTripletPosesWithSwapsCorrectedAndBadOnesRejected) {
  const auto rig = ::gtbench::testing::EthRigPrisms();
  const Eigen::Vector3d offset(10, 20, 1);
  std::vector<v1::Acquisition> rows;
  for (int k = 0; k < 5; ++k) {
    const int64_t t = int64_t{1'000'000'000} * k;
    // Triplet 2 has p1 and p2 labelled the other way round; triplet 3's p0
    // is 2 cm off (beyond the 3.5 mm tolerance).
    const std::string n1 = k == 2 ? "p2" : "p1", n2 = k == 2 ? "p1" : "p2";
    const Eigen::Vector3d bad = k == 3 ? Eigen::Vector3d(0.02, 0, 0) : Eigen::Vector3d::Zero();
    rows.push_back(Prism(t, "p0", rig[0] + offset + bad));
    rows.push_back(Prism(t, n1, rig[1] + offset));
    rows.push_back(Prism(t, n2, rig[2] + offset));
  }
  v1::Acquisition failed = Prism(int64_t{6'000'000'000}, "p0", rig[0]);
  failed.mutable_prism()->set_return_code(1284);  // an instrument error
  rows.push_back(failed);
  v1::FusionSource source = Named("prisms");
  source.set_clock(v1::CLOCK_MAPPING_DEVICE);
  auto out = PrismSource(source, rows);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(out->report.accepted, 3u);
  EXPECT_EQ(out->report.reordered, 1u);
  EXPECT_EQ(out->report.rejected_distance, 1u);
  EXPECT_EQ(out->readings_skipped, 1u);
  ASSERT_EQ(out->poses.rows.size(), 4u);
  for (const Pose6Row& row : out->poses.rows) {
    EXPECT_NEAR((row.T_world_body.t - offset).norm(), 0, 1e-9);
    EXPECT_NEAR((row.T_world_body.R - Eigen::Matrix3d::Identity()).norm(), 0, 1e-9);
    EXPECT_GT(row.covariance(0, 0), 0);
  }
  // A calibrated tracked-to-body transform moves every pose and carries the
  // covariance along (a rotation about z turns the position variances).
  v1::FusionSource corrected = source;
  v1::Pose* X = corrected.mutable_tracked_to_body();
  X->set_x(0.1);
  X->set_qw(std::cos(M_PI / 4));
  X->set_qz(std::sin(M_PI / 4));
  auto moved = PrismSource(corrected, rows);
  ASSERT_TRUE(moved.ok()) << moved.status();
  ASSERT_EQ(moved->poses.rows.size(), out->poses.rows.size());
  EXPECT_NEAR((moved->poses.rows[0].T_world_body.t - (offset + Eigen::Vector3d(0.1, 0, 0))).norm(),
              0, 1e-9);
  EXPECT_NEAR(moved->poses.rows[0].T_world_body.R(1, 0), 1, 1e-9);
  // A lever arm turns rotation uncertainty into translation uncertainty:
  // Ad_{X^-1} adds t' x phi (t' = (0, 0.1, 0) in the body frame) to rho, so
  // body x (and z) grow by 0.01 phi variance, body y does not.
  const double phi_var = out->poses.rows[0].covariance(5, 5);
  EXPECT_NEAR(moved->poses.rows[0].covariance(0, 0),
              out->poses.rows[0].covariance(0, 0) + 0.01 * phi_var, 1e-15);
  EXPECT_NEAR(moved->poses.rows[0].covariance(1, 1), out->poses.rows[0].covariance(1, 1), 1e-15);
  X->set_qw(2);  // not a unit quaternion
  EXPECT_EQ(PrismSource(corrected, rows).status().code(), absl::StatusCode::kInvalidArgument);

  // With swaps refused, the swapped triplet is not used.
  source.mutable_prism_rig()->set_reject_swapped_order(true);
  auto strict = PrismSource(source, rows);
  ASSERT_TRUE(strict.ok());
  EXPECT_EQ(strict->report.rejected_order, 1u);
  EXPECT_EQ(strict->poses.rows.size(), 3u);
  // An unknown target is an error naming it.
  rows.push_back(Prism(int64_t{7'000'000'000}, "p7\x1b[31m", rig[0]));
  auto refused = PrismSource(source, rows);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(refused.status().message().find("\\x1b"), std::string::npos);
}

TEST(StreamSourcesTest, AStationChangeChainsTheLaterPosesIntoTheFirstStation) {
  const auto rig = ::gtbench::testing::EthRigPrisms();
  // The scanner at x = k (k = 0..2), still from k = 2 to k = 4, then on;
  // the instrument moves at 3.5 s to a station 5 m east, turned 30 deg.
  SE3 T_first_second;
  T_first_second.R = Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T_first_second.t = {5, 0, 0};
  auto scanner_at = [](int k) {
    return Eigen::Vector3d(std::min(k, 2) + std::max(k - 4, 0), 1, 0);
  };
  std::vector<v1::Acquisition> rows;
  for (int k = 0; k < 7; ++k) {
    if (k == 3) continue;  // the move
    const int64_t t = int64_t{1'000'000'000} * k;
    for (int p = 0; p < 3; ++p) {
      Eigen::Vector3d at = rig[p] + scanner_at(k);
      if (k > 3) at = T_first_second.Inverse() * at;  // measured from the second station
      rows.push_back(Prism(t, "p" + std::to_string(p), at));
    }
  }
  v1::FusionSource source = Named("prisms");
  source.set_clock(v1::CLOCK_MAPPING_DEVICE);
  source.mutable_prism_rig()->add_station_change_ns(3'500'000'000);
  auto out = PrismSource(source, rows);
  ASSERT_TRUE(out.ok()) << out.status();
  ASSERT_EQ(out->poses.rows.size(), 6u);
  for (const Pose6Row& row : out->poses.rows) {
    const int k = static_cast<int>(row.stamp_ns / 1'000'000'000);
    EXPECT_NEAR((row.T_world_body.t - scanner_at(k)).norm(), 0, 1e-9) << k;
    EXPECT_NEAR((row.T_world_body.R - Eigen::Matrix3d::Identity()).norm(), 0, 1e-9) << k;
  }
  // A change with no triplet after it cannot hand over.
  source.mutable_prism_rig()->add_station_change_ns(9'000'000'000);
  auto refused = PrismSource(source, rows);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(refused.status().message().find("station_change_ns[1]"), std::string::npos)
      << refused.status();
}

TEST(StreamSourcesTest, FixedLaserStreamsBecomeGtLaserPoses) {
  gtlaser_sim::SimRun run = gtlaser_sim::Simulate();
  // One stream per laser; lasers 1..3 sweep 10 ms after laser 0, and laser 2
  // lost its scan of frame 50.
  std::vector<std::vector<v1::Acquisition>> lasers(4);
  for (size_t k = 0; k < run.frames.size(); ++k) {
    for (size_t l = 0; l < 4; ++l) {
      if (l == 2 && k == 50) continue;
      const int64_t t = run.frames[k].stamp_ns + (l == 0 ? 0 : 10'000'000);
      v1::Acquisition a = At(t, t, k + 1);
      const PlanarScan& scan = run.frames[k].scans[l];
      v1::PlanarScanPayload* p = a.mutable_planar_scan();
      p->set_angle_min_rad(scan.angle_min_rad);
      p->set_angle_increment_rad(scan.angle_increment_rad);
      p->set_range_min_m(scan.range_min_m);
      p->set_range_max_m(scan.range_max_m);
      for (float r : scan.ranges_m) p->add_ranges_m(r);
      lasers[l].push_back(std::move(a));
    }
  }
  v1::FusionSource source = Named("datasets/arena/streams/laser0");
  source.set_clock(v1::CLOCK_MAPPING_DEVICE);
  v1::GtLaserSpec* spec = source.mutable_gtlaser();
  EXPECT_FALSE(GtLaserSource(source, lasers).ok());  // no laser poses
  for (const SE2& T : run.arena.T_world_lasers) {
    spec->add_laser_x_m(T.t.x());
    spec->add_laser_y_m(T.t.y());
    spec->add_laser_theta_rad(T.theta);
  }
  spec->set_hull_length_m(run.arena.hull.length_m);
  spec->set_hull_width_m(run.arena.hull.width_m);
  spec->set_hull_center_x_m(run.arena.hull.center_body_m.x());
  spec->set_hull_center_y_m(run.arena.hull.center_body_m.y());
  spec->set_initial_x_m(run.truth[0].t.x());
  spec->set_initial_y_m(run.truth[0].t.y());
  spec->set_initial_theta_rad(run.truth[0].theta);
  auto out = GtLaserSource(source, lasers);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(out->incomplete_frames, 1u);
  EXPECT_EQ(out->frames, run.frames.size() - 1);
  EXPECT_EQ(out->failures["too_few_points"], 2);  // frames 280, 281: robot hidden
  EXPECT_EQ(out->failures["not_converged"], 1);   // frame 195: only the person
  ASSERT_EQ(out->poses.rows.size(), run.frames.size() - 4);
  double error_sum = 0;
  for (const Pose3Row& row : out->poses.rows) {
    const SE2& truth = run.truth[row.stamp_ns / 100'000'000];
    error_sum += std::hypot(row.x - truth.t.x(), row.y - truth.t.y());
    EXPECT_GT(row.covariance(0, 0), 0);
  }
  EXPECT_LT(error_sum / out->poses.rows.size(), 0.010);
  // A laser pose that is not finite is refused, naming the stream.
  spec->set_laser_theta_rad(1, std::nan(""));
  auto refused = GtLaserSource(source, lasers);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(refused.status().message().find("laser0"), std::string::npos);
}

}  // namespace
}  // namespace gtbench::fusion
