// Registration end to end, on a real gtbenchd: a curator imports the three
// 3DTK scans with their odometry poses through the CLI, registers the
// sequence as an operation (`gtbench registration start --wait`), and gets
// the optimised scanner poses as a pose-6dof stream of the dataset and the
// globally consistent cloud as a point-cloud stream that `gtbench cloud
// export` serves; the loop closes better after the optimisation than
// before, and the server's poses match the offline `gtbench register
// sequence` on the same files. A pair is registered synchronously, inline
// (the bunny, 34 deg apart, by the global search) and from stored scans.
// Then what attackers and crashes do: hostile pair requests, requests that
// name what does not exist or may not be read, a submitter, a cancel, and a
// server SIGKILLed mid-operation; none leaves a half-written stream.
#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <thread>

#include <Eigen/Geometry>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/pointcloud/cloud_payload.h"
#include "common/pointcloud/formats.h"
#include "gtbench/v1/ingestion.grpc.pb.h"
#include "gtbench/v1/operations.grpc.pb.h"
#include "gtbench/v1/registration.grpc.pb.h"
#include "tests/integration/harness.h"
#include "tests/integration/ingestion_reads.h"
#include "tests/integration/operation_waits.h"
#include "tests/support/test_data.h"

namespace gtbench::testing {
namespace {

// bun0 -> bun4 (SOURCES.md): 34.4 deg about y.
const Eigen::Matrix4d kBunnyTruth = (Eigen::Matrix4d() << 0.825336, 0, -0.564642, 0.037267,  //
                                     0, 1, 0, 0,                                            //
                                     0.564642, 0, 0.825336, 0.038325,                       //
                                     0, 0, 0, 1)
                                        .finished();

double RotationErrorDeg(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  const Eigen::Matrix3d R = a.topLeftCorner<3, 3>().transpose() * b.topLeftCorner<3, 3>();
  return std::acos(std::clamp((R.trace() - 1) / 2, -1.0, 1.0)) * 180 / M_PI;
}

Eigen::Matrix4d MatrixOf(const v1::Pose& p) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = Eigen::Quaterniond(p.qw(), p.qx(), p.qy(), p.qz()).toRotationMatrix();
  T.topRightCorner<3, 1>() = Eigen::Vector3d(p.x(), p.y(), p.z());
  return T;
}

Eigen::Matrix4d MatrixOf(const nlohmann::json& rows) {
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) T(r, c) = rows[r][c].get<double>();
  }
  return T;
}

v1::InlineCloud Inline(const PointCloud& cloud) {
  v1::InlineCloud out;
  PointCloud xyz;
  xyz.points = cloud.points;
  out.set_point_count(xyz.size());
  out.set_xyz(PackCloudPayload(xyz));
  return out;
}

class RegistrationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    data_dir_ = dir_.path() / "data";
    Start();
  }
  void Start(const std::vector<std::string>& args = {}) {
    server_ = ServerProcess::Start(data_dir_, args);
    ASSERT_NE(server_, nullptr);
    curator_ = std::make_unique<Client>(server_->address(), ReadCuratorToken(data_dir_));
    ingestion_ = v1::IngestionService::NewStub(curator_->channel());
    registration_ = v1::RegistrationService::NewStub(curator_->channel());
    operations_ = v1::OperationsService::NewStub(curator_->channel());
  }

  CommandResult Cli(std::vector<std::string> args, const std::string& token = "") {
    args.insert(args.end(), {"--server", server_->address(), "--token",
                             token.empty() ? curator_->token() : token});
    return RunCli(args);
  }

  // The 3DTK scans and their odometry, imported as a rig would have pushed
  // them: streams `scans` and `scanner-pose` of dataset `tdk`.
  void ImportThreeDtk(bool hidden = false) {
    std::vector<std::string> create = {"dataset", "create", "--id", "tdk", "--title", "3DTK"};
    if (hidden) create.push_back("--hidden");
    const CommandResult created = Cli(create);
    ASSERT_EQ(created.exit_code, 0) << created.err;
    const CommandResult imported = Cli({"import", "scans",
                                        SharedDataPath("scans/3dtk_dat").string(), "--dataset",
                                        "tdk", "--json"});
    ASSERT_EQ(imported.exit_code, 0) << imported.err;
  }

  v1::SequenceRegistrationRequest SequenceRequest() const {
    v1::SequenceRegistrationRequest r;
    r.set_scans("datasets/tdk/streams/scans");
    r.set_initial_poses("datasets/tdk/streams/scanner-pose");
    r.mutable_settings()->set_voxel_m(0.2);
    r.mutable_settings()->add_max_correspondence_distance_m(1.0);
    r.mutable_settings()->add_max_correspondence_distance_m(0.25);
    r.mutable_settings()->set_threads(2);
    r.set_pose_stream("registered");
    r.set_map_stream("map");
    r.set_map_voxel_m(0.1);
    return r;
  }

  grpc::Status StartSequence(const v1::SequenceRegistrationRequest& r, v1::Operation* op,
                             const std::string& token = "", const std::string& request_id = "") {
    v1::StartSequenceRegistrationRequest start;
    *start.mutable_request() = r;
    start.set_request_id(request_id);
    auto context = ContextWithToken(token.empty() ? curator_->token() : token);
    return registration_->StartSequenceRegistration(context.get(), start, op);
  }

  v1::Operation Wait(const std::string& name) {
    return WaitUntilDone(*operations_, curator_->token(), name);
  }

  grpc::Status GetStream(const std::string& name, v1::Stream* out) {
    v1::GetStreamRequest get;
    get.set_name(name);
    return ingestion_->GetStream(curator_->Context().get(), get, out);
  }

  TempDir dir_;
  std::filesystem::path data_dir_;
  std::unique_ptr<ServerProcess> server_;
  std::unique_ptr<Client> curator_;
  std::unique_ptr<v1::IngestionService::Stub> ingestion_;
  std::unique_ptr<v1::RegistrationService::Stub> registration_;
  std::unique_ptr<v1::OperationsService::Stub> operations_;
};

