// GT fusion end to end: a simulated rig (three theodolite stations on the
// ETH prism triangle, an iSpace sensor and wheel encoders on a robot driving
// curves for 40 s) is recorded as device captures; gtbench-gateway replays
// them into a real gtbenchd; a curator starts a fusion operation over the
// streams that publishes a new GT version of a sequence; a submission
// scored against version 1 is re-scored against version 2 and the
// leaderboard ranks against it. Then: the fused GT is more accurate than
// the best source alone; a repeated request id returns the same operation;
// a run that finds its result already published adds no version; bad
// requests name the field and queue nothing; a submitter cannot start or
// see fusion operations; a SIGKILLed server resumes a queued operation.
#include <signal.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <random>
#include <thread>

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/strings/str_cat.h"
#include "common/text/decimal_stamp.h"
#include "common/trajectory/trajectory.h"
#include "drivers/gateway/device_session.h"
#include "drivers/geocom/geocom.h"
#include "drivers/ispace/ispace_csv.h"
#include "drivers/odometry/odometry.h"
#include "gtbench/v1/fusion.grpc.pb.h"
#include "gtbench/v1/ingestion.grpc.pb.h"
#include "gtbench/v1/operations.grpc.pb.h"
#include "tests/integration/gateway_process.h"
#include "tests/integration/harness.h"
#include "tests/integration/ingestion_reads.h"
#include "tests/integration/operation_waits.h"
#include "tests/support/eth_prism_rig.h"

namespace gtbench::testing {
namespace {

using std::chrono::seconds;

constexpr int64_t kT0Ns = 1'000'000'000'000;  // the rig's clock at the start
constexpr double kDurationS = 40;
constexpr double kSpeed = 0.5;

struct Planar {
  double x = 0, y = 0, theta = 0;
};

// Omega(t) = 0.3 sin(0.2 t), integrated on a 1 ms grid from (1, 2, 0.3).
class Truth {
 public:
  Truth() {
    Planar p{1, 2, 0.3};
    for (int k = 0; k <= static_cast<int>(kDurationS * 1000); ++k) {
      grid_.push_back(p);
      const double t = (k + 0.5) * 1e-3;
      const double omega = Omega(t);
      const double mid = p.theta + omega * 0.5e-3;
      p.x += kSpeed * std::cos(mid) * 1e-3;
      p.y += kSpeed * std::sin(mid) * 1e-3;
      p.theta += omega * 1e-3;
    }
  }
  static double Omega(double t) { return 0.3 * std::sin(0.2 * t); }
  // At a multiple of 1 ms after the start.
  Planar At(int64_t stamp_ns) const {
    const int64_t k = (stamp_ns - kT0Ns) / 1'000'000;
    return grid_[std::clamp<int64_t>(k, 0, static_cast<int64_t>(grid_.size()) - 1)];
  }

