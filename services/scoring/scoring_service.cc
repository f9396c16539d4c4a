// The benchmark, sequence, leaderboard and token RPCs of ScoringServiceImpl,
// and the caller's identity as the interceptor found it (the submission RPCs are in
// scoring_service_submissions.cc).
#include "services/scoring/scoring_service.h"

#include <algorithm>

#include "common/strings/str_cat.h"
#include "common/strings/text_safety.h"
#include "common/auth/auth_service.h"
#include "common/server/grpc_status.h"
#include "common/status/status_macros.h"
#include "common/time/clock.h"
#include "common/trajectory/formats.h"
#include "services/scoring/leaderboard.h"
#include "services/scoring/scoring_proto.h"
#include "services/scoring/scoring_service_util.h"

namespace gtbench {
namespace {

using scoring_service_internal::ReadTrajectoryUpload;

// Ground truth is parsed strictly unless the upload asks to keep repeated
// stamps (the official TUM fr2/desk file has one).
template <typename Header>
absl::StatusOr<std::unique_ptr<TrajectoryStreamParser>> OpenGroundTruthParser(const Header& header) {
  GTB_RETURN_IF_ERROR(CheckText(header.file_name(), "header.file_name",
                                {.max_bytes = 255, .allow_empty = true}));
  GTB_ASSIGN_OR_RETURN(TrajectoryFormat format, FormatFromProto(header.format()));
  ReadOptions options;
  options.allow_repeated_stamps = header.allow_repeated_stamps();
  return std::make_unique<TrajectoryStreamParser>(
      format, header.file_name().empty() ? "ground truth" : header.file_name(), options,
      static_cast<uint64_t>(header.size_bytes()));
}

// Poses per TrajectoryChunk: 12 doubles + a stamp = 104 B, so ~1 MiB a chunk.
constexpr size_t kPosesPerChunk = 10000;

void AddChunks(const Trajectory& t, grpc::ServerWriter<v1::TrajectoryChunk>* writer,
               grpc::ServerContext* context) {
  for (size_t begin = 0; begin < t.size() && !context->IsCancelled(); begin += kPosesPerChunk) {
    const size_t end = std::min(t.size(), begin + kPosesPerChunk);
    v1::TrajectoryChunk chunk;
    for (size_t i = begin; i < end; ++i) {
      if (t.has_stamps()) chunk.add_stamps_ns(t.stamps_ns[i]);
      for (int k = 0; k < 3; ++k) chunk.add_positions(t.positions[i](k));
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) chunk.add_rotations(t.rotations[i](r, c));
      }
    }
    if (!writer->Write(chunk)) return;
  }
}

}  // namespace

// A rig's gateway token pushes acquisitions and nothing else: one left in
// a field box must not submit, rank or read as a person would.
static absl::Status RefuseGateway(const Principal& principal) {
  if (principal.role != Role::kGateway) return absl::OkStatus();
  return absl::PermissionDeniedError("a gateway token may only push acquisitions");
}

absl::StatusOr<std::optional<Principal>> ScoringServiceImpl::AnyCaller(
    const grpc::ServerContext* context) const {
  GTB_ASSIGN_OR_RETURN(std::optional<Authenticated> caller, auth_.Anyone(context));
  if (!caller) return std::optional<Principal>();
  GTB_RETURN_IF_ERROR(RefuseGateway(caller->principal));
  return std::optional<Principal>(std::move(caller->principal));
}

absl::StatusOr<Principal> ScoringServiceImpl::Caller(const grpc::ServerContext* context) const {
  GTB_ASSIGN_OR_RETURN(Authenticated caller, auth_.Caller(context));
  GTB_RETURN_IF_ERROR(RefuseGateway(caller.principal));
  return std::move(caller.principal);
}

absl::StatusOr<Principal> ScoringServiceImpl::Curator(const grpc::ServerContext* context) const {
  GTB_ASSIGN_OR_RETURN(Authenticated caller, auth_.Curator(context));
  return std::move(caller.principal);
}

