// gtbench-bench: parse + associate + align + APE + RPE at 10^4..10^6 poses
// (parsing also at 10^7, to show its rate stays flat). The figures go into the
// README's performance table.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "common/trajectory/associate.h"
#include "common/trajectory/formats.h"
#include "services/scoring/evaluate.h"

namespace gtbench {

namespace {

// A 100 Hz helix and a noisy, rigidly moved copy with stamps shifted 1 ms.
struct Pair {
  Trajectory ref, est;
  std::string ref_text, est_text;
};

// Pose i of the reference helix.
void AppendHelixPose(size_t i, Trajectory* t) {
  const double s = static_cast<double>(i) * 1e-3;
  t->stamps_ns.push_back(static_cast<int64_t>(i) * 10'000'000);
  t->positions.emplace_back(10 * std::cos(s), 10 * std::sin(s), 0.01 * static_cast<double>(i) * 1e-2);
  t->rotations.push_back(Eigen::AngleAxisd(s, Eigen::Vector3d::UnitZ()).toRotationMatrix());
}

const Pair& MakePair(size_t n) {
  static std::map<size_t, Pair> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  Pair p;
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0, 0.01);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  p.ref.Reserve(n, true);
  p.est.Reserve(n, true);
  for (size_t i = 0; i < n; ++i) {
    AppendHelixPose(i, &p.ref);
    p.est.stamps_ns.push_back(p.ref.stamps_ns.back() + 1'000'000);
    p.est.positions.push_back(R * p.ref.positions.back() +
                              Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    p.est.rotations.push_back(R * p.ref.rotations.back());
  }
  p.ref_text = *FormatTrajectory(p.ref, TrajectoryFormat::kTum);
  p.est_text = *FormatTrajectory(p.est, TrajectoryFormat::kTum);
  return cache.emplace(n, std::move(p)).first->second;
}

// The reference's TUM text alone (the same bytes as MakePair(n).ref_text),
// formatted 10^5 poses at a time so that 10^7 poses need ~1 GB, not ~4.
const std::string& RefText(size_t n) {
  static std::map<size_t, std::string> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  std::string text;
  constexpr size_t kBlock = 100'000;
  for (size_t begin = 0; begin < n; begin += kBlock) {
    Trajectory block;
    for (size_t i = begin; i < std::min(n, begin + kBlock); ++i) AppendHelixPose(i, &block);
    text += *FormatTrajectory(block, TrajectoryFormat::kTum);
  }
  return cache.emplace(n, std::move(text)).first->second;
}

void BM_ParseTum(benchmark::State& state) {
  const std::string& text = RefText(static_cast<size_t>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(ParseTrajectory(text, TrajectoryFormat::kTum, "ref"));
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(text.size()));
}

// Stamp matching as Evaluate does it (index lists, no trajectory copies).
void BM_MatchPoses(benchmark::State& state) {
  const Pair& p = MakePair(static_cast<size_t>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(MatchPoses(p.ref, p.est, {}));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_ApeSe3(benchmark::State& state) {
  const Pair& p = MakePair(static_cast<size_t>(state.range(0)));
  MetricSpec spec;
  spec.alignment.mode = AlignmentMode::kSe3;
  for (auto _ : state) benchmark::DoNotOptimize(Evaluate(p.ref, p.est, spec));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_Rpe1m(benchmark::State& state) {
  const Pair& p = MakePair(static_cast<size_t>(state.range(0)));
  MetricSpec spec;
  spec.metric = MetricKind::kRpe;
  spec.rpe.delta = 1;
  spec.rpe.delta_unit = DeltaUnit::kMeters;
  for (auto _ : state) benchmark::DoNotOptimize(Evaluate(p.ref, p.est, spec));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

// What one submission costs the server per sequence: parse the uploaded
// estimate (the GT is already parsed and stored), then associate + SE(3)
// align + APE, and associate + RPE (1 frame).
void BM_FullPipeline(benchmark::State& state) {
  const Pair& p = MakePair(static_cast<size_t>(state.range(0)));
  MetricSpec ape;
  ape.alignment.mode = AlignmentMode::kSe3;
  MetricSpec rpe;
  rpe.metric = MetricKind::kRpe;
  for (auto _ : state) {
    auto est = ParseTrajectory(p.est_text, TrajectoryFormat::kTum, "est");
    benchmark::DoNotOptimize(Evaluate(p.ref, *est, ape));
    benchmark::DoNotOptimize(Evaluate(p.ref, *est, rpe));
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

// A recorded file's lines (TUM fr2/desk ground truth: 4 decimals, ~68 B a
// line) tiled to n poses, verbatim but for the whole seconds of each stamp,
// which grow by the recording's length per tile: what a 10^6-pose upload of
// real data costs, rather than of 17-digit doubles.
void BM_ParseTumRecorded(benchmark::State& state) {
  static std::map<size_t, std::string> cache;
  const size_t n = static_cast<size_t>(state.range(0));
  if (!cache.count(n)) {
    std::ifstream in(GTBENCH_SHARED_DATA_DIR "/trajectories/tum_rgbd/fr2_desk_groundtruth.txt");
    std::vector<std::pair<int64_t, std::string>> lines;  // whole seconds, the rest
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '#') continue;
      const size_t dot = line.find('.');
      lines.emplace_back(std::stoll(line.substr(0, dot)), line.substr(dot));
    }
    if (lines.empty()) {
      state.SkipWithError("../shared/data is absent: no recorded file to tile");
      return;
    }
    const int64_t period = lines.back().first - lines.front().first + 1;
    std::string text;
    for (size_t i = 0; i < n; ++i) {
      const auto& [seconds, rest] = lines[i % lines.size()];
      text += std::to_string(seconds + static_cast<int64_t>(i / lines.size()) * period);
      text += rest;
      text += '\n';
    }
    cache[n] = std::move(text);
  }
  const std::string& text = cache[n];
  for (auto _ : state) {
    benchmark::DoNotOptimize(ParseTrajectory(text, TrajectoryFormat::kTum, "recorded",
                                             {.allow_repeated_stamps = true}));
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(text.size()));
}

#define GTB_SIZES ->Arg(10'000)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond)
BENCHMARK(BM_ParseTum) GTB_SIZES->Arg(10'000'000);
BENCHMARK(BM_ParseTumRecorded)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MatchPoses) GTB_SIZES;
BENCHMARK(BM_ApeSe3) GTB_SIZES;
BENCHMARK(BM_Rpe1m) GTB_SIZES;
BENCHMARK(BM_FullPipeline) GTB_SIZES;

}  // namespace
}  // namespace gtbench

BENCHMARK_MAIN();
