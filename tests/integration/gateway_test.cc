// The gateway end to end: gtbench-gateway replays real scans (lossless and
// Draco streams) and a 16,702-pose trajectory into a real gtbenchd through
// a TCP proxy, while the test SIGKILLs the server and restarts it, cuts the
// link (resets, then refuses connections for a while) and SIGKILLs the
// gateway and starts it again. Afterwards every acquisition is stored
// exactly once, numbered 1..N in source order, and decodes to the bytes
// the source files hold.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/crypto/sha256.h"
#include "common/pointcloud/cloud_payload.h"
#include "common/pointcloud/formats.h"
#include "common/trajectory/formats.h"
#include "drivers/gateway/spool.h"
#include "drivers/nmea/nmea.h"
#include "gtbench/v1/auth.grpc.pb.h"
#include "gtbench/v1/ingestion.grpc.pb.h"
#include "tests/integration/gateway_process.h"
#include "tests/integration/harness.h"
#include "tests/integration/ingestion_reads.h"
#include "tests/integration/tcp_proxy.h"
#include "tests/support/test_data.h"

namespace gtbench::testing {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

class GatewayTest : public ::testing::Test {
 protected:
  std::unique_ptr<grpc::ClientContext> As(const std::string& token) {
    return ContextWithToken(token);
  }

  void StartServer() {
    server_ = ServerProcess::Start(dir_.path() / "server");
    ASSERT_TRUE(server_);
    channel_ = grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials());
    stub_ = v1::IngestionService::NewStub(channel_);
  }

  int64_t Position(const std::string& stream) {
    v1::GetStreamPositionRequest request;
    request.set_stream("datasets/rig/streams/" + stream);
    request.set_gateway("rig-e2e");
    v1::StreamPosition position;
    auto context = As(curator_);
    context->set_deadline(std::chrono::system_clock::now() + seconds(5));
    if (!stub_->GetStreamPosition(context.get(), request, &position).ok()) return -1;
    return position.has_acquisitions() ? static_cast<int64_t>(position.last_sequence_number()) : 0;
  }

  // Waits until `stream` has more than `at_least` stored.
  bool WaitForProgress(const std::string& stream, int64_t at_least, seconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < deadline) {
      if (Position(stream) > at_least) return true;
      std::this_thread::sleep_for(milliseconds(50));
    }
    return false;
  }

  std::vector<v1::Acquisition> List(const std::string& stream) {
    grpc::Status status;
    auto out = ListAllAcquisitions(*stub_, curator_, "datasets/rig/streams/" + stream, &status);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return out;
  }

  std::string ExportRaw(const std::string& stream, uint64_t seq) {
    grpc::Status status;
    auto file = ExportCloudFile(*stub_, curator_, "datasets/rig/streams/" + stream, seq,
                                v1::CLOUD_FILE_FORMAT_RAW, &status);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return file;
  }

  TempDir dir_;
  std::unique_ptr<ServerProcess> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::IngestionService::Stub> stub_;
  std::string curator_;
};