grpc::Status ScoringServiceImpl::CreateBenchmark(grpc::ServerContext* context,
                                                 const v1::CreateBenchmarkRequest* request,
                                                 v1::Benchmark* response) {
  GTB_GRPC_RETURN_IF_ERROR(Curator(context).status());
  GTB_GRPC_ASSIGN_OR_RETURN(Benchmark benchmark,
                            BenchmarkFromProto(request->benchmark_id(), request->benchmark()));
  benchmark.create_time_ns = NowNs();
  GTB_GRPC_RETURN_IF_ERROR(store_.CreateBenchmark(benchmark));
  *response = BenchmarkToProto(benchmark);
  return grpc::Status::OK;
}

grpc::Status ScoringServiceImpl::GetBenchmark(grpc::ServerContext* context,
                                              const v1::GetBenchmarkRequest* request,
                                              v1::Benchmark* response) {
  GTB_GRPC_RETURN_IF_ERROR(AnyCaller(context).status());
  GTB_GRPC_ASSIGN_OR_RETURN(std::string id, ParseBenchmarkName(request->name(), "name"));
  GTB_GRPC_ASSIGN_OR_RETURN(Benchmark benchmark, store_.GetBenchmark(id));
  *response = BenchmarkToProto(benchmark);
  return grpc::Status::OK;
}

grpc::Status ScoringServiceImpl::ListBenchmarks(grpc::ServerContext* context,
                                                const v1::ListBenchmarksRequest* request,
                                                v1::ListBenchmarksResponse* response) {
  GTB_GRPC_RETURN_IF_ERROR(AnyCaller(context).status());
  GTB_GRPC_ASSIGN_OR_RETURN(int page_size, PageSize(request->page_size()));
  GTB_GRPC_ASSIGN_OR_RETURN(std::string after, ReadPageToken("b", request->page_token()));
  GTB_GRPC_ASSIGN_OR_RETURN(auto benchmarks, store_.ListBenchmarks(after, page_size + 1));
  const bool more = static_cast<int>(benchmarks.size()) > page_size;
  if (more) benchmarks.resize(page_size);
  for (const auto& b : benchmarks) *response->add_benchmarks() = BenchmarkToProto(b);
  if (more) response->set_next_page_token(MakePageToken("b", benchmarks.back().id));
  return grpc::Status::OK;
}

grpc::Status ScoringServiceImpl::UpdateBenchmark(grpc::ServerContext* context,
                                                 const v1::UpdateBenchmarkRequest* request,
                                                 v1::Benchmark* response) {
  GTB_GRPC_RETURN_IF_ERROR(Curator(context).status());
  GTB_GRPC_ASSIGN_OR_RETURN(std::string id,
                            ParseBenchmarkName(request->benchmark().name(), "benchmark.name"));
  GTB_GRPC_ASSIGN_OR_RETURN(Benchmark benchmark, store_.GetBenchmark(id));
  if (request->update_mask().paths().empty()) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "update_mask: name the fields to set");
  }
  const v1::Benchmark& update = request->benchmark();
  for (const std::string& path : request->update_mask().paths()) {
    if (path == "display_name") {
      benchmark.display_name = update.display_name();
    } else if (path == "description") {
      benchmark.description = update.description();
    } else if (path == "open") {
      benchmark.open = update.open();
    } else if (path == "submission_quota_per_24h") {
      if (update.submission_quota_per_24h() < 0) {
        return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                            "benchmark.submission_quota_per_24h: must not be negative");
      }
      benchmark.quota_per_24h = update.submission_quota_per_24h();
    } else if (path == "min_hidden_pose_share") {
      benchmark.min_hidden_pose_share = update.min_hidden_pose_share();
    } else if (path == "min_hidden_duration_share") {
      benchmark.min_hidden_duration_share = update.min_hidden_duration_share();
    } else if (path == "failed_quota_per_24h") {
      benchmark.failed_quota_per_24h = update.failed_quota_per_24h();
    } else {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          StrCat("update_mask: ", QuoteForMessage(path), " cannot be updated"));
    }
  }
  GTB_GRPC_RETURN_IF_ERROR(ValidateBenchmarkSettings(benchmark, "benchmark"));
  GTB_GRPC_RETURN_IF_ERROR(store_.UpdateBenchmark(benchmark));
  feed_.Notify();  // cached rankings show the benchmark's settings
  *response = BenchmarkToProto(benchmark);
  return grpc::Status::OK;
}