TEST_F(RegistrationTest, ACuratorRegistersTheThreeDtkSequenceThroughTheCli) {
  GTB_REQUIRE_SHARED_DATA("scans/3dtk_dat/scan002.3d");
  ASSERT_NO_FATAL_FAILURE(ImportThreeDtk());
  std::string json;
  ASSERT_TRUE(google::protobuf::util::MessageToJsonString(SequenceRequest(), &json).ok());
  const auto request_path = dir_.path() / "register.json";
  std::ofstream(request_path) << json;
  const CommandResult run = Cli({"registration", "start", "--request", request_path.string(),
                                 "--wait", "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err << run.out;
  const nlohmann::json op = nlohmann::json::parse(run.out);
  ASSERT_EQ(op["state"], "succeeded") << run.out;
  const nlohmann::json result = op["response"];
  ASSERT_EQ(result["scans"].size(), 3u);
  EXPECT_EQ(result["pose_stream"], "datasets/tdk/streams/registered");
  EXPECT_EQ(result["map_stream"], "datasets/tdk/streams/map");

  // The per-pair report: 0<-1, 1<-2, then the loop pair 0<-2, which the
  // optimisation closes better than the sequential chain.
  const nlohmann::json pairs = result["pairs"];
  ASSERT_EQ(pairs.size(), 3u);
  const nlohmann::json loop = pairs[2];
  EXPECT_EQ(loop.value("i", 0), 0);
  EXPECT_EQ(loop["j"], 2);
  EXPECT_TRUE(loop["used"].get<bool>());
  EXPECT_GT(loop["fitness"].get<double>(), 0.4);
  // Measured: 0.129 m / 0.81 deg sequentially, 0.074 m / 0.40 deg optimised.
  EXPECT_LT(loop["residual_optimized_m"].get<double>(),
            0.7 * loop["residual_sequential_m"].get<double>());
  EXPECT_LT(loop["residual_optimized_deg"].get<double>(),
            0.7 * loop["residual_sequential_deg"].get<double>());

  // The same files registered offline give the same poses, up to what the
  // stored scans' 14-bit Draco quantization moves (a few mm on 66 m).
  std::vector<std::string> offline = {"register", "sequence", "--init-3dtk", "--voxel", "0.2",
                                      "--max-corr", "1.0,0.25", "--threads", "2", "--json"};
  for (int k = 0; k < 3; ++k) {
    offline.insert(offline.begin() + 2, {"--scan", SharedDataPath("scans/3dtk_dat/scan00" +
                                                                  std::to_string(2 - k) + ".3d")
                                                       .string()});
  }
  const CommandResult local = RunCli(offline);
  ASSERT_EQ(local.exit_code, 0) << local.err;
  const nlohmann::json local_json = nlohmann::json::parse(local.out);
  v1::GetOperationRequest get;
  get.set_name(op["name"].get<std::string>());
  v1::Operation typed_op;
  ASSERT_TRUE(operations_->GetOperation(curator_->Context().get(), get, &typed_op).ok());
  v1::SequenceRegistrationResult typed;
  ASSERT_TRUE(typed_op.response().UnpackTo(&typed));
  for (int k = 0; k < 3; ++k) {
    const Eigen::Matrix4d server = MatrixOf(typed.scans(k).optimized());
    const Eigen::Matrix4d files = MatrixOf(local_json["optimized"][k]);
    EXPECT_LT((server.topRightCorner<3, 1>() - files.topRightCorner<3, 1>()).norm(), 0.02) << k;
    EXPECT_LT(RotationErrorDeg(server, files), 0.1) << k;
  }

  // The poses are a stream of the dataset, one per scan at its device time.
  grpc::Status read;
  const auto poses = ListAllAcquisitions(*ingestion_, curator_->token(),
                                         "datasets/tdk/streams/registered", &read);
  ASSERT_TRUE(read.ok()) << read.error_message();
  ASSERT_EQ(poses.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(poses[k].device_time_ns(), typed.scans(k).device_time_ns());
    const Eigen::Matrix4d stored = MatrixOf(poses[k].pose().pose());
    EXPECT_LT((stored - MatrixOf(typed.scans(k).optimized())).norm(), 1e-9);
  }

  // The map: exported as PLY it holds what the result says, in the poses'
  // frame (the scans' union, thinned to 0.1 m voxels).
  const auto ply = dir_.path() / "map.ply";
  const CommandResult exported = Cli({"cloud", "export", "--dataset", "tdk", "--stream", "map",
                                      "--seq", "0", "--out", ply.string(), "--json"});
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  auto map = ReadPointCloudFile(ply);
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_EQ(map->size(), typed.map_points());
  EXPECT_GT(map->size(), 10'000u);
  v1::Stream map_stream;
  ASSERT_TRUE(GetStream("datasets/tdk/streams/map", &map_stream).ok());
  EXPECT_EQ(map_stream.kind(), v1::STREAM_KIND_POINT_CLOUD);
  EXPECT_EQ(map_stream.acquisition_count(), 1);
}

// PCL's five organized Kinect captures (NaN where the camera saw nothing),
// no initial guess: every pair registers, and the optimisation spreads the
// drift of the chain over it (measured with point-to-plane: the 0 <- 4
// pair's residual 3.05 -> 1.08 cm, all non-consecutive pairs 11.5 -> 4.1 cm
// in sum).
TEST_F(RegistrationTest, TheKinectPairwiseCapturesRegisterAndTheirFarPairsCloseBetter) {
  GTB_REQUIRE_SHARED_DATA("scans/pcl_data_tutorials/pairwise/capture0005.pcd");
  ASSERT_EQ(Cli({"dataset", "create", "--id", "kinect"}).exit_code, 0);
  const CommandResult imported =
      Cli({"import", "scans", SharedDataPath("scans/pcl_data_tutorials/pairwise").string(),
           "--dataset", "kinect", "--skip-non-finite"});
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  v1::SequenceRegistrationRequest r;
  r.set_scans("datasets/kinect/streams/scans");
  r.mutable_settings()->set_method(v1::REGISTRATION_METHOD_PLANE);
  r.mutable_settings()->set_voxel_m(0.02);
  r.mutable_settings()->add_max_correspondence_distance_m(0.1);
  r.mutable_settings()->add_max_correspondence_distance_m(0.05);
  r.mutable_settings()->set_threads(2);
  r.set_pose_stream("registered");
  v1::Operation op;
  ASSERT_TRUE(StartSequence(r, &op).ok());
  const v1::Operation done = Wait(op.name());
  ASSERT_EQ(done.state(), v1::OPERATION_STATE_SUCCEEDED) << done.error().message();
  v1::SequenceRegistrationResult result;
  ASSERT_TRUE(done.response().UnpackTo(&result));
  ASSERT_EQ(result.scans_size(), 5);
  ASSERT_EQ(result.pairs_size(), 10);  // the complete graph
  double before = 0, after = 0;
  for (const v1::PairReport& p : result.pairs()) {
    if (p.consecutive()) {
      EXPECT_GT(p.fitness(), 0.7) << p.i() << " <- " << p.j();
      continue;
    }
    EXPECT_TRUE(p.used()) << p.i() << " <- " << p.j();
    before += p.residual_sequential_m();
    after += p.residual_optimized_m();
  }
  EXPECT_LT(after, 0.5 * before) << before << " -> " << after;
}

TEST_F(RegistrationTest, PairsRegisterWhileTheCallerWaitsInlineOrFromStoredScans) {
  GTB_REQUIRE_SHARED_DATA("scans/pcl_test/bun4.pcd");
  const std::string bun0 = SharedDataPath("scans/pcl_test/bun0.pcd").string();
  const std::string bun4 = SharedDataPath("scans/pcl_test/bun4.pcd").string();
  // The CLI sends both files inline; the global search finds the 34 deg.
  const CommandResult pair = Cli({"registration", "pair", "--source", bun0, "--target", bun4,
                                  "--global", "--method", "icp", "--max-corr", "0.01", "--json"});
  ASSERT_EQ(pair.exit_code, 0) << pair.err;
  const nlohmann::json out = nlohmann::json::parse(pair.out);
  const Eigen::Matrix4d T = MatrixOf(out["transform"]);
  EXPECT_LT(RotationErrorDeg(T, kBunnyTruth), 3.0);
  EXPECT_LT((T.topRightCorner<3, 1>() - kBunnyTruth.topRightCorner<3, 1>()).norm(), 0.01);
  EXPECT_TRUE(out["global_used"].get<bool>());
  EXPECT_EQ(out["source_points"], 397);
  EXPECT_EQ(out["target_points"], 361);
  // The offline command on the same files agrees.
  const CommandResult local = RunCli({"register", "pair", "--source", bun0, "--target", bun4,
                                      "--global", "--method", "icp", "--max-corr", "0.01",
                                      "--json"});
  ASSERT_EQ(local.exit_code, 0) << local.err;
  EXPECT_LT(RotationErrorDeg(MatrixOf(nlohmann::json::parse(local.out)["transform"]), T), 0.5);

  // Stored scans: the 3DTK scans 0 and 1 as ingestion keeps them, from the
  // odometry's relative pose.
  if (!std::filesystem::exists(SharedDataPath("scans/3dtk_dat/scan001.3d"))) return;
  ASSERT_NO_FATAL_FAILURE(ImportThreeDtk());
  grpc::Status listed;
  const auto scans =
      ListAllAcquisitions(*ingestion_, curator_->token(), "datasets/tdk/streams/scans", &listed);
  ASSERT_TRUE(listed.ok()) << listed.error_message();
  ASSERT_EQ(scans.size(), 3u);
  v1::RegisterPairRequest request;
  request.mutable_source()->mutable_stored()->set_stream("datasets/tdk/streams/scans");
  request.mutable_source()->mutable_stored()->set_sequence_number(scans[1].sequence_number());
  request.mutable_target()->mutable_stored()->set_stream("datasets/tdk/streams/scans");
  request.mutable_target()->mutable_stored()->set_sequence_number(scans[0].sequence_number());
  request.mutable_settings()->set_voxel_m(0.2);
  request.mutable_settings()->add_max_correspondence_distance_m(1.0);
  request.mutable_settings()->add_max_correspondence_distance_m(0.25);
  request.mutable_settings()->set_method(v1::REGISTRATION_METHOD_PLANE);
  grpc::Status read;
  const auto poses = ListAllAcquisitions(*ingestion_, curator_->token(),
                                         "datasets/tdk/streams/scanner-pose", &read);
  ASSERT_TRUE(read.ok()) << read.error_message();
  ASSERT_EQ(poses.size(), 3u);
  const Eigen::Matrix4d guess =
      MatrixOf(poses[0].pose().pose()).inverse() * MatrixOf(poses[1].pose().pose());
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) request.mutable_initial()->add_matrix(guess(r, c));
  }
  v1::PairRegistration stored;
  const grpc::Status registered =
      registration_->RegisterPair(curator_->Context().get(), request, &stored);
  ASSERT_TRUE(registered.ok()) << registered.error_message();
  EXPECT_TRUE(stored.converged());
  EXPECT_GT(stored.fitness(), 0.5);  // measured 0.59 (the scans overlap partly)
  EXPECT_EQ(stored.information_size(), 36);
  EXPECT_GT(stored.seconds(), 0);
}

TEST_F(RegistrationTest, HostilePairRequestsGetTheFieldNamedAndNoCrash) {
  PointCloud cube;
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j) {
      cube.points.emplace_back(0.1 * i, 0.1 * j, 0);
      cube.points.emplace_back(0.1 * i, 0, 0.1 * j);
      cube.points.emplace_back(0, 0.1 * i, 0.1 * j);
    }
  }
  auto call = [&](const v1::RegisterPairRequest& r, v1::PairRegistration* out = nullptr) {
    v1::PairRegistration ignored;
    return registration_->RegisterPair(curator_->Context().get(), r, out ? out : &ignored);
  };
  v1::RegisterPairRequest good;
  *good.mutable_source()->mutable_inline_cloud() = Inline(cube);
  *good.mutable_target()->mutable_inline_cloud() = Inline(cube);
  good.mutable_settings()->add_max_correspondence_distance_m(0.3);
  v1::PairRegistration same;
  ASSERT_TRUE(call(good, &same).ok());
  EXPECT_TRUE(same.converged());
  EXPECT_NEAR(same.fitness(), 1.0, 1e-12);

  auto expect = [&](v1::RegisterPairRequest r, grpc::StatusCode code, const std::string& field) {
    const grpc::Status status = call(r);
    EXPECT_EQ(status.error_code(), code) << field << ": " << status.error_message();
    EXPECT_NE(status.error_message().find(field), std::string::npos) << status.error_message();
  };
  v1::RegisterPairRequest r = good;
  r.clear_source();
  expect(r, grpc::StatusCode::INVALID_ARGUMENT, "source");
  r = good;
  r.mutable_source()->mutable_inline_cloud()->set_point_count(0);
  r.mutable_source()->mutable_inline_cloud()->clear_xyz();
  expect(r, grpc::StatusCode::INVALID_ARGUMENT, "");  // an empty cloud: too few points
  r = good;
  {
    std::string xyz = r.source().inline_cloud().xyz();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(xyz.data() + 12 * 5 + 4, &nan, 4);
    r.mutable_source()->mutable_inline_cloud()->set_xyz(xyz);
  }
  expect(r, grpc::StatusCode::INVALID_ARGUMENT, "source.inline_cloud");
  r = good;
  r.mutable_target()->mutable_inline_cloud()->set_point_count(301);
  expect(r, grpc::StatusCode::INVALID_ARGUMENT, "target.inline_cloud.xyz");
  r = good;
  r.mutable_target()->mutable_inline_cloud()->set_point_count(std::numeric_limits<uint64_t>::max());
  expect(r, grpc::StatusCode::RESOURCE_EXHAUSTED, "target.inline_cloud.point_count");
  r = good;
  for (int k = 0; k < 16; ++k) r.mutable_initial()->add_matrix(k % 5 == 0 ? 2.0 : 0.0);
  expect(r, grpc::StatusCode::INVALID_ARGUMENT, "initial: not a rigid transform");
  r = good;
  r.mutable_initial()->add_matrix(std::numeric_limits<double>::infinity());
  expect(r, grpc::StatusCode::INVALID_ARGUMENT, "initial");
  r = good;
  r.mutable_settings()->add_max_correspondence_distance_m(-1);
  expect(r, grpc::StatusCode::INVALID_ARGUMENT, "settings.max_correspondence_distance_m[1]");
  r = good;
  r.mutable_settings()->set_voxel_m(std::numeric_limits<double>::quiet_NaN());
  expect(r, grpc::StatusCode::INVALID_ARGUMENT, "settings.voxel_m");
  r = good;
  r.mutable_settings()->set_max_iterations(1'000'000);
  expect(r, grpc::StatusCode::INVALID_ARGUMENT, "settings.max_iterations");
  r = good;
  r.mutable_settings()->set_method(static_cast<v1::RegistrationMethod>(77));
  expect(r, grpc::StatusCode::INVALID_ARGUMENT, "settings.method");
  r = good;
  r.mutable_source()->mutable_stored()->set_stream("datasets/none/streams/scans");
  expect(r, grpc::StatusCode::NOT_FOUND, "source.stored.stream");
  r = good;
  r.mutable_source()->mutable_stored()->set_stream(std::string(1 << 20, 'a'));
  expect(r, grpc::StatusCode::INVALID_ARGUMENT, "source.stored.stream");

  r = good;
  r.mutable_settings()->set_voxel_m(1e-300);  // more voxels than a grid can index
  expect(r, grpc::StatusCode::INVALID_ARGUMENT, "voxel");
  // Settings at their extremes are answered, not crashed on.
  r = good;
  r.mutable_settings()->set_trim_fraction(1e-9);
  r.mutable_settings()->set_threads(1'000'000);
  r.mutable_settings()->set_kernel(v1::ROBUST_KERNEL_CAUCHY);
  r.mutable_settings()->set_kernel_width(1e308);
  r.mutable_settings()->add_max_correspondence_distance_m(1e300);
  const grpc::Status extreme = call(r);
  EXPECT_TRUE(extreme.ok() || extreme.error_code() == grpc::StatusCode::INVALID_ARGUMENT)
      << extreme.error_message();

  // Clouds that do not overlap: answered, as not converged with no fitness.
  PointCloud far = cube;
  for (auto& p : far.points) p += Eigen::Vector3d(50, 0, 0);
  v1::RegisterPairRequest apart = good;
  *apart.mutable_source()->mutable_inline_cloud() = Inline(far);
  v1::PairRegistration none;
  ASSERT_TRUE(call(apart, &none).ok());
  EXPECT_FALSE(none.converged());
  EXPECT_EQ(none.fitness(), 0);

  // Nobody without a token registers anything.
  auto anonymous = ContextWithToken("");
  v1::PairRegistration ignored;
  EXPECT_EQ(registration_->RegisterPair(anonymous.get(), good, &ignored).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  // Over the CLI: a cloud file that is not one exits 3 naming the flag.
  const auto bad = dir_.path() / "bad.pcd";
  std::ofstream(bad) << "VERSION 0.7\nFIELDS x y z\n";
  const CommandResult cli = Cli({"registration", "pair", "--source", bad.string(), "--target",
                                 bad.string(), "--json"});
  EXPECT_EQ(cli.exit_code, 3) << cli.err;
  EXPECT_NE(cli.err.find("--source"), std::string::npos) << cli.err;
}

