// The ingestion adapter's conversions and payload checks: every vocabulary
// against its proto enum, names, payloads that must be refused (with the
// acquisition named) and payloads that round-trip through their row.
#include "services/ingestion/ingestion_proto.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "common/crypto/sha256.h"
#include "tests/support/vocabulary_checks.h"

namespace gtbench::ingestion {
namespace {

using gtbench::testing::ExpectRoundTrips;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(IngestionVocabularyTest, EveryEnumRoundTrips) {
  ExpectRoundTrips(kStructures, v1::EnvironmentStructure_descriptor());
  ExpectRoundTrips(kSettings, v1::EnvironmentSetting_descriptor());
  ExpectRoundTrips(kDynamics, v1::SceneDynamics_descriptor());
  ExpectRoundTrips(kLightings, v1::Lighting_descriptor());
  ExpectRoundTrips(kStreamKinds, v1::StreamKind_descriptor());
  ExpectRoundTrips(kCloudEncodings, v1::CloudEncoding_descriptor());
}

TEST(IngestionNamesTest, ParseAndRefuse) {
  EXPECT_EQ(*ParseDatasetName("datasets/hall", "name"), "hall");
  auto ids = ParseStreamName("datasets/hall/streams/scans", "stream");
  ASSERT_TRUE(ids.ok());
  EXPECT_EQ(ids->second, "scans");
  EXPECT_FALSE(ParseStreamName("datasets/hall", "stream").ok());
  EXPECT_FALSE(ParseDatasetName("benchmarks/x", "name").ok());
}

v1::Acquisition PoseAcquisition() {
  v1::Acquisition a;
  a.set_stream("poses");
  a.set_sequence_number(7);
  auto* pose = a.mutable_pose()->mutable_pose();
  pose->set_x(1);
  pose->set_qw(1);
  for (int i = 0; i < 36; ++i) a.mutable_pose()->mutable_covariance()->add_values(i % 7 == 0);
  return a;
}

TEST(CheckPayloadTest, AcceptsAGoodPoseAndRefusesItOnAnotherKind) {
  const v1::Acquisition a = PoseAcquisition();
  EXPECT_TRUE(CheckPayload(a, StreamKind::kPose6Dof, "w").ok());
  auto wrong = CheckPayload(a, StreamKind::kPrism, "stream 'prism' sequence number 7");
  EXPECT_EQ(wrong.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(wrong.message(),
            "stream 'prism' sequence number 7: a pose-6dof payload on a prism stream");
}

TEST(CheckPayloadTest, RefusesNonFiniteAndMisSizedPoses) {
  v1::Acquisition a = PoseAcquisition();
  a.mutable_pose()->mutable_pose()->set_y(kNaN);
  EXPECT_FALSE(CheckPayload(a, StreamKind::kPose6Dof, "w").ok());
  a = PoseAcquisition();
  a.mutable_pose()->mutable_pose()->set_qw(2);
  EXPECT_NE(CheckPayload(a, StreamKind::kPose6Dof, "w").message().find("quaternion norm"),
            std::string::npos);
  a = PoseAcquisition();
  a.mutable_pose()->mutable_covariance()->add_values(0);
  EXPECT_NE(CheckPayload(a, StreamKind::kPose6Dof, "w").message().find("37 values"),
            std::string::npos);
  a = PoseAcquisition();
  a.mutable_pose()->mutable_covariance()->set_values(7, -1);
  EXPECT_FALSE(CheckPayload(a, StreamKind::kPose6Dof, "w").ok());
  v1::Acquisition none;
  EXPECT_FALSE(CheckPayload(none, StreamKind::kPose6Dof, "w").ok());
}

TEST(CheckPayloadTest, ScansKeepNaNAsNoReturnButRefuseNegativeRanges) {
  v1::Acquisition a;
  auto* scan = a.mutable_planar_scan();
  scan->set_angle_increment_rad(0.01);
  scan->set_range_max_m(30);
  scan->add_ranges_m(1.5f);
  scan->add_ranges_m(std::numeric_limits<float>::quiet_NaN());
  scan->add_ranges_m(std::numeric_limits<float>::infinity());
  EXPECT_TRUE(CheckPayload(a, StreamKind::kPlanarScan, "w").ok());
  scan->add_intensities(1);
  EXPECT_FALSE(CheckPayload(a, StreamKind::kPlanarScan, "w").ok());
  scan->clear_intensities();
  scan->add_ranges_m(-0.5f);
  EXPECT_NE(CheckPayload(a, StreamKind::kPlanarScan, "w").message().find("range 3"),
            std::string::npos);
  scan->clear_ranges_m();
  scan->set_angle_min_rad(std::numeric_limits<double>::infinity());
  EXPECT_FALSE(CheckPayload(a, StreamKind::kPlanarScan, "w").ok());
}

TEST(CheckPayloadTest, PrismGnssAndTvsBounds) {
  v1::Acquisition a;
  a.mutable_prism()->set_slope_distance_m(kNaN);
  EXPECT_FALSE(CheckPayload(a, StreamKind::kPrism, "w").ok());  // NaN needs angles_only
  a.mutable_prism()->set_angles_only(true);
  EXPECT_TRUE(CheckPayload(a, StreamKind::kPrism, "w").ok());
  a.mutable_prism()->set_target("p\x1b");
  EXPECT_FALSE(CheckPayload(a, StreamKind::kPrism, "w").ok());
  // A coordinate reading as the gateway makes it from TMC_GetCoordinate:
  // E, N, H and no polar values.
  v1::Acquisition c;
  c.mutable_prism()->set_target("p1");
  c.mutable_prism()->set_hz_rad(kNaN);
  c.mutable_prism()->set_v_rad(kNaN);
  c.mutable_prism()->set_slope_distance_m(kNaN);
  c.mutable_prism()->set_has_coordinates(true);
  c.mutable_prism()->set_e_m(10);
  c.mutable_prism()->set_n_m(20);
  c.mutable_prism()->set_h_m(1);
  EXPECT_TRUE(CheckPayload(c, StreamKind::kPrism, "w").ok());
  c.mutable_prism()->set_n_m(kNaN);
  EXPECT_FALSE(CheckPayload(c, StreamKind::kPrism, "w").ok());
  c.mutable_prism()->set_n_m(20);
  c.mutable_prism()->set_hz_rad(std::numeric_limits<double>::infinity());
  EXPECT_FALSE(CheckPayload(c, StreamKind::kPrism, "w").ok());

  v1::Acquisition g;
  g.mutable_gnss()->set_latitude_rad(0.8);
  g.mutable_gnss()->set_latitude_sigma_m(kNaN);
  g.mutable_gnss()->set_longitude_sigma_m(kNaN);
  g.mutable_gnss()->set_altitude_sigma_m(0.02);
  EXPECT_TRUE(CheckPayload(g, StreamKind::kGnss, "w").ok());
  g.mutable_gnss()->set_latitude_rad(2.0);
  EXPECT_FALSE(CheckPayload(g, StreamKind::kGnss, "w").ok());

  v1::Acquisition t;
  t.mutable_tvs_angles()->set_base_m(0);
  EXPECT_FALSE(CheckPayload(t, StreamKind::kTvsAngles, "w").ok());
}

TEST(SerializePayloadTest, IsDeterministicAndReadsBack) {
  const v1::Acquisition a = PoseAcquisition();
  const std::string bytes = SerializePayload(a);
  EXPECT_EQ(bytes, SerializePayload(PoseAcquisition()));
  EXPECT_FALSE(bytes.empty());
  StoredAcquisition stored;
  stored.gateway = "rig-1";
  stored.seq = 7;
  stored.device_time_ns = 11;
  stored.payload = bytes;
  stored.payload_sha256 = Sha256Hex(bytes);
  auto back = AcquisitionToProto(stored, "datasets/d/streams/poses", StreamKind::kPose6Dof, true);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->pose().SerializeAsString(), a.pose().SerializeAsString());
  EXPECT_EQ(back->gateway(), "rig-1");
  auto bare = AcquisitionToProto(stored, "n", StreamKind::kPose6Dof, false);
  EXPECT_FALSE(bare->has_pose());
  stored.payload = "\xff\xff\xff";
  EXPECT_EQ(AcquisitionToProto(stored, "n", StreamKind::kPose6Dof, true).status().code(),
            absl::StatusCode::kDataLoss);
}

}  // namespace
}  // namespace gtbench::ingestion