 private:
  std::vector<Planar> grid_;
};


Eigen::Vector3d InWorld(const Planar& pose, const Eigen::Vector3d& body) {
  return Eigen::Vector3d(pose.x + std::cos(pose.theta) * body.x() - std::sin(pose.theta) * body.y(),
                         pose.y + std::sin(pose.theta) * body.x() + std::cos(pose.theta) * body.y(),
                         body.z());
}

std::string TumLine(int64_t stamp_ns, const Planar& p) {
  return StrCat(FormatDecimalSeconds(stamp_ns), " ", p.x, " ", p.y, " 0 0 0 ",
                std::sin(p.theta / 2), " ", std::cos(p.theta / 2), "\n");
}

struct Recording {
  double ispace_mean_error_m = 0;
  std::string gt_v1_tum;       // the iSpace track as the first GT version
  std::string submission_tum;  // truth + 2 cm noise
};

// Writes ispace.csv, wheels.txt and p0/p1/p2.geocom under `dir`.
Recording RecordRig(const Truth& truth, const std::filesystem::path& dir) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 1);
  Recording out;
  // iSpace at 10 Hz: 5 mm, 0.3 deg; three outliers 30 cm off.
  std::vector<drivers::ISpacePose> ispace;
  double error_sum = 0;
  for (int k = 0; k <= static_cast<int>(kDurationS * 10); ++k) {
    const int64_t t = kT0Ns + int64_t{k} * 100'000'000;
    const Planar p = truth.At(t);
    drivers::ISpacePose pose;
    pose.stamp_ns = t;
    Planar measured{p.x + 0.005 * noise(rng), p.y + 0.005 * noise(rng),
                    p.theta + 0.0052 * noise(rng)};
    if (k == 100 || k == 200 || k == 300) measured.x += 0.3;
    if (k != 100 && k != 200 && k != 300) {
      error_sum += std::hypot(measured.x - p.x, measured.y - p.y);
    }
    pose.position_m = Eigen::Vector3d(measured.x, measured.y, 0.005 * noise(rng));
    pose.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(measured.theta, Eigen::Vector3d::UnitZ()));
    const double sigmas[6] = {0.005, 0.005, 0.005, 0.0052, 0.0052, 0.0052};
    for (int i = 0; i < 6; ++i) pose.covariance(i, i) = sigmas[i] * sigmas[i];
    ispace.push_back(pose);
    out.gt_v1_tum += TumLine(t, measured);
    const Planar noisy{p.x + 0.02 * noise(rng), p.y + 0.02 * noise(rng), p.theta};
    out.submission_tum += TumLine(t, noisy);
  }
  out.ispace_mean_error_m = error_sum / (ispace.size() - 3);
  std::ofstream(dir / "ispace.csv") << drivers::WriteISpaceCsv(ispace);

  // Wheels at 50 Hz: the real wheels are 1 % larger than the nominal 0.2 m,
  // the counters start near the 32-bit wrap.
  drivers::OdometryParams real;
  real.wheel_diameter_left_m = real.wheel_diameter_right_m = 0.202;
  real.counts_per_revolution = 4096;
  real.wheel_base_m = 0.5;
  std::vector<drivers::WheelCommand> commands;
  for (int k = 0; k < static_cast<int>(kDurationS * 50); ++k) {
    commands.push_back({kSpeed, Truth::Omega((k + 0.5) * 0.02), 0.02});
  }
  const auto counts = drivers::SimulateWheelCounts(real, commands, {kT0Ns, 4294960000u, 100u});
  std::ofstream wheels(dir / "wheels.txt");
  for (const auto& c : counts) wheels << drivers::EncodeOdometryLine(c);

  // Three stations measure their prism at once, at 1 Hz, 0.7 mm per axis;
  // TMC_GetCoordinate replies (E, N, H, CoordTime in ms) as captured.
  const auto rig = EthRigPrisms();
  for (int i = 0; i < 3; ++i) {
    std::ofstream capture(dir / StrCat("p", i, ".geocom"));
    for (int k = 0; k < static_cast<int>(kDurationS); ++k) {
      const int64_t t = kT0Ns + int64_t{k} * 1'000'000'000 + 50'000'000;
      const Eigen::Vector3d at = InWorld(truth.At(t), rig[i]) +
                                 0.0007 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      drivers::GeocomReply reply;
      const std::string ms = StrCat(t / 1'000'000);
      reply.params = {StrCat(at.x()), StrCat(at.y()), StrCat(at.z()), ms,
                      StrCat(at.x()), StrCat(at.y()), StrCat(at.z()), ms};
      capture << drivers::EncodeGeocomReply(reply);
    }
  }
  return out;
}