TEST_F(RegistrationTest, SequenceRequestsThatCannotRunAreRefusedAndQueueNothing) {
  GTB_REQUIRE_SHARED_DATA("scans/3dtk_dat/scan002.3d");
  ASSERT_NO_FATAL_FAILURE(ImportThreeDtk(/*hidden=*/true));
  auto expect = [&](const v1::SequenceRegistrationRequest& r, grpc::StatusCode code,
                    const std::string& field) {
    v1::Operation op;
    const grpc::Status status = StartSequence(r, &op);
    EXPECT_EQ(status.error_code(), code) << field << ": " << status.error_message();
    EXPECT_NE(status.error_message().find(field), std::string::npos) << status.error_message();
  };
  v1::SequenceRegistrationRequest r = SequenceRequest();
  r.set_scans("datasets/tdk/streams/nope");
  expect(r, grpc::StatusCode::NOT_FOUND, "request.scans");
  r = SequenceRequest();
  r.set_scans("datasets/tdk/streams/scanner-pose");
  expect(r, grpc::StatusCode::INVALID_ARGUMENT, "request.scans");
  r = SequenceRequest();
  r.set_initial_poses("datasets/tdk/streams/scans");
  expect(r, grpc::StatusCode::INVALID_ARGUMENT, "request.initial_poses");
  r = SequenceRequest();
  r.clear_pose_stream();
  expect(r, grpc::StatusCode::INVALID_ARGUMENT, "request.pose_stream");
  r = SequenceRequest();
  r.set_pose_stream("scans");  // exists, and is not a pose stream
  expect(r, grpc::StatusCode::FAILED_PRECONDITION, "request.pose_stream");
  r = SequenceRequest();
  r.set_pose_stream("scanner-pose");  // a pose stream, but it holds the odometry
  expect(r, grpc::StatusCode::FAILED_PRECONDITION, "already holds 3 acquisitions");
  r = SequenceRequest();
  r.set_map_stream("registered");
  expect(r, grpc::StatusCode::INVALID_ARGUMENT, "request.map_stream");
  r = SequenceRequest();
  r.mutable_settings()->set_global(true);
  expect(r, grpc::StatusCode::INVALID_ARGUMENT, "request.settings.global");
  r = SequenceRequest();
  r.set_from_ns(std::numeric_limits<int64_t>::max());
  expect(r, grpc::StatusCode::INVALID_ARGUMENT, "request.from_ns");
  r = SequenceRequest();
  r.set_to_ns(std::numeric_limits<int64_t>::min() + 1);
  r.set_from_ns(std::numeric_limits<int64_t>::min());
  expect(r, grpc::StatusCode::FAILED_PRECONDITION, "0 scans");
  r = SequenceRequest();
  r.set_map_quantization_bits(31);
  expect(r, grpc::StatusCode::INVALID_ARGUMENT, "request.map_quantization_bits");
  r = SequenceRequest();
  r.set_min_fitness(std::numeric_limits<double>::quiet_NaN());
  expect(r, grpc::StatusCode::INVALID_ARGUMENT, "request.min_fitness");

  // A submitter may neither start one nor see that the hidden dataset exists.
  const std::string alice = curator_->CreateToken("alice", v1::ROLE_SUBMITTER);
  v1::Operation refused;
  EXPECT_EQ(StartSequence(SequenceRequest(), &refused, alice).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  v1::RegisterPairRequest peek;
  peek.mutable_source()->mutable_stored()->set_stream("datasets/tdk/streams/scans");
  peek.mutable_target()->mutable_stored()->set_stream("datasets/tdk/streams/scans");
  v1::PairRegistration ignored;
  auto context = ContextWithToken(alice);
  const grpc::Status hidden = registration_->RegisterPair(context.get(), peek, &ignored);
  EXPECT_EQ(hidden.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_NE(hidden.error_message().find("does not exist"), std::string::npos);

  v1::ListOperationsRequest list;
  v1::ListOperationsResponse listed;
  ASSERT_TRUE(operations_->ListOperations(curator_->Context().get(), list, &listed).ok());
  EXPECT_EQ(listed.operations_size(), 0);
  v1::Stream none;
  EXPECT_EQ(GetStream("datasets/tdk/streams/registered", &none).error_code(),
            grpc::StatusCode::NOT_FOUND);
}

TEST_F(RegistrationTest, CancelledOrKilledRunsLeaveNoHalfWrittenStream) {
  GTB_REQUIRE_SHARED_DATA("scans/3dtk_dat/scan002.3d");
  ASSERT_NO_FATAL_FAILURE(ImportThreeDtk());
  ASSERT_EQ(server_->Stop(SIGTERM), 0) << server_->log();
  // Testing only: the runner holds each operation it claims this long.
  Start({"--debug-hold-operation-ms", "600000"});
  v1::Operation op;
  ASSERT_TRUE(StartSequence(SequenceRequest(), &op, "", "tdk-1").ok());
  op = WaitUntilRunning(*operations_, curator_->token(), op);
  ASSERT_EQ(op.state(), v1::OPERATION_STATE_RUNNING);
  server_->Stop(SIGKILL);

  // After the restart it runs again, and once: three poses, one map.
  Start();
  const v1::Operation done = Wait(op.name());
  ASSERT_EQ(done.state(), v1::OPERATION_STATE_SUCCEEDED) << done.error().message();
  EXPECT_EQ(done.attempts(), 2);
  v1::SequenceRegistrationResult result;
  ASSERT_TRUE(done.response().UnpackTo(&result));
  EXPECT_FALSE(result.already_published());
  v1::Stream poses;
  ASSERT_TRUE(GetStream("datasets/tdk/streams/registered", &poses).ok());
  EXPECT_EQ(poses.acquisition_count(), 3);
  // The same request id answers with the same operation, and runs nothing.
  v1::Operation again;
  ASSERT_TRUE(StartSequence(SequenceRequest(), &again, "", "tdk-1").ok());
  EXPECT_EQ(again.name(), op.name());

  // A cancelled run (held, so it cannot finish first) writes nothing.
  ASSERT_EQ(server_->Stop(SIGTERM), 0) << server_->log();
  Start({"--debug-hold-operation-ms", "600000"});
  v1::SequenceRegistrationRequest other = SequenceRequest();
  other.set_pose_stream("registered-2");
  other.set_map_stream("map-2");
  v1::Operation second;
  ASSERT_TRUE(StartSequence(other, &second).ok());
  v1::CancelOperationRequest cancel;
  cancel.set_name(second.name());
  v1::Operation cancelled;
  ASSERT_TRUE(operations_->CancelOperation(curator_->Context().get(), cancel, &cancelled).ok());
  // A held running operation learns of the cancel at its first report; a
  // queued one ends at once.
  ASSERT_EQ(server_->Stop(SIGTERM), 0) << server_->log();
  Start();
  const v1::Operation ended = Wait(second.name());
  EXPECT_EQ(ended.state(), v1::OPERATION_STATE_CANCELLED) << ended.error().message();
  v1::Stream absent;
  EXPECT_EQ(GetStream("datasets/tdk/streams/registered-2", &absent).error_code(),
            grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(GetStream("datasets/tdk/streams/map-2", &absent).error_code(),
            grpc::StatusCode::NOT_FOUND);
}

}  // namespace
}  // namespace gtbench::testing
