// RunSequenceRegistration on a real store (SQLite, and PostgreSQL when
// GTBENCH_TEST_PG_URL is set): four scans of a synthetic room seen from
// known poses, odometry 10 cm and 2 deg off them stamped a quarter second
// either side of each scan. The registered poses recover the truth; the
// outputs are one pose per scan and one map; a re-run of the same
// operation writes nothing; another operation may not overwrite them; a
// cancelled run and a refused one write nothing.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/status/status_macros.h"
#include "services/ingestion/stored_acquisitions.h"
#include "services/registration/service/registration_job.h"
#include "services/registration/service/registration_proto.h"
#include "tests/services/ingestion/ingestion_fixture.h"
#include "tests/services/registration/synthetic_scene.h"

namespace gtbench::registration {
namespace {

using ingestion::StreamKind;
using registration::testing::MakeScene;
using registration::testing::MakeTransform;
using registration::testing::RotationErrorRad;
using registration::testing::TranslationErrorM;

constexpr int kScans = 4;
constexpr int64_t kSecond = 1'000'000'000;

Eigen::Matrix4d Truth(int k) {
  return MakeTransform(Eigen::Vector3d::UnitZ(), 0.05 * k, Eigen::Vector3d(0.3 * k, 0.1 * k, 0));
}

class SequenceJobTest : public ingestion::testing::IngestionStoreTest {
 protected:
  void SetUp() override {
    IngestionStoreTest::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    ingestion::Dataset dataset;
    dataset.id = "lab";
    ASSERT_TRUE(store_->CreateDataset(dataset).ok());
    ingestion::Stream scans;
    scans.dataset_id = "lab";
    scans.id = "scans";
    scans.kind = StreamKind::kPointCloud;
    scans.cloud_encoding = CloudEncoding::kLossless;
    ASSERT_TRUE(store_->CreateStream(scans).ok());
    ingestion::Stream odom = scans;
    odom.id = "odom";
    odom.kind = StreamKind::kPose6Dof;
    odom.frame = "odom";
    ASSERT_TRUE(store_->CreateStream(odom).ok());
    ingestion::Stream wheels = odom;
    wheels.id = "wheels";
    wheels.kind = StreamKind::kOdometry;
    ASSERT_TRUE(store_->CreateStream(wheels).ok());
    auto wheels_ref = store_->GetStream("lab", "wheels");
    ASSERT_TRUE(wheels_ref.ok());
    auto scan_ref = store_->GetStream("lab", "scans");
    auto odom_ref = store_->GetStream("lab", "odom");
    ASSERT_TRUE(scan_ref.ok() && odom_ref.ok());
    const PointCloud scene = MakeScene(800);
    std::vector<ingestion::IncomingAcquisition> clouds, poses, odometry;
    for (int k = 0; k < kScans; ++k) {
      // What the scanner at Truth(k) sees of the scene.
      const PointCloud seen = TransformPointCloud(scene, Truth(k).inverse());
      auto cloud = ingestion::CloudAcquisition(*scan_ref, "rig", k + 1, k * kSecond, 0, seen);
      ASSERT_TRUE(cloud.ok()) << cloud.status();
      clouds.push_back(std::move(*cloud));
      // Wheel odometry with the gateway's integrated planar pose (the truth
      // is planar), at the scan's own stamp; a counters-only row between.
      v1::Acquisition wheel;
      wheel.mutable_odometry()->set_left_count(100u * k);
      odometry.push_back(*ingestion::PayloadAcquisition(*wheels_ref, "rig", 2 * k + 1,
                                                        k * kSecond - 1, 0, wheel));
      wheel.mutable_odometry()->set_has_pose(true);
      wheel.mutable_odometry()->set_x_m(Truth(k)(0, 3));
      wheel.mutable_odometry()->set_y_m(Truth(k)(1, 3));
      wheel.mutable_odometry()->set_theta_rad(0.05 * k);
      odometry.push_back(*ingestion::PayloadAcquisition(*wheels_ref, "rig", 2 * k + 2,
                                                        k * kSecond, 0, wheel));
      // Odometry drifting off: 10 cm and 2 deg per scan, before and after.
      for (int side : {-1, 1}) {
        const Eigen::Matrix4d drift =
            MakeTransform(Eigen::Vector3d::UnitZ(), 0.035 * k, Eigen::Vector3d(0.1 * k, 0, 0));
        v1::Acquisition pose;
        *pose.mutable_pose()->mutable_pose() = PoseFromTransform(Truth(k) * drift);
        auto in = ingestion::PayloadAcquisition(*odom_ref, "rig", 2 * k + (side > 0),
                                                k * kSecond + side * kSecond / 4, 0, pose);
        ASSERT_TRUE(in.ok()) << in.status();
        poses.push_back(std::move(*in));
      }
    }
    ASSERT_TRUE(store_->CommitBatch(clouds)->refusal.ok());
    ASSERT_TRUE(store_->CommitBatch(poses)->refusal.ok());
    ASSERT_TRUE(store_->CommitBatch(odometry)->refusal.ok());
  }