grpc::Status ScoringServiceImpl::CreateSequence(
    grpc::ServerContext* context, grpc::ServerReader<v1::CreateSequenceRequest>* reader,
    v1::Sequence* response) {
  GTB_GRPC_RETURN_IF_ERROR(Curator(context).status());
  GTB_GRPC_ASSIGN_OR_RETURN(
      auto upload,
      ReadTrajectoryUpload(context, reader, options_.max_upload_bytes,
                           OpenGroundTruthParser<v1::CreateSequenceRequest::Header>));
  const auto& header = upload.header;
  GTB_GRPC_ASSIGN_OR_RETURN(std::string benchmark_id,
                            ParseBenchmarkName(header.parent(), "header.parent"));
  if (auto status = ValidateSequenceId(header.sequence_id()); !status.ok()) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        StrCat("header.sequence_id: ", status.message()));
  }
  Sequence sequence;
  sequence.benchmark_id = benchmark_id;
  sequence.id = header.sequence_id();
  sequence.description = header.sequence().description();
  sequence.hidden = header.sequence().hidden();
  sequence.create_time_ns = NowNs();
  GTB_GRPC_RETURN_IF_ERROR(ValidateSequenceText(sequence, "header.sequence"));
  GTB_GRPC_ASSIGN_OR_RETURN(Sequence created,
                            store_.CreateSequence(sequence, upload.trajectory, upload.covariances));
  feed_.Notify();  // a new sequence changes every row's completeness
  *response = SequenceToProto(created);
  return grpc::Status::OK;
}

grpc::Status ScoringServiceImpl::ListSequences(grpc::ServerContext* context,
                                               const v1::ListSequencesRequest* request,
                                               v1::ListSequencesResponse* response) {
  GTB_GRPC_ASSIGN_OR_RETURN(auto caller, AnyCaller(context));
  GTB_GRPC_ASSIGN_OR_RETURN(std::string benchmark_id, ParseBenchmarkName(request->parent(), "parent"));
  GTB_GRPC_RETURN_IF_ERROR(store_.GetBenchmark(benchmark_id).status());
  GTB_GRPC_ASSIGN_OR_RETURN(int page_size, PageSize(request->page_size()));
  GTB_GRPC_ASSIGN_OR_RETURN(std::string after, ReadPageToken("s", request->page_token()));
  GTB_GRPC_ASSIGN_OR_RETURN(auto sequences,
                            store_.ListSequences(benchmark_id, after, page_size + 1));
  const bool more = static_cast<int>(sequences.size()) > page_size;
  if (more) sequences.resize(page_size);
  for (const auto& s : sequences) {
    v1::Sequence* out = response->add_sequences();
    *out = SequenceToProto(s);
    if (!MaySeeGroundTruth(caller, s)) out->clear_ground_truth_sha256();
  }
  if (more) response->set_next_page_token(MakePageToken("s", sequences.back().id));
  return grpc::Status::OK;
}

grpc::Status ScoringServiceImpl::ReplaceGroundTruth(
    grpc::ServerContext* context, grpc::ServerReader<v1::ReplaceGroundTruthRequest>* reader,
    v1::Sequence* response) {
  GTB_GRPC_RETURN_IF_ERROR(Curator(context).status());
  GTB_GRPC_ASSIGN_OR_RETURN(
      auto upload,
      ReadTrajectoryUpload(context, reader, options_.max_upload_bytes,
                           OpenGroundTruthParser<v1::ReplaceGroundTruthRequest::Header>));
  GTB_GRPC_ASSIGN_OR_RETURN(auto ids,
                            ParseSequenceName(upload.header.sequence(), "header.sequence"));
  GTB_GRPC_RETURN_IF_ERROR(store_.GetSequence(ids.first, ids.second).status());
  GTB_GRPC_ASSIGN_OR_RETURN(Sequence sequence,
                            store_.ReplaceGroundTruth(ids.first, ids.second, upload.trajectory,
                                                      upload.covariances, NowNs()));
  workers_.Wake();
  feed_.Notify();
  *response = SequenceToProto(sequence);
  return grpc::Status::OK;
}