TEST_F(GatewayTest, KillsAndCutsCostNothing) {
  GTB_REQUIRE_SHARED_DATA("scans/libpointmatcher/cloudList.csv");
  GTB_REQUIRE_SHARED_DATA("scans/3dtk_dat/scan000.3d");
  GTB_REQUIRE_SHARED_DATA("trajectories/euroc/V102_groundtruth.csv");
  StartServer();
  curator_ = ReadCuratorToken(dir_.path() / "server");
  auto auth = v1::AuthService::NewStub(channel_);
  v1::CreateTokenRequest token_request;
  token_request.set_owner("rig-e2e");
  token_request.set_role(v1::ROLE_GATEWAY);
  v1::CreateTokenResponse token;
  ASSERT_TRUE(auth->CreateToken(As(curator_).get(), token_request, &token).ok());
  {
    v1::CreateDatasetRequest request;
    request.set_dataset_id("rig");
    v1::Dataset d;
    ASSERT_TRUE(stub_->CreateDataset(As(curator_).get(), request, &d).ok());
    auto stream = [&](const std::string& id, v1::StreamKind kind, v1::CloudEncoding encoding) {
      v1::CreateStreamRequest s;
      s.set_parent("datasets/rig");
      s.set_stream_id(id);
      s.mutable_stream()->set_kind(kind);
      s.mutable_stream()->set_cloud_encoding(encoding);
      v1::Stream out;
      ASSERT_TRUE(stub_->CreateStream(As(curator_).get(), s, &out).ok());
    };
    stream("car", v1::STREAM_KIND_POINT_CLOUD, v1::CLOUD_ENCODING_LOSSLESS);
    stream("uos", v1::STREAM_KIND_POINT_CLOUD, v1::CLOUD_ENCODING_DRACO);
    stream("uos-pose", v1::STREAM_KIND_POSE_6DOF, v1::CLOUD_ENCODING_UNSPECIFIED);
    stream("mocap", v1::STREAM_KIND_POSE_6DOF, v1::CLOUD_ENCODING_UNSPECIFIED);
  }
  TcpProxy proxy(server_->port());
  const auto config = dir_.path() / "rig.yaml";
  std::ofstream(dir_.path() / "gateway.token") << token.token() << "\n";
  std::ofstream(config) << "server: 127.0.0.1:" << proxy.port() << "\n"
                        << "token_file: gateway.token\n"
                        << "dataset: datasets/rig\n"
                        << "gateway: rig-e2e\n"
                        << "spool: spool\n"
                        << "push: { chunk_kib: 256, backoff_initial_ms: 50, backoff_max_ms: 400 }\n"
                        << "devices:\n"
                        << "  - { name: car, protocol: scans, stream: car, source: { path: "
                        << SharedDataPath("scans/libpointmatcher/cloudList.csv").string() << " } }\n"
                        << "  - { name: uos, protocol: scans, stream: uos, source: { path: "
                        << SharedDataPath("scans/3dtk_dat").string() << " } }\n"
                        << "  - { name: mocap, protocol: trajectory, stream: mocap, source: { path: "
                        << SharedDataPath("trajectories/euroc/V102_groundtruth.csv").string()
                        << " } }\n";
  const auto log = dir_.path() / "gateway.log";
  auto gateway = std::make_unique<GatewayProcess>(config, log, false);

  // 1. The server is SIGKILLed mid-stream and comes back on another port.
  ASSERT_TRUE(WaitForProgress("mocap", 0, seconds(60))) << ReadFile(log);
  const int64_t before_server_kill = Position("mocap");
  server_->Stop(SIGKILL);
  std::this_thread::sleep_for(milliseconds(300));
  StartServer();
  proxy.SetTarget(server_->port());
  // 2. The link is cut (reset), then refuses connections for a while.
  // (After the clouds, which go first, while the poses stream.)
  ASSERT_TRUE(WaitForProgress("mocap", 500, seconds(60))) << ReadFile(log);
  const int64_t before_cut = Position("mocap");
  proxy.Cut();
  std::this_thread::sleep_for(milliseconds(200));
  proxy.Cut(/*refuse=*/true);
  std::this_thread::sleep_for(milliseconds(700));
  proxy.Restore();
  // 3. The gateway is SIGKILLed mid-stream and started again, to finish.
  ASSERT_TRUE(WaitForProgress("mocap", before_cut + 100, seconds(60))) << ReadFile(log);
  const int64_t before_kill = Position("mocap");
  gateway->Kill();
  // Each blow fell mid-stream (the trajectory has 16,702 poses).
  std::printf("mocap stored when the server was killed: %lld, at the cut: %lld, when the "
              "gateway was killed: %lld\n",
              static_cast<long long>(before_server_kill), static_cast<long long>(before_cut),
              static_cast<long long>(before_kill));
  EXPECT_LT(before_cut, 16702);
  EXPECT_LT(before_kill, 16702);
  gateway = std::make_unique<GatewayProcess>(config, dir_.path() / "gateway2.log", true);
  ASSERT_EQ(gateway->Wait(seconds(240)), 0) << ReadFile(dir_.path() / "gateway2.log");
  EXPECT_GE(proxy.cuts(), 2);

  // Exactly once, in order, and the same values as the source files.
  auto trajectory = ReadTrajectoryFile(
      SharedDataPath("trajectories/euroc/V102_groundtruth.csv").string(), TrajectoryFormat::kAuto, {},
      nullptr);
  ASSERT_TRUE(trajectory.ok());
  auto mocap = List("mocap");
  ASSERT_EQ(mocap.size(), trajectory->size());
  for (size_t i = 0; i < mocap.size(); ++i) {
    ASSERT_EQ(mocap[i].sequence_number(), i + 1);
    ASSERT_EQ(mocap[i].device_time_ns(), trajectory->stamps_ns[i]);
    ASSERT_EQ(mocap[i].pose().pose().x(), trajectory->positions[i].x());
    ASSERT_EQ(mocap[i].pose().pose().z(), trajectory->positions[i].z());
  }
  const char* car_files[] = {"cloud.00000.vtk", "cloud.00001.vtk", "cloud.00002.vtk"};
  auto car = List("car");
  ASSERT_EQ(car.size(), 3u);
  for (size_t i = 0; i < car.size(); ++i) {
    auto cloud = ReadPointCloudFile(SharedDataPath("scans/libpointmatcher") / car_files[i]);
    ASSERT_TRUE(cloud.ok());
    const std::string payload = PackCloudPayload(*cloud);
    EXPECT_EQ(car[i].sequence_number(), i + 1);
    EXPECT_EQ(car[i].payload_sha256(), Sha256Hex(payload));
    EXPECT_EQ(Sha256Hex(ExportRaw("car", i + 1)), Sha256Hex(payload));  // lossless: identical
  }
  auto uos = List("uos");
  ASSERT_EQ(uos.size(), 3u);
  for (size_t i = 0; i < uos.size(); ++i) {
    auto cloud = ReadPointCloudFile(SharedDataPath("scans/3dtk_dat") /
                                    ("scan00" + std::to_string(i) + ".3d"));
    ASSERT_TRUE(cloud.ok());
    EXPECT_EQ(uos[i].payload_sha256(), Sha256Hex(PackCloudPayload(ThreeDtkCloudToRightHanded(*cloud))));
    // Draco: the decode is the one recorded on arrival.
    EXPECT_EQ(Sha256Hex(ExportRaw("uos", i + 1)), uos[i].point_cloud().decoded_sha256());
  }
  EXPECT_EQ(List("uos-pose").size(), 3u);
}

}  // namespace
}  // namespace gtbench::testing