  v1::SequenceRegistrationRequest Request() const {
    v1::SequenceRegistrationRequest r;
    r.set_scans("datasets/lab/streams/scans");
    r.set_initial_poses("datasets/lab/streams/odom");
    r.mutable_settings()->set_method(v1::REGISTRATION_METHOD_PLANE);
    r.mutable_settings()->add_max_correspondence_distance_m(0.5);
    r.mutable_settings()->add_max_correspondence_distance_m(0.1);
    r.set_pose_stream("registered");
    r.set_map_stream("map");
    r.set_map_voxel_m(0.05);
    return r;
  }

  absl::StatusOr<v1::SequenceRegistrationResult> Run(const v1::SequenceRegistrationRequest& r,
                                                     int64_t id) {
    RegistrationJobDeps deps{*store_, 2};
    return RunSequenceRegistration(r, id, deps, [](double, std::string_view) {
      return absl::OkStatus();
    });
  }

  int64_t Count(const std::string& stream) {
    auto ref = store_->GetStream("lab", stream);
    return ref.ok() ? ref->stream.acquisition_count : -1;
  }
};

Eigen::Matrix4d MatrixOf(const v1::Pose& p) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = Eigen::Quaterniond(p.qw(), p.qx(), p.qy(), p.qz()).toRotationMatrix();
  T.topRightCorner<3, 1>() = Eigen::Vector3d(p.x(), p.y(), p.z());
  return T;
}

TEST_P(SequenceJobTest, RecoversTheScannerPosesAndStoresThemOnce) {
  auto result = Run(Request(), 7);
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_EQ(result->scans_size(), kScans);
  // Every pair (complete graph): 3 consecutive, 3 others.
  EXPECT_EQ(result->pairs_size(), 6);
  // The first scan stays at its (drift-free) odometry pose; the others are
  // where the truth has them relative to it, though odometry was 10 cm and
  // 2 deg per scan off.
  const Eigen::Matrix4d T0 = MatrixOf(result->scans(0).optimized());
  EXPECT_LT(TranslationErrorM(T0, Truth(0)), 1e-9);
  for (int k = 1; k < kScans; ++k) {
    const Eigen::Matrix4d Tk = MatrixOf(result->scans(k).optimized());
    EXPECT_LT(TranslationErrorM(T0.inverse() * Tk, Truth(0).inverse() * Truth(k)), 0.005) << k;
    EXPECT_LT(RotationErrorRad(T0.inverse() * Tk, Truth(0).inverse() * Truth(k)), 1e-3) << k;
    // The initial guess came from the two odometry poses around the scan.
    const Eigen::Matrix4d drift =
        MakeTransform(Eigen::Vector3d::UnitZ(), 0.035 * k, Eigen::Vector3d(0.1 * k, 0, 0));
    EXPECT_LT((MatrixOf(result->scans(k).initial()) - Truth(k) * drift).norm(), 1e-9) << k;
  }
  EXPECT_EQ(result->pose_stream(), "datasets/lab/streams/registered");
  EXPECT_EQ(Count("registered"), kScans);
  EXPECT_EQ(Count("map"), 1);
  EXPECT_GT(result->map_points(), 1000u);
  EXPECT_FALSE(result->already_published());
  auto map_ref = store_->GetStream("lab", "map");
  ASSERT_TRUE(map_ref.ok());
  EXPECT_EQ(map_ref->stream.quantization_bits, 16);
  auto stored_map = store_->FindAcquisition(map_ref->row_id, "registration.7", 0);
  ASSERT_TRUE(stored_map.ok() && stored_map->has_value());
  auto map = ingestion::ReadStoredCloud(*store_, **stored_map, "map");
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_EQ(map->size(), result->map_points());

  // The same operation again (a restart after storing): nothing new, and
  // the stored outputs answer without the map being built again.
  RegistrationJobDeps deps{*store_, 2};
  std::vector<std::string> stages;
  auto again = RunSequenceRegistration(Request(), 7, deps, [&](double, std::string_view stage) {
    stages.emplace_back(stage);
    return absl::OkStatus();
  });
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_TRUE(again->already_published());
  EXPECT_EQ(again->map_points(), result->map_points());
  EXPECT_EQ(again->map_stream(), "datasets/lab/streams/map");
  for (const std::string& stage : stages) EXPECT_EQ(stage.find("into the map"), std::string::npos);
  EXPECT_EQ(Count("registered"), kScans);
  EXPECT_EQ(Count("map"), 1);
  // Another operation may not write over them.
  auto other = Run(Request(), 8);
  EXPECT_EQ(other.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(other.status().message().find("request.pose_stream"), std::string_view::npos);
}

TEST_P(SequenceJobTest, ACancelledOrRefusedRunWritesNothing) {
  RegistrationJobDeps deps{*store_, 1};
  int calls = 0;
  auto cancelled = RunSequenceRegistration(Request(), 9, deps, [&](double, std::string_view) {
    return ++calls > 3 ? absl::CancelledError("cancelled") : absl::OkStatus();
  });
  EXPECT_EQ(cancelled.status().code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(Count("registered"), -1);
  EXPECT_EQ(Count("map"), -1);
  // Cancelled while the map is built (after the poses are known, the last
  // stage before storing): neither the poses nor the map are stored.
  auto late = RunSequenceRegistration(Request(), 11, deps, [&](double, std::string_view stage) {
    return stage.find("into the map") != std::string_view::npos
               ? absl::CancelledError("cancelled")
               : absl::OkStatus();
  });
  EXPECT_EQ(late.status().code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(Count("registered"), -1);
  EXPECT_EQ(Count("map"), -1);

  // Odometry further apart than the gap allowed: no guess for the scans.
  v1::SequenceRegistrationRequest r = Request();
  r.set_initial_pose_gap_ns(kSecond / 4);
  auto refused = Run(r, 10);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(refused.status().message().find("request.initial_poses"), std::string_view::npos)
      << refused.status();
  EXPECT_EQ(Count("registered"), -1);

  // A window with one scan is no sequence, and is refused before queueing.
  r = Request();
  r.set_to_ns(kSecond / 2);
  const absl::Status one = CheckSequenceRequest(r, deps);
  EXPECT_EQ(one.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(one.message().find("1 scans"), std::string_view::npos) << one;
}

TEST_P(SequenceJobTest, WheelOdometryWithAnIntegratedPoseSeedsTheScans) {
  v1::SequenceRegistrationRequest r = Request();
  r.set_initial_poses("datasets/lab/streams/wheels");
  r.clear_map_stream();
  auto result = Run(r, 11);
  ASSERT_TRUE(result.ok()) << result.status();
  for (int k = 0; k < kScans; ++k) {
    // Exactly the truth (the counters-only rows were skipped), so the
    // registration stays there.
    EXPECT_LT((MatrixOf(result->scans(k).initial()) - Truth(k)).norm(), 1e-9) << k;
    EXPECT_LT(TranslationErrorM(MatrixOf(result->scans(k).optimized()), Truth(k)), 0.005) << k;
  }
}

GTB_INSTANTIATE_INGESTION_BACKENDS(SequenceJobTest);

}  // namespace
}  // namespace gtbench::registration
