// gRPC adapter of the scoring service: converts messages to domain values,
// asks the authenticated caller's role, calls the store and the scorer, maps
// errors.
#pragma once

#include <map>
#include <memory>
#include <mutex>

#include <atomic>
#include <cstdint>

#include "common/auth/auth_store.h"
#include "common/auth/authenticator.h"
#include "gtbench/v1/scoring.grpc.pb.h"
#include "services/scoring/caller_slots.h"
#include "services/scoring/change_feed.h"
#include "services/scoring/leaderboard.h"
#include "services/scoring/policy.h"
#include "services/scoring/scoring_store.h"
#include "services/scoring/worker_pool.h"

namespace gtbench {

struct ScoringServiceOptions {
  QuotaDefaults quotas;                   // when a benchmark sets none
  int64_t max_upload_bytes = int64_t{1} << 30;  // per upload stream, all files
  int max_uploads_per_caller = 2;         // concurrent upload streams
  int max_watches_per_caller = 8;         // concurrent WatchSubmission streams
};

// A ranking with what it was computed from.
struct RankedBoard {
  uint64_t generation = 0;  // ChangeFeed generation it reflects
  Benchmark benchmark;
  std::vector<Sequence> sequences;
  Leaderboard board;
};

class ScoringServiceImpl final : public v1::ScoringService::Service {
 public:
  // Calls are authenticated by `auth`'s interceptor, which the server must
  // install; `auth_store` serves the older CreateToken.
  ScoringServiceImpl(ScoringStore& store, WorkerPool& workers, ChangeFeed& feed,
                     AuthStore& auth_store, const Authenticator& auth,
                     ScoringServiceOptions options)
      : store_(store), workers_(workers), feed_(feed), auth_store_(auth_store), auth_(auth),
        options_(options),
        upload_slots_(options.max_uploads_per_caller),
        watch_slots_(options.max_watches_per_caller) {}

  // Ends open watch streams promptly at shutdown.
  void BeginShutdown() { shutting_down_ = true; feed_.Notify(); }

  grpc::Status CreateBenchmark(grpc::ServerContext*, const v1::CreateBenchmarkRequest*,
                               v1::Benchmark*) override;
  grpc::Status GetBenchmark(grpc::ServerContext*, const v1::GetBenchmarkRequest*,
                            v1::Benchmark*) override;
  grpc::Status ListBenchmarks(grpc::ServerContext*, const v1::ListBenchmarksRequest*,
                              v1::ListBenchmarksResponse*) override;
  grpc::Status UpdateBenchmark(grpc::ServerContext*, const v1::UpdateBenchmarkRequest*,
                               v1::Benchmark*) override;
  grpc::Status CreateSequence(grpc::ServerContext*,
                              grpc::ServerReader<v1::CreateSequenceRequest>*,
                              v1::Sequence*) override;
  grpc::Status ListSequences(grpc::ServerContext*, const v1::ListSequencesRequest*,
                             v1::ListSequencesResponse*) override;
  grpc::Status ReplaceGroundTruth(grpc::ServerContext*,
                                  grpc::ServerReader<v1::ReplaceGroundTruthRequest>*,
                                  v1::Sequence*) override;
  grpc::Status GetGroundTruth(grpc::ServerContext*, const v1::GetGroundTruthRequest*,
                              grpc::ServerWriter<v1::TrajectoryChunk>*) override;
  grpc::Status CreateSubmission(grpc::ServerContext*,
                                grpc::ServerReader<v1::CreateSubmissionRequest>*,
                                v1::CreateSubmissionResponse*) override;
  grpc::Status GetSubmission(grpc::ServerContext*, const v1::GetSubmissionRequest*,
                             v1::Submission*) override;
  grpc::Status ListSubmissions(grpc::ServerContext*, const v1::ListSubmissionsRequest*,
                               v1::ListSubmissionsResponse*) override;
  grpc::Status WatchSubmission(grpc::ServerContext*, const v1::GetSubmissionRequest*,
                               grpc::ServerWriter<v1::Submission>*) override;
  grpc::Status GetErrorSeries(grpc::ServerContext*, const v1::GetErrorSeriesRequest*,
                              grpc::ServerWriter<v1::ErrorSeriesChunk>*) override;
  grpc::Status GetLeaderboard(grpc::ServerContext*, const v1::GetLeaderboardRequest*,
                              v1::Leaderboard*) override;
  grpc::Status CreateToken(grpc::ServerContext*, const v1::CreateTokenRequest*,
                           v1::CreateTokenResponse*) override;

 private:
  // The identity the interceptor established for the call.
  absl::StatusOr<std::optional<Principal>> AnyCaller(const grpc::ServerContext* context) const;
  absl::StatusOr<Principal> Caller(const grpc::ServerContext* context) const;
  absl::StatusOr<Principal> Curator(const grpc::ServerContext* context) const;
  absl::Status FillSubmission(const Submission& submission, const std::optional<Principal>& caller,
                              v1::SubmissionView view, v1::Submission* out);

  grpc::Status ReplySubmission(int64_t id, int remaining_quota, const Principal& caller,
                               v1::CreateSubmissionResponse* response);
  std::string SequenceIdList(const std::string& benchmark_id);
  absl::StatusOr<std::string> ReasonForSubmitter(const Submission& submission);
  absl::StatusOr<CallerSlots::Slot> TakeSlot(CallerSlots& slots, const Principal& caller,
                                              std::string_view what);
  // The ranking served for a benchmark: recomputed when anything changed,
  // except while a re-score after a GT replacement is under way, when the
  // previous complete ranking keeps being served.
  absl::StatusOr<std::shared_ptr<const RankedBoard>> CurrentBoard(const std::string& benchmark_id);

  ScoringStore& store_;
  WorkerPool& workers_;
  ChangeFeed& feed_;
  AuthStore& auth_store_;
  const Authenticator& auth_;
  ScoringServiceOptions options_;
  CallerSlots upload_slots_;
  CallerSlots watch_slots_;
  std::mutex boards_mu_;
  std::map<std::string, std::shared_ptr<const RankedBoard>> boards_;
  std::atomic<bool> shutting_down_{false};
};

}  // namespace gtbench
