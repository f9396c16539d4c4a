// Submissions scored per second by a WorkerPool with 1, 2 and 4 threads, on
// SQLite and on PostgreSQL (GTBENCH_TEST_PG_URL; run under
// scripts/with-postgres.sh, GTBENCH_PG_DURABLE=1 for a durable server). Each
// iteration queues a batch of submissions (200-pose TUM estimates, APE) and
// times the pool until every one is scored.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include <benchmark/benchmark.h>

#include "common/storage/sql/pool.h"
#include "services/scoring/change_feed.h"
#include "common/auth/auth_store.h"
#include "services/scoring/scoring_store.h"
#include "services/scoring/worker_pool.h"

namespace gtbench {
namespace {

constexpr int kBatch = 40;

Trajectory Loop(size_t n, double drift) {
  Trajectory t;
  for (size_t i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) * 0.01;
    t.stamps_ns.push_back(static_cast<int64_t>(i) * 50'000'000);
    t.positions.emplace_back(3 * std::cos(s) + drift * s, 3 * std::sin(s), 0.1 * s);
    t.rotations.push_back(Eigen::AngleAxisd(s, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  }
  return t;
}

void BM_ScoredPerSecond(benchmark::State& state) {
  const bool postgres = state.range(0) == 1;
  const int workers = static_cast<int>(state.range(1));
  static int counter = 0;
  const std::string unique = "gtbtp_" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const auto dir = std::filesystem::temp_directory_path() / unique;
  std::filesystem::create_directories(dir);
  ScoringStoreOptions options;
  options.blob_dir = dir / "blobs";
  options.pool_size = workers + 2;
  std::string admin_url;
  if (postgres) {
    const char* server = std::getenv("GTBENCH_TEST_PG_URL");
    if (server == nullptr || server[0] == '\0') {
      state.SkipWithError("GTBENCH_TEST_PG_URL is not set (run under scripts/with-postgres.sh)");
      return;
    }
    admin_url = server;
    auto admin = sql::OpenConnection(admin_url);
    if (!admin.ok() || !(*admin)->ExecuteScript("CREATE SCHEMA " + unique).ok()) {
      state.SkipWithError("cannot create a schema");
      return;
    }
    options.database_url = admin_url + (admin_url.find('?') == std::string::npos ? "?" : "&") +
                           "options=-csearch_path%3D" + unique;
    options.exclusive = false;
  } else {
    options.database_url = "sqlite:" + (dir / "gtbench.sqlite").string();
  }
  {
    auto store = ScoringStore::Open(options);
    if (!store.ok()) {
      state.SkipWithError(std::string(store.status().message()).c_str());
      return;
    }
    auto auth = AuthStore::Open((*store)->pool());
    if (!auth.ok()) {
      state.SkipWithError(std::string(auth.status().message()).c_str());
      return;
    }
    auto issued = (*auth)->IssueToken({.owner = "bench"}, 1);
    auto submitter = issued.ok() ? absl::StatusOr<Principal>(issued->token.owner)
                                 : absl::StatusOr<Principal>(issued.status());
    Benchmark b;
    b.id = "b";
    b.display_name = "B";
    MetricDefinition m;
    m.name = "ape";
    b.metrics = {m};
    b.primary_metric = "ape";
    Sequence s;
    s.benchmark_id = "b";
    s.id = "s";
    if (!submitter.ok() || !(*store)->CreateBenchmark(b).ok() ||
        !(*store)->CreateSequence(s, Loop(200, 0)).ok()) {
      state.SkipWithError("seeding the store failed");
      return;
    }
    int serial = 0;
    for (auto _ : state) {
      state.PauseTiming();
      for (int i = 0; i < kBatch; ++i) {
        Submission sub;
        sub.benchmark_id = "b";
        sub.submitter_id = submitter->id;
        sub.method_name = "m";
        // Distinct estimates: distinct blobs, as real submissions have.
        (void)(*store)->CreateSubmission(sub, {{"s", Loop(200, 0.001 * ++serial)}}, 0, 0, 1);
      }
      ChangeFeed feed;
      WorkerOptions worker_options;
      worker_options.poll_interval = std::chrono::milliseconds(5);
      WorkerPool pool(**store, feed, worker_options);
      state.ResumeTiming();
      pool.Start(workers);
      while (true) {
        auto left = (*store)->ListSubmissions("b", SubmissionState::kQueued, 0, 1);
        auto running = (*store)->ListSubmissions("b", SubmissionState::kRunning, 0, 1);
        if (left.ok() && running.ok() && left->empty() && running->empty()) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      pool.Stop();
    }
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
  state.SetLabel(postgres ? "postgres" : "sqlite");
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
  if (!admin_url.empty()) {
    auto admin = sql::OpenConnection(admin_url);
    if (admin.ok()) (*admin)->ExecuteScript("DROP SCHEMA " + unique + " CASCADE").IgnoreError();
  }
}

BENCHMARK(BM_ScoredPerSecond)
    ->ArgNames({"postgres", "workers"})
    ->ArgsProduct({{0, 1}, {1, 2, 4}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

}  // namespace
}  // namespace gtbench

BENCHMARK_MAIN();
