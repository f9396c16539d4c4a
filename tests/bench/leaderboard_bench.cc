// Leaderboard latency through the real gRPC path: 5000 scored submissions in
// a SQLite store, then 1 and 20 concurrent readers calling GetLeaderboard on
// loopback. Prints p50/p99 per reader count.
//   build/bin/gtbench-leaderboard-bench [submissions] [calls_per_reader]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "services/scoring/scoring_service.h"
#include "services/scoring/worker_pool.h"

namespace gtbench {
namespace {

Trajectory Line(size_t n) {
  Trajectory t;
  for (size_t i = 0; i < n; ++i) {
    t.stamps_ns.push_back(static_cast<int64_t>(i) * 100'000'000);
    t.positions.emplace_back(static_cast<double>(i), 0, 0);
    t.rotations.push_back(Eigen::Matrix3d::Identity());
  }
  return t;
}

int Run(int submissions, int calls) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("gtbench-lb-bench-" + std::to_string(std::random_device{}()));
  auto store = ScoringStore::Open(dir);
  if (!store.ok()) return 1;
  auto auth_store = AuthStore::Open((*store)->pool());
  if (!auth_store.ok()) return 1;
  auto issued = (*auth_store)->IssueToken({.owner = "curator", .role = Role::kCurator}, 1);
  if (!issued.ok()) return 1;
  const Principal* curator = &issued->token.owner;
  Benchmark b;
  b.id = "b";
  b.display_name = "b";
  MetricDefinition m;
  m.name = "ape";
  b.metrics = {m};
  b.primary_metric = "ape";
  (void)(*store)->CreateBenchmark(b);
  for (const char* id : {"s1", "s2"}) {
    Sequence s;
    s.benchmark_id = "b";
    s.id = id;
    (void)(*store)->CreateSequence(s, Line(10));
  }
  std::mt19937 rng(1);
  for (int i = 0; i < submissions; ++i) {
    Submission sub;
    sub.benchmark_id = "b";
    sub.submitter_id = curator->id;
    sub.method_name = "method-" + std::to_string(i);
    auto created = (*store)->CreateSubmission(sub, {{"s1", Line(10)}, {"s2", Line(10)}}, 0, 0, i);
    auto job = (*store)->ClaimNextQueued(i);
    if (!created.ok() || !job.ok() || !job->has_value()) return 1;
    std::vector<Score> scores;
    for (const char* id : {"s1", "s2"}) {
      Score s;
      s.sequence_id = id;
      s.metric = "ape";
      s.gt_version = 1;
      s.value = std::uniform_real_distribution<double>(0, 1)(rng);
      scores.push_back(s);
    }
    if (!(*store)->FinishSubmission(**job, scores, i).ok()) return 1;
  }
  ChangeFeed feed;
  WorkerPool pool(**store, feed);
  Authenticator authenticator(**auth_store);
  ScoringServiceImpl service(**store, pool, feed, **auth_store, authenticator, {});
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&service);
  authenticator.InstallOn(builder);
  auto server = builder.BuildAndStart();
  auto channel = grpc::CreateChannel("127.0.0.1:" + std::to_string(port),
                                     grpc::InsecureChannelCredentials());
  std::printf("%d scored submissions, GetLeaderboard (page of 50) over loopback\n", submissions);
  for (int readers : {1, 20}) {
    std::vector<std::vector<double>> latencies(readers);
    std::vector<std::thread> threads;
    for (int r = 0; r < readers; ++r) {
      threads.emplace_back([&, r] {
        auto stub = v1::ScoringService::NewStub(channel);
        for (int c = 0; c < calls; ++c) {
          grpc::ClientContext context;
          v1::GetLeaderboardRequest request;
          request.set_benchmark("benchmarks/b");
          v1::Leaderboard board;
          const auto t0 = std::chrono::steady_clock::now();
          const grpc::Status status = stub->GetLeaderboard(&context, request, &board);
          const auto t1 = std::chrono::steady_clock::now();
          if (!status.ok() || board.total_rows() != submissions) std::abort();
          latencies[r].push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        }
      });
    }
    for (auto& t : threads) t.join();
    std::vector<double> all;
    for (auto& l : latencies) all.insert(all.end(), l.begin(), l.end());
    std::sort(all.begin(), all.end());
    std::printf("  %2d reader(s): p50 %.2f ms, p99 %.2f ms (%zu calls)\n", readers,
                all[all.size() / 2], all[all.size() * 99 / 100], all.size());
  }
  server->Shutdown();
  (void)(*store)->Close();
  std::filesystem::remove_all(dir);
  return 0;
}

}  // namespace
}  // namespace gtbench

int main(int argc, char** argv) {
  const int submissions = argc > 1 ? std::atoi(argv[1]) : 5000;
  const int calls = argc > 2 ? std::atoi(argv[2]) : 200;
  return gtbench::Run(submissions, calls);
}