grpc::Status ScoringServiceImpl::GetGroundTruth(grpc::ServerContext* context,
                                                const v1::GetGroundTruthRequest* request,
                                                grpc::ServerWriter<v1::TrajectoryChunk>* writer) {
  GTB_GRPC_ASSIGN_OR_RETURN(auto caller, AnyCaller(context));
  GTB_GRPC_ASSIGN_OR_RETURN(auto ids, ParseSequenceName(request->sequence(), "sequence"));
  GTB_GRPC_ASSIGN_OR_RETURN(Sequence sequence, store_.GetSequence(ids.first, ids.second));
  if (!MaySeeGroundTruth(caller, sequence)) {
    return grpc::Status(grpc::StatusCode::PERMISSION_DENIED,
                        StrCat(request->sequence(), " is hidden: its ground truth is for curators only"));
  }
  GTB_GRPC_ASSIGN_OR_RETURN(Trajectory gt, store_.LoadTrajectory(sequence.gt_sha256));
  AddChunks(gt, writer, context);
  return grpc::Status::OK;
}

absl::StatusOr<std::shared_ptr<const RankedBoard>> ScoringServiceImpl::CurrentBoard(
    const std::string& benchmark_id) {
  // One lock for all boards: a recompute is a few ms at 5000 submissions,
  // and readers of a fresh board only copy a pointer.
  std::lock_guard lock(boards_mu_);
  const uint64_t generation = feed_.Current();
  auto it = boards_.find(benchmark_id);
  if (it != boards_.end() && it->second->generation == generation) return it->second;
  GTB_ASSIGN_OR_RETURN(bool rescoring, store_.HasPendingRescore(benchmark_id));
  if (rescoring && it != boards_.end()) {
    // Keep the previous version's ranking until the re-score is complete.
    auto kept = std::make_shared<RankedBoard>(*it->second);
    kept->generation = generation;
    it->second = kept;
    return std::shared_ptr<const RankedBoard>(kept);
  }
  auto fresh = std::make_shared<RankedBoard>();
  fresh->generation = generation;
  GTB_ASSIGN_OR_RETURN(fresh->benchmark, store_.GetBenchmark(benchmark_id));
  GTB_ASSIGN_OR_RETURN(fresh->sequences, store_.ListSequences(benchmark_id, "", 1 << 30));
  GTB_ASSIGN_OR_RETURN(auto scored, store_.ListSubmissions(benchmark_id, SubmissionState::kSucceeded,
                                                           0, 1 << 30));
  fresh->board = RankLeaderboard(fresh->benchmark, fresh->sequences, scored);
  boards_[benchmark_id] = fresh;
  return std::shared_ptr<const RankedBoard>(fresh);
}

grpc::Status ScoringServiceImpl::GetLeaderboard(grpc::ServerContext* context,
                                                const v1::GetLeaderboardRequest* request,
                                                v1::Leaderboard* response) {
  GTB_GRPC_RETURN_IF_ERROR(AnyCaller(context).status());
  GTB_GRPC_ASSIGN_OR_RETURN(std::string benchmark_id,
                            ParseBenchmarkName(request->benchmark(), "benchmark"));
  GTB_GRPC_ASSIGN_OR_RETURN(int page_size, PageSize(request->page_size()));
  GTB_GRPC_ASSIGN_OR_RETURN(int64_t offset, ReadIntPageToken("l", request->page_token()));
  GTB_GRPC_ASSIGN_OR_RETURN(auto ranked, CurrentBoard(benchmark_id));
  const int total = static_cast<int>(ranked->board.rows.size());
  if (offset > total) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "page_token: past the end");
  }
  Leaderboard page;
  page.columns = ranked->board.columns;
  page.rows.assign(ranked->board.rows.begin() + offset,
                   ranked->board.rows.begin() + std::min<int64_t>(total, offset + page_size));
  *response = LeaderboardToProto(ranked->benchmark, ranked->sequences, page);
  response->set_total_rows(total);
  if (offset + page_size < total) {
    response->set_next_page_token(MakePageToken("l", StrCat(offset + page_size)));
  }
  return grpc::Status::OK;
}

grpc::Status ScoringServiceImpl::CreateToken(grpc::ServerContext* context,
                                             const v1::CreateTokenRequest* request,
                                             v1::CreateTokenResponse* response) {
  return CreateTokenCall(auth_store_, auth_, context, *request, response);
}

}  // namespace gtbench