class FusionTest : public ::testing::Test {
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
    fusion_ = v1::FusionService::NewStub(curator_->channel());
    operations_ = v1::OperationsService::NewStub(curator_->channel());
  }

  void CreateStream(const std::string& id, v1::StreamKind kind) {
    v1::CreateStreamRequest request;
    request.set_parent("datasets/arena");
    request.set_stream_id(id);
    request.mutable_stream()->set_kind(kind);
    request.mutable_stream()->set_device(id);
    request.mutable_stream()->set_frame("world");
    v1::Stream stream;
    ASSERT_TRUE(ingestion_->CreateStream(curator_->Context().get(), request, &stream).ok());
  }

  v1::FusionRequest Request() const {
    v1::FusionRequest request;
    v1::FusionSource* prisms = request.add_sources();
    prisms->set_stream("datasets/arena/streams/prism-p0");
    prisms->set_clock(v1::CLOCK_MAPPING_DEVICE);
    prisms->mutable_prism_rig()->add_more_streams("datasets/arena/streams/prism-p1");
    prisms->mutable_prism_rig()->add_more_streams("datasets/arena/streams/prism-p2");
    prisms->mutable_prism_rig()->set_prism_sigma_m(0.0007);
    v1::FusionSource* ispace = request.add_sources();
    ispace->set_stream("datasets/arena/streams/ispace");
    ispace->set_clock(v1::CLOCK_MAPPING_DEVICE);
    v1::FusionSource* wheels = request.add_sources();
    wheels->set_stream("datasets/arena/streams/wheels");
    wheels->set_clock(v1::CLOCK_MAPPING_DEVICE);
    wheels->mutable_wheels()->set_wheel_diameter_m(0.2);
    wheels->mutable_wheels()->set_ticks_per_revolution(4096);
    wheels->mutable_wheels()->set_wheel_base_m(0.5);
    request.set_planar(true);
    request.set_output_interval_ns(100'000'000);
    request.set_publish_to("benchmarks/arena/sequences/run1");
    return request;
  }

  grpc::Status Start(const v1::FusionRequest& request, const std::string& request_id,
                     v1::Operation* op, const std::string& token = "") {
    v1::StartFusionRequest start;
    *start.mutable_request() = request;
    start.set_request_id(request_id);
    auto context = ContextWithToken(token.empty() ? curator_->token() : token);
    return fusion_->StartFusion(context.get(), start, op);
  }

  v1::Operation Wait(const std::string& name) {
    return WaitUntilDone(*operations_, curator_->token(), name);
  }

  Trajectory FetchGroundTruth(const std::string& sequence) {
    v1::GetGroundTruthRequest request;
    request.set_sequence(sequence);
    auto context = curator_->Context();
    auto reader = curator_->stub().GetGroundTruth(context.get(), request);
    v1::TrajectoryChunk chunk;
    Trajectory out;
    while (reader->Read(&chunk)) {
      for (int i = 0; i < chunk.stamps_ns_size(); ++i) {
        out.stamps_ns.push_back(chunk.stamps_ns(i));
        out.positions.emplace_back(chunk.positions(3 * i), chunk.positions(3 * i + 1),
                                   chunk.positions(3 * i + 2));
      }
    }
    EXPECT_TRUE(reader->Finish().ok());
    return out;
  }

  // The benchmark (GT v1: the iSpace track), alice's submission scored
  // against it, the dataset, and the gateway's replay of the captures.
  void SeedArena() {
  const auto rig_dir = dir_.path() / "rig";
  std::filesystem::create_directories(rig_dir);
  recording_ = RecordRig(truth_, rig_dir);

  // The benchmark, with a GT made of the iSpace track, and a submission
  // scored against it.
  v1::Benchmark benchmark;
  *benchmark.add_metrics() = ApeSe3Metric();
  ASSERT_TRUE(curator_->CreateBenchmark("arena", benchmark).ok());
  ASSERT_TRUE(curator_->AddSequence("arena", "run1", recording_.gt_v1_tum, false, "v1.txt").ok());
  alice_ = std::make_unique<Client>(server_->address(),
                                        curator_->CreateToken("alice", v1::ROLE_SUBMITTER));
  v1::CreateSubmissionResponse submitted;
  ASSERT_TRUE(alice_->Submit("arena", "noisy", {{"run1", recording_.submission_tum}}, &submitted).ok());
  first_ = alice_->WaitForResult(submitted.submission().name());
  ASSERT_EQ(first_.state(), v1::SUBMISSION_STATE_SUCCEEDED);
  ASSERT_EQ(first_.scores(0).ground_truth_version(), 1);

  // The dataset and its streams; the gateway replays the captures.
  v1::CreateDatasetRequest dataset;
  dataset.set_dataset_id("arena");
  dataset.mutable_dataset()->set_title("simulated arena");
  v1::Dataset created;
  ASSERT_TRUE(ingestion_->CreateDataset(curator_->Context().get(), dataset, &created).ok());
  for (int i = 0; i < 3; ++i) CreateStream(StrCat("prism-p", i), v1::STREAM_KIND_PRISM);
  CreateStream("ispace", v1::STREAM_KIND_POSE_6DOF);
  CreateStream("wheels", v1::STREAM_KIND_ODOMETRY);
  std::ofstream(rig_dir / "gateway.token")
      << curator_->CreateToken("arena-gw", v1::ROLE_GATEWAY) << "\n";
  std::ofstream config(rig_dir / "rig.yaml");
  config << "server: " << server_->address() << "\n"
         << "token_file: gateway.token\ndataset: datasets/arena\ngateway: arena-gw\n"
         << "spool: spool\ndevices:\n"
         << "  - { name: ispace, protocol: ispace, stream: ispace, source: { replay: ispace.csv } }\n"
         << "  - { name: wheels, protocol: odometry, stream: wheels, source: { replay: wheels.txt },"
            " params: { wheel_diameter_m: 0.2, counts_per_revolution: 4096, wheel_base_m: 0.5 } }\n";
  for (int i = 0; i < 3; ++i) {
    config << "  - { name: ts" << i << ", protocol: geocom, stream: prism-p" << i
           << ", source: { replay: p" << i << ".geocom }, params: { rpc: 2082, target: p" << i
           << " } }\n";
  }
  config.close();
  {
    GatewayProcess gateway(rig_dir / "rig.yaml", rig_dir / "gateway.log", /*once=*/true);
    ASSERT_EQ(gateway.Wait(seconds(60)), 0) << ReadFile(rig_dir / "gateway.log");
  }
  grpc::Status listed;
  ASSERT_EQ(ListAllAcquisitions(*ingestion_, curator_->token(), "datasets/arena/streams/prism-p2",
                                &listed)
                .size(),
            static_cast<size_t>(kDurationS))
      << ReadFile(rig_dir / "gateway.log");

  }

  TempDir dir_;
  std::filesystem::path data_dir_;
  std::unique_ptr<ServerProcess> server_;
  std::unique_ptr<Client> curator_;
  std::unique_ptr<v1::IngestionService::Stub> ingestion_;
  std::unique_ptr<v1::FusionService::Stub> fusion_;
  std::unique_ptr<v1::OperationsService::Stub> operations_;
  const Truth truth_;
  Recording recording_;
  std::unique_ptr<Client> alice_;
  v1::Submission first_;
};