namespace gtbench::testing {
namespace {

// The README's newcomer path: gtbenchd --demo writes a recorded rig session
// and its config; one gateway run stores it; the scans export as PLY.
TEST(DemoRigTest, ReplaysTheRecordedSessionAndExportsAPly) {
  TempDir dir;
  auto server = ServerProcess::Start(dir.path() / "data", {"--demo"});
  ASSERT_TRUE(server);
  const auto rig = dir.path() / "data" / "demo" / "rig";
  const auto log = dir.path() / "gateway.log";
  {
    GatewayProcess gateway(rig / "rig.yaml", log, true);
    ASSERT_EQ(gateway.Wait(seconds(120)), 0) << ReadFile(log);
  }
  EXPECT_NE(ReadFile(log).find("all acked"), std::string::npos) << ReadFile(log);
  const std::string curator = ReadCuratorToken(dir.path() / "data");
  const std::vector<std::string> conn = {"--server", server->address(), "--token", curator};
  auto with = [&](std::vector<std::string> args) {
    args.insert(args.end(), conn.begin(), conn.end());
    return RunCli(args);
  };
  auto streams = with({"stream", "list", "--dataset", "demo-rig", "--json"});
  ASSERT_EQ(streams.exit_code, 0) << streams.err;
  std::map<std::string, int64_t> counts;
  const nlohmann::json listed = nlohmann::json::parse(streams.out);
  for (const auto& s : listed["streams"]) {
    counts[s["name"].get<std::string>()] = s["acquisition_count"].get<int64_t>();
  }
  EXPECT_EQ(counts["datasets/demo-rig/streams/scans"], 5);
  EXPECT_EQ(counts["datasets/demo-rig/streams/mocap"], 1200);
  EXPECT_EQ(counts["datasets/demo-rig/streams/gnss"], 120);
  const auto ply = dir.path() / "scan1.ply";
  auto exported = with({"cloud", "export", "--dataset", "demo-rig", "--stream", "scans", "--seq",
                        "1", "--format", "ply", "--out", ply.string()});
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  auto cloud = ReadPointCloudFile(ply);
  ASSERT_TRUE(cloud.ok()) << cloud.status();
  auto original = ReadPointCloudFile(rig / "scans" / "scan1.ply");
  ASSERT_TRUE(original.ok());
  EXPECT_EQ(cloud->size(), original->size());
  // A second run finds everything stored and sends nothing new.
  {
    GatewayProcess again(rig / "rig.yaml", log, true);
    ASSERT_EQ(again.Wait(seconds(120)), 0) << ReadFile(log);
  }
  auto after = with({"stream", "list", "--dataset", "demo-rig", "--json"});
  EXPECT_EQ(nlohmann::json::parse(after.out)["streams"][1]["acquisition_count"], 1200);

}

// A record the server refuses for good (here a pose whose quaternion is not
// a rotation, as a buggy driver might have spooled it) is set aside with
// its reason; the rest of the stream still flows.
TEST(DemoRigTest, ARefusedRecordIsKeptAsideAndTheRestDelivered) {
  TempDir dir;
  auto server = ServerProcess::Start(dir.path() / "data", {"--demo"});
  ASSERT_TRUE(server);
  const auto rig = dir.path() / "data" / "demo" / "rig";
  {
    auto spool = drivers::Spool::Open((rig / "spool").string());
    ASSERT_TRUE(spool.ok()) << spool.status();
    v1::Acquisition bad;
    bad.set_stream("mocap");
    bad.set_sequence_number(1);
    bad.mutable_pose()->mutable_pose()->set_qw(2);
    ASSERT_TRUE((*spool)->Append("mocap", 1, bad.SerializeAsString()).ok());
  }
  const auto log = dir.path() / "gateway.log";
  {
    GatewayProcess gateway(rig / "rig.yaml", log, true);
    ASSERT_EQ(gateway.Wait(seconds(120)), 0) << ReadFile(log);
  }
  const auto kept = rig / "spool" / "rejected" / "mocap-1.acquisition.pb";
  ASSERT_TRUE(std::filesystem::exists(kept)) << ReadFile(log);
  v1::Acquisition set_aside;
  ASSERT_TRUE(set_aside.ParseFromString(ReadFile(kept)));
  EXPECT_EQ(set_aside.pose().pose().qw(), 2);
  EXPECT_NE(ReadFile(rig / "spool" / "rejected" / "mocap-1.reason.txt").find("quaternion norm"),
            std::string::npos);
  const auto r = RunCli({"stream", "list", "--dataset", "demo-rig", "--json", "--server",
                         server->address(), "--token", ReadCuratorToken(dir.path() / "data")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json listed = nlohmann::json::parse(r.out);
  EXPECT_EQ(listed["streams"][1]["name"], "datasets/demo-rig/streams/mocap");
  EXPECT_EQ(listed["streams"][1]["acquisition_count"], 1199);  // 2..1200
}

}  // namespace
}  // namespace gtbench::testing

namespace gtbench::testing {
namespace {

// A field gateway over mutual TLS: with the rig's client certificate the
// session is stored; without it the server refuses the handshake and the
// gateway keeps its spool and retries, storing nothing.
TEST(GatewayTlsTest, PushesOverMutualTlsAndNotWithoutTheClientCertificate) {
  TempDir dir;
  const auto certs = dir.path() / "certs";
  const std::string script = std::string(GTBENCH_SOURCE_DIR) + "/deploy/make-certs.sh";
  ASSERT_EQ(std::system(("bash " + script + " " + certs.string() + " > /dev/null").c_str()), 0);
  auto server = ServerProcess::Start(
      dir.path() / "data", {"--demo", "--tls-cert", (certs / "server.crt").string(), "--tls-key",
                            (certs / "server.key").string(), "--tls-client-ca",
                            (certs / "ca.crt").string()});
  ASSERT_TRUE(server);
  const auto rig = dir.path() / "data" / "demo" / "rig";
  auto write_config = [&](const std::string& name, bool client_certificate) {
    std::ofstream out(rig / name);
    out << "server: " << server->address() << "\n"
        << "tls:\n  ca: " << (certs / "ca.crt").string() << "\n";
    if (client_certificate) {
      out << "  cert: " << (certs / "client.crt").string() << "\n"
          << "  key: " << (certs / "client.key").string() << "\n";
    }
    out << "token_file: gateway.token\ndataset: datasets/demo-rig\ngateway: demo-rig\n"
        << "spool: spool-" << name << "\n"
        << "push: { backoff_initial_ms: 50, backoff_max_ms: 200 }\n"
        << "devices:\n  - { name: mocap, protocol: trajectory, stream: mocap, "
           "source: { path: mocap.tum } }\n";
  };
  write_config("no-cert.yaml", false);
  write_config("mtls.yaml", true);
  const auto log = dir.path() / "gateway.log";
  {
    GatewayProcess refused(rig / "no-cert.yaml", log, true);
    EXPECT_EQ(refused.Wait(seconds(3)), -1) << "it must keep retrying: " << ReadFile(log);
  }
  const auto curator_env = std::map<std::string, std::string>{
      {"GTBENCH_TOKEN", ReadCuratorToken(dir.path() / "data")}};
  auto count = [&] {
    auto r = RunCli({"stream", "list", "--dataset", "demo-rig", "--json", "--server",
                     server->address(), "--tls-ca", (certs / "ca.crt").string(), "--tls-cert",
                     (certs / "client.crt").string(), "--tls-key", (certs / "client.key").string()},
                    curator_env);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json listed = nlohmann::json::parse(r.out);
    for (const auto& s : listed["streams"]) {
      if (s["name"] == "datasets/demo-rig/streams/mocap") return s["acquisition_count"].get<int64_t>();
    }
    return int64_t{-1};
  };
  EXPECT_EQ(count(), 0);
  GatewayProcess accepted(rig / "mtls.yaml", log, true);
  ASSERT_EQ(accepted.Wait(seconds(60)), 0) << ReadFile(log);
  EXPECT_EQ(count(), 1200);
}

}  // namespace
}  // namespace gtbench::testing

namespace gtbench::testing {
namespace {

// A live device on TCP (a GNSS receiver's NMEA port): the receiver drops the
// connection after 30 fixes and serves the next 30 on a new one; the
// gateway reconnects and numbers on, and the server holds 60 fixes 1..60.
TEST(GatewayLiveTest, ATcpDeviceThatDropsIsReconnectedAndNumberedOn) {
  TempDir dir;
  auto server = ServerProcess::Start(dir.path() / "data", {"--demo"});
  ASSERT_TRUE(server);
  const int listener = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(listener, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  ASSERT_EQ(::listen(listener, 4), 0);
  socklen_t length = sizeof address;
  ::getsockname(listener, reinterpret_cast<sockaddr*>(&address), &length);
  const int port = ntohs(address.sin_port);
  std::thread receiver([listener] {
    for (int connection = 0; connection < 2; ++connection) {
      const int client = ::accept(listener, nullptr, nullptr);
      if (client < 0) return;
      for (int i = 30 * connection; i < 30 * (connection + 1); ++i) {
        drivers::GgaFix fix;
        fix.talker = "GP";
        fix.utc_time_s = 36000 + i;
        fix.latitude_rad = 0.8268 + 1e-8 * i;
        fix.longitude_rad = 0.1491;
        fix.fix_quality = 4;
        fix.satellites = 12;
        fix.hdop = 0.8;
        fix.altitude_m = 433;
        const std::string sentence = drivers::SimulateGga(fix);
        (void)!::send(client, sentence.data(), sentence.size(), MSG_NOSIGNAL);
        std::this_thread::sleep_for(milliseconds(5));
      }
      // The last fix of a connection is held for its GST until the next
      // sentence or the end: the gateway emits it when the link drops.
      ::close(client);
    }
  });
  const auto rig = dir.path() / "data" / "demo" / "rig";
  std::ofstream(rig / "live.yaml")
      << "server: " << server->address() << "\n"
      << "token_file: gateway.token\ndataset: datasets/demo-rig\ngateway: demo-rig\n"
      << "spool: spool-live\npush: { backoff_initial_ms: 50, backoff_max_ms: 200 }\n"
      << "devices:\n  - { name: rtk, protocol: nmea, stream: gnss, source: { tcp: 127.0.0.1:"
      << port << " }, params: { date: 2024-05-01 } }\n";
  const auto log = dir.path() / "gateway.log";
  GatewayProcess gateway(rig / "live.yaml", log, false);
  auto channel = grpc::CreateChannel(server->address(), grpc::InsecureChannelCredentials());
  auto stub = v1::IngestionService::NewStub(channel);
  const std::string curator = ReadCuratorToken(dir.path() / "data");
  std::vector<v1::Acquisition> stored;
  for (int i = 0; i < 200 && stored.size() < 60; ++i) {
    std::this_thread::sleep_for(milliseconds(50));
    grpc::Status status;
    stored = ListAllAcquisitions(*stub, curator, "datasets/demo-rig/streams/gnss", &status);
  }
  gateway.Kill();
  receiver.join();
  ::close(listener);
  ASSERT_EQ(stored.size(), 60u) << ReadFile(log);
  for (size_t i = 0; i < stored.size(); ++i) {
    EXPECT_EQ(stored[i].sequence_number(), i + 1);
    EXPECT_EQ(stored[i].device_time_ns(),
              int64_t{1714521600 + 36000 + static_cast<int64_t>(i)} * 1'000'000'000);
  }
  EXPECT_NE(ReadFile(log).find("reconnecting"), std::string::npos) << ReadFile(log);
}

}  // namespace
}  // namespace gtbench::testing