TEST_F(FusionTest, GatewayToFusionToANewGroundTruthVersionThatRescores) {
  ASSERT_NO_FATAL_FAILURE(SeedArena());
  const Truth& truth = truth_;
  const Recording& recording = recording_;
  Client* alice = alice_.get();
  const v1::Submission& first = first_;
  // Fusion, as an operation.
  v1::Operation op;
  ASSERT_TRUE(Start(Request(), "fuse-run1", &op).ok());
  EXPECT_EQ(op.kind(), "fusion");
  const v1::Operation done = Wait(op.name());
  ASSERT_EQ(done.state(), v1::OPERATION_STATE_SUCCEEDED) << done.error().message() << "\n"
                                                         << server_->log();
  v1::FusionResult result;
  ASSERT_TRUE(done.response().UnpackTo(&result));
  EXPECT_EQ(result.ground_truth_version(), 2);
  EXPECT_FALSE(result.already_published());
  EXPECT_EQ(result.covariance_dim(), 3);
  EXPECT_NEAR(result.poses(), kDurationS * 10, 11);
  ASSERT_EQ(result.sources_size(), 3);
  EXPECT_EQ(result.sources(0).stream(), "datasets/arena/streams/prism-p0");
  EXPECT_GE(result.sources(0).triplets_accepted(), 30);
  // The session's distance table: the rig's 534.4, 503.5, 412.5 mm, with
  // the spread of 0.7 mm per-axis prism noise (~1 mm per distance).
  ASSERT_EQ(result.sources(0).prism_distance_mean_m_size(), 3);
  const double rig_mm[3] = {534.4, 503.5, 412.5};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(result.sources(0).prism_distance_mean_m(k) * 1e3, rig_mm[k], 0.5);
    EXPECT_GT(result.sources(0).prism_distance_std_m(k) * 1e3, 0.3);
    EXPECT_LT(result.sources(0).prism_distance_std_m(k) * 1e3, 2.0);
  }
  EXPECT_GE(result.sources(1).rows_gated(), 3);  // the three iSpace outliers
  const auto report = nlohmann::json::parse(result.report_json());
  EXPECT_NEAR(report["wheel_scale"].get<double>(), 1.01, 0.004);

  // The new version is more accurate than the best source alone.
  const Trajectory fused = FetchGroundTruth("benchmarks/arena/sequences/run1");
  ASSERT_EQ(fused.size(), static_cast<size_t>(result.poses()));
  double error_sum = 0;
  for (size_t i = 0; i < fused.size(); ++i) {
    const Planar p = truth.At(fused.stamps_ns[i]);
    error_sum += std::hypot(fused.positions[i].x() - p.x, fused.positions[i].y() - p.y);
  }
  const double fused_mean = error_sum / fused.size();
  std::cout << "fused GT mean position error " << fused_mean * 1e3 << " mm (iSpace alone "
            << recording.ispace_mean_error_m * 1e3 << " mm), wheel scale "
            << report["wheel_scale"].get<double>() << ", triplets accepted "
            << result.sources(0).triplets_accepted() << "\n";
  EXPECT_LT(fused_mean, 0.5 * recording.ispace_mean_error_m)
      << "fused " << fused_mean << " m, iSpace alone " << recording.ispace_mean_error_m << " m";

  // The submission is re-scored against version 2; the leaderboard says so.
  const v1::Submission rescored = alice->WaitForResult(first.name());
  ASSERT_EQ(rescored.state(), v1::SUBMISSION_STATE_SUCCEEDED);
  EXPECT_EQ(rescored.scores(0).ground_truth_version(), 2);
  EXPECT_NE(rescored.scores(0).value(), first.scores(0).value());
  v1::GetLeaderboardRequest board_request;
  board_request.set_benchmark("benchmarks/arena");
  v1::Leaderboard board;
  ASSERT_TRUE(alice->stub().GetLeaderboard(alice->Context().get(), board_request, &board).ok());
  ASSERT_EQ(board.ranked_against_size(), 1);
  EXPECT_EQ(board.ranked_against(0).ground_truth_version(), 2);

  // The same request id: the same operation, nothing run again.
  v1::Operation same;
  ASSERT_TRUE(Start(Request(), "fuse-run1", &same).ok());
  EXPECT_EQ(same.name(), op.name());
  EXPECT_TRUE(same.done());
  // A new run over the same data, from the CLI, finds its result published:
  // no version 3.
  std::string request_json;
  ASSERT_TRUE(google::protobuf::util::MessageToJsonString(Request(), &request_json).ok());
  std::ofstream(dir_.path() / "fusion.json") << request_json;
  const std::vector<std::string> connection = {"--server", server_->address(), "--token",
                                               curator_->token()};
  auto with = [&](std::vector<std::string> args) {
    args.insert(args.end(), connection.begin(), connection.end());
    return RunCli(args);
  };
  const CommandResult rerun = with({"fusion", "start", "--request",
                                    (dir_.path() / "fusion.json").string(), "--wait", "--json"});
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  const auto again = nlohmann::json::parse(rerun.out);
  EXPECT_EQ(again["state"], "succeeded");
  EXPECT_EQ(again["response"]["already_published"], true);
  EXPECT_EQ(again["response"]["ground_truth_version"], 2);
  EXPECT_TRUE(again["response"]["report"].contains("smoother") ||
              again["response"]["report"].contains("sources"));
  const CommandResult listed_cli = with({"operation", "list", "--kind", "fusion", "--json"});
  ASSERT_EQ(listed_cli.exit_code, 0) << listed_cli.err;
  EXPECT_EQ(nlohmann::json::parse(listed_cli.out)["operations"].size(), 2u);  // before the dry run
  const CommandResult got = with({"operation", "get", op.name(), "--json"});
  ASSERT_EQ(got.exit_code, 0) << got.err;
  EXPECT_EQ(nlohmann::json::parse(got.out)["request"]["publish_to"],
            "benchmarks/arena/sequences/run1");
  // A request file that is not a FusionRequest: exit 3, naming the file.
  std::ofstream(dir_.path() / "bad.json") << R"({"sources": [{"strem": "x"}]})";
  const CommandResult bad = with({"fusion", "start", "--request",
                                  (dir_.path() / "bad.json").string()});
  EXPECT_EQ(bad.exit_code, 3);
  EXPECT_NE(bad.err.find("bad.json"), std::string::npos) << bad.err;

  // A dry run over the first 10 s only: fewer poses, nothing published.
  v1::FusionRequest span = Request();
  span.set_publish_to("");
  span.set_from_device_ns(kT0Ns);
  span.set_to_device_ns(kT0Ns + 10'000'000'000);
  v1::Operation dry;
  ASSERT_TRUE(Start(span, "", &dry).ok());
  const v1::Operation dry_done = Wait(dry.name());
  ASSERT_EQ(dry_done.state(), v1::OPERATION_STATE_SUCCEEDED) << dry_done.error().message();
  v1::FusionResult dry_result;
  ASSERT_TRUE(dry_done.response().UnpackTo(&dry_result));
  EXPECT_NEAR(dry_result.poses(), 100, 2);
  EXPECT_TRUE(dry_result.sequence().empty());
  EXPECT_EQ(dry_result.ground_truth_version(), 0);

  // A submitter may neither start fusion nor see the operations.
  v1::Operation refused;
  EXPECT_EQ(Start(Request(), "", &refused, alice->token()).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  v1::GetOperationRequest get;
  get.set_name(op.name());
  v1::Operation seen;
  EXPECT_EQ(operations_->GetOperation(alice->Context().get(), get, &seen).error_code(),
            grpc::StatusCode::NOT_FOUND);
  v1::ListOperationsRequest list;
  v1::ListOperationsResponse listed_ops;
  ASSERT_TRUE(operations_->ListOperations(alice->Context().get(), list, &listed_ops).ok());
  EXPECT_EQ(listed_ops.operations_size(), 0);
}

TEST_F(FusionTest, AServerKilledMidOperationRunsItAgainAfterTheRestart) {
  ASSERT_NO_FATAL_FAILURE(SeedArena());
  ASSERT_EQ(server_->Stop(SIGTERM), 0) << server_->log();
  // Testing only: the runner holds each operation it claims this long.
  Start({"--debug-hold-operation-ms", "600000"});
  v1::Operation op;
  ASSERT_TRUE(Start(Request(), "", &op).ok());
  op = WaitUntilRunning(*operations_, curator_->token(), op);
  ASSERT_EQ(op.state(), v1::OPERATION_STATE_RUNNING);
  EXPECT_EQ(op.attempts(), 1);
  server_->Stop(SIGKILL);

  Start();
  const v1::Operation done = Wait(op.name());
  ASSERT_EQ(done.state(), v1::OPERATION_STATE_SUCCEEDED) << done.error().message();
  EXPECT_EQ(done.attempts(), 2);
  v1::FusionResult result;
  ASSERT_TRUE(done.response().UnpackTo(&result));
  EXPECT_EQ(result.ground_truth_version(), 2);
}

TEST_F(FusionTest, BadRequestsNameTheFieldAndQueueNothing) {
  v1::Benchmark benchmark;
  *benchmark.add_metrics() = ApeSe3Metric();
  ASSERT_TRUE(curator_->CreateBenchmark("arena", benchmark).ok());
  ASSERT_TRUE(curator_
                  ->AddSequence("arena", "run1", "1.0 0 0 0 0 0 0 1\n2.0 1 0 0 0 0 0 1\n", false)
                  .ok());
  v1::CreateDatasetRequest dataset;
  dataset.set_dataset_id("arena");
  v1::Dataset created;
  ASSERT_TRUE(ingestion_->CreateDataset(curator_->Context().get(), dataset, &created).ok());
  CreateStream("prism-p0", v1::STREAM_KIND_PRISM);
  CreateStream("prism-p1", v1::STREAM_KIND_PRISM);
  CreateStream("prism-p2", v1::STREAM_KIND_PRISM);
  CreateStream("ispace", v1::STREAM_KIND_POSE_6DOF);
  CreateStream("wheels", v1::STREAM_KIND_ODOMETRY);
  CreateStream("scans", v1::STREAM_KIND_POINT_CLOUD);

  auto expect_refused = [&](const v1::FusionRequest& request, grpc::StatusCode code,
                            const std::string& names) {
    v1::Operation op;
    const grpc::Status status = Start(request, "", &op);
    EXPECT_EQ(status.error_code(), code) << status.error_message();
    EXPECT_NE(status.error_message().find(names), std::string::npos) << status.error_message();
  };
  v1::FusionRequest r = Request();
  r.mutable_sources(1)->set_stream("datasets/arena/streams/missing");
  expect_refused(r, grpc::StatusCode::NOT_FOUND, "sources[1].stream");
  r = Request();
  r.mutable_sources(2)->set_stream("datasets/arena/streams/scans");
  expect_refused(r, grpc::StatusCode::INVALID_ARGUMENT, "point-cloud");
  r = Request();
  r.mutable_sources(1)->set_stream("datasets/arena/streams/prism-p1");
  expect_refused(r, grpc::StatusCode::INVALID_ARGUMENT, "named twice");
  r = Request();
  r.set_publish_to("benchmarks/arena/sequences/nope");
  expect_refused(r, grpc::StatusCode::NOT_FOUND, "publish_to");
  r = Request();
  r.set_publish_to(std::string(1 << 20, 'x'));
  expect_refused(r, grpc::StatusCode::INVALID_ARGUMENT, "publish_to");
  r = Request();
  r.set_gate_probability(std::nan(""));
  expect_refused(r, grpc::StatusCode::INVALID_ARGUMENT, "gate_probability");
  r = Request();
  r.set_output_interval_ns(5);
  expect_refused(r, grpc::StatusCode::INVALID_ARGUMENT, "output_interval_ns");
  r = Request();
  r.set_from_device_ns(2'000'000'000);
  r.set_to_device_ns(1'000'000'000);
  expect_refused(r, grpc::StatusCode::INVALID_ARGUMENT, "to_device_ns");
  expect_refused(v1::FusionRequest(), grpc::StatusCode::INVALID_ARGUMENT, "sources");
  v1::ListOperationsRequest list;
  v1::ListOperationsResponse listed;
  ASSERT_TRUE(operations_->ListOperations(curator_->Context().get(), list, &listed).ok());
  EXPECT_EQ(listed.operations_size(), 0);

  // Streams that exist but hold too little: the operation fails, saying why,
  // and the sequence keeps its version.
  v1::Operation op;
  ASSERT_TRUE(Start(Request(), "", &op).ok());
  const v1::Operation done = Wait(op.name());
  EXPECT_EQ(done.state(), v1::OPERATION_STATE_FAILED);
  EXPECT_EQ(done.error().code(), static_cast<int>(grpc::StatusCode::FAILED_PRECONDITION));
  EXPECT_NE(done.error().message().find("prism-p0"), std::string::npos) << done.error().message();
  // Cancelling a finished operation leaves it as it is.
  v1::CancelOperationRequest cancel;
  cancel.set_name(op.name());
  v1::Operation after;
  ASSERT_TRUE(operations_->CancelOperation(curator_->Context().get(), cancel, &after).ok());
  EXPECT_EQ(after.state(), v1::OPERATION_STATE_FAILED);
  v1::GetOperationRequest get;
  get.set_name("operations/0x1");
  EXPECT_EQ(operations_->GetOperation(curator_->Context().get(), get, &after).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  // A 1 MiB name: refused with a short, escaped message.
  get.set_name("operations/" + std::string(1 << 20, '7'));
  const grpc::Status huge = operations_->GetOperation(curator_->Context().get(), get, &after);
  EXPECT_EQ(huge.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_LT(huge.error_message().size(), 300u);
  v1::WaitOperationRequest wait;
  wait.set_name(op.name());
  wait.set_timeout_ms(-1);
  EXPECT_EQ(operations_->WaitOperation(curator_->Context().get(), wait, &after).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  // A request id with a control character, or of 1 MiB: refused, nothing queued.
  for (const std::string& id : {std::string("run\x1b[2J"), std::string(1 << 20, 'r')}) {
    v1::Operation refused;
    const grpc::Status status = Start(Request(), id, &refused);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(status.error_message().find("request_id"), std::string::npos);
    EXPECT_LT(status.error_message().size(), 300u);
  }
  // A submitter cannot cancel (or learn of) a curator's operation.
  const std::string bob = curator_->CreateToken("bob", v1::ROLE_SUBMITTER);
  auto as_bob = ContextWithToken(bob);
  EXPECT_EQ(operations_->CancelOperation(as_bob.get(), cancel, &after).error_code(),
            grpc::StatusCode::NOT_FOUND);
  // Anonymous callers are refused outright.
  v1::ListOperationsRequest anonymous_list;
  v1::ListOperationsResponse nothing;
  grpc::ClientContext anonymous;
  EXPECT_EQ(operations_->ListOperations(&anonymous, anonymous_list, &nothing).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  ASSERT_TRUE(operations_->ListOperations(curator_->Context().get(), list, &listed).ok());
  EXPECT_EQ(listed.operations_size(), 1);  // only the failed run above
}

}  // namespace
}  // namespace gtbench::testing
