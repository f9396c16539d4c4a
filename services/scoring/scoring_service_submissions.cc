// The submission RPCs of ScoringServiceImpl (create, get, list, watch, error
// series) and what a caller may see of a submission.
#include "services/scoring/scoring_service.h"

#include <chrono>
#include <map>

#include "common/server/grpc_status.h"
#include "common/server/uploaded_file.h"
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "common/strings/text_safety.h"
#include "common/time/clock.h"
#include "common/trajectory/formats.h"
#include "common/trajectory/stream_parser.h"
#include "services/scoring/coverage.h"
#include "services/scoring/scoring_proto.h"
#include "services/scoring/scoring_service_util.h"

namespace gtbench {
namespace {

using scoring_service_internal::CheckStreamEnded;

bool IsTerminal(SubmissionState state) {
  return state == SubmissionState::kSucceeded || state == SubmissionState::kFailed;
}

v1::SubmissionState StateToProto(SubmissionState state) {
  return static_cast<v1::SubmissionState>(kSubmissionStates.ToProto(state));
}

}  // namespace

grpc::Status ScoringServiceImpl::CreateSubmission(
    grpc::ServerContext* context, grpc::ServerReader<v1::CreateSubmissionRequest>* reader,
    v1::CreateSubmissionResponse* response) {
  GTB_GRPC_ASSIGN_OR_RETURN(Principal caller, Caller(context));
  v1::CreateSubmissionRequest message;
  if (!reader->Read(&message) || !message.has_header()) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "header: the first message must carry it");
  }
  const auto header = message.header();
  GTB_GRPC_ASSIGN_OR_RETURN(std::string benchmark_id,
                            ParseBenchmarkName(header.benchmark(), "header.benchmark"));
  GTB_GRPC_ASSIGN_OR_RETURN(Benchmark benchmark, store_.GetBenchmark(benchmark_id));
  const v1::Submission& meta = header.submission();
  Submission submission;
  submission.benchmark_id = benchmark_id;
  submission.submitter_id = caller.id;
  submission.method_name = meta.method_name();
  submission.description = meta.description();
  submission.paper_url = meta.paper_url();
  submission.code_url = meta.code_url();
  submission.metadata = {meta.metadata().begin(), meta.metadata().end()};
  submission.baseline = meta.baseline();
  submission.idempotency_key = header.idempotency_key();
  GTB_GRPC_RETURN_IF_ERROR(ValidateSubmissionText(submission, "header.submission"));
  if (!submission.idempotency_key.empty()) {
    if (auto status = ValidateIdempotencyKey(submission.idempotency_key); !status.ok()) {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          StrCat("header.idempotency_key: ", status.message()));
    }
  }
  GTB_GRPC_RETURN_IF_ERROR(MaySubmit(caller, benchmark, submission, header.benchmark()));
  // A retry of a call whose reply was lost: answer as the first call did,
  // without reading (or storing) the bytes again.
  GTB_GRPC_ASSIGN_OR_RETURN(
      auto earlier, store_.FindSubmissionByIdempotencyKey(caller.id, submission.idempotency_key));
  if (earlier) return ReplySubmission(*earlier, -1, caller, response);

  const Quotas quotas = QuotasFor(caller, benchmark, options_.quotas);
  // Quota first, from the header alone: an over-quota upload costs no read.
  GTB_GRPC_RETURN_IF_ERROR(
      store_.CheckAdmission(submission, quotas.submissions, quotas.failed, NowNs()).status());
  GTB_GRPC_ASSIGN_OR_RETURN(CallerSlots::Slot slot, TakeSlot(upload_slots_, caller, "uploads"));

  // Each file is hashed and parsed as its parts arrive: memory per upload is
  // the poses, never the text.
  struct File {
    std::string sequence_id;
    UploadedFile upload;
    std::unique_ptr<TrajectoryStreamParser> parser;
  };
  std::vector<File> files;
  int64_t declared_total = 0;
  while (reader->Read(&message)) {
    if (!message.has_trajectory()) {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "trajectory: expected after the header");
    }
    const auto& part = message.trajectory();
    if (files.empty() || files.back().sequence_id != part.sequence_id()) {
      for (const File& f : files) {
        if (f.sequence_id == part.sequence_id()) {
          return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                              StrCat("trajectory.sequence_id: ", QuoteForMessage(part.sequence_id()),
                                     " given twice"));
        }
      }
      if (auto status = ValidateSequenceId(part.sequence_id()); !status.ok()) {
        return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                            StrCat("trajectory.sequence_id: ", status.message()));
      }
      const std::string field = StrCat("trajectory[", part.sequence_id(), "]");
      GTB_GRPC_ASSIGN_OR_RETURN(
          UploadedFile upload,
          UploadedFile::Declare(part.size_bytes(), part.sha256(),
                                options_.max_upload_bytes - declared_total, field));
      declared_total += upload.declared_size();
      GTB_GRPC_ASSIGN_OR_RETURN(TrajectoryFormat format, FormatFromProto(part.format()));
      GTB_GRPC_RETURN_IF_ERROR(CheckText(part.file_name(), StrCat(field, ".file_name"),
                                         {.max_bytes = 255, .allow_empty = true}));
      auto parser = std::make_unique<TrajectoryStreamParser>(
          format, part.file_name().empty() ? part.sequence_id() : part.file_name(),
          ReadOptions{}, static_cast<uint64_t>(upload.declared_size()));
      files.push_back(File{part.sequence_id(), std::move(upload), std::move(parser)});
    }
    GTB_GRPC_RETURN_IF_ERROR(files.back().upload.Consume(part.data()));
    GTB_GRPC_RETURN_IF_ERROR(files.back().parser->Feed(part.data()));
  }
  GTB_GRPC_RETURN_IF_ERROR(CheckStreamEnded(context));
  if (files.empty()) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "trajectory: at least one is needed");
  }
  for (File& file : files) GTB_GRPC_RETURN_IF_ERROR(file.upload.Finish());

  // Everything that can be checked now is, so a refused submission stores
  // nothing and costs no quota: the format, the sequence, and the coverage
  // of the ground truth under every metric's association.
  std::vector<std::pair<std::string, Trajectory>> trajectories;
  for (File& file : files) {
    auto sequence = store_.GetSequence(benchmark_id, file.sequence_id);
    if (absl::IsNotFound(sequence.status())) {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          StrCat("trajectory.sequence_id: ", QuoteForMessage(file.sequence_id),
                                 " is not a sequence of ", header.benchmark(), "; it has ",
                                 SequenceIdList(benchmark_id)));
    }
    GTB_GRPC_RETURN_IF_ERROR(sequence.status());
    GTB_GRPC_ASSIGN_OR_RETURN(Trajectory t, file.parser->Finish());
    GTB_GRPC_ASSIGN_OR_RETURN(Trajectory gt, store_.LoadTrajectory(sequence->gt_sha256));
    for (const MetricDefinition& metric : benchmark.metrics) {
      const Coverage coverage = MeasureCoverage(gt, t, metric.spec.association);
      GTB_GRPC_RETURN_IF_ERROR(CheckCoverage(coverage, benchmark, *sequence,
                                             StrCat("trajectory[", file.sequence_id, "]")));
    }
    trajectories.emplace_back(file.sequence_id, std::move(t));
  }

  GTB_GRPC_ASSIGN_OR_RETURN(
      CreatedSubmission created,
      store_.CreateSubmission(submission, trajectories, quotas.submissions, quotas.failed, NowNs()));
  workers_.Wake();
  feed_.Notify();
  return ReplySubmission(created.id, created.remaining_quota, caller, response);
}

grpc::Status ScoringServiceImpl::ReplySubmission(int64_t id, int remaining_quota,
                                                 const Principal& caller,
                                                 v1::CreateSubmissionResponse* response) {
  GTB_GRPC_ASSIGN_OR_RETURN(Submission stored, store_.GetSubmission(id));
  GTB_GRPC_RETURN_IF_ERROR(
      FillSubmission(stored, caller, v1::SUBMISSION_VIEW_BASIC, response->mutable_submission()));
  response->set_remaining_quota(remaining_quota);
  return grpc::Status::OK;
}

std::string ScoringServiceImpl::SequenceIdList(const std::string& benchmark_id) {
  auto sequences = store_.ListSequences(benchmark_id, "", 21);
  if (!sequences.ok() || sequences->empty()) return "no sequences";
  std::string out;
  for (size_t i = 0; i < sequences->size() && i < 20; ++i) {
    StrAppend(&out, i == 0 ? "" : ", ", (*sequences)[i].id);
  }
  if (sequences->size() > 20) out += ", ...";
  return out;
}

absl::StatusOr<CallerSlots::Slot> ScoringServiceImpl::TakeSlot(CallerSlots& slots,
                                                               const Principal& caller,
                                                               std::string_view what) {
  auto slot = slots.TryAcquire(caller.id);
  if (!slot) {
    return absl::ResourceExhaustedError(StrCat(caller.name, " has ", slots.per_caller(), " ", what,
                                               " in flight already; wait for one to end"));
  }
  return std::move(*slot);
}

// What a caller may see: statistics always; the alignment and the per-pose
// errors only on public sequences for the submitter, everywhere for curators.
absl::Status ScoringServiceImpl::FillSubmission(const Submission& s,
                                                const std::optional<Principal>& caller,
                                                v1::SubmissionView view, v1::Submission* out) {
  out->set_name(SubmissionName(s.id));
  out->set_benchmark(BenchmarkName(s.benchmark_id));
  out->set_method_name(s.method_name);
  out->set_description(s.description);
  out->set_paper_url(s.paper_url);
  out->set_code_url(s.code_url);
  for (const auto& [key, value] : s.metadata) (*out->mutable_metadata())[key] = value;
  out->set_baseline(s.baseline);
  for (const auto& t : s.trajectories) out->add_sequences(SequenceName(s.benchmark_id, t.sequence_id));
  out->set_state(StateToProto(s.state));
  switch (FailureReasonView(caller, s)) {
    case ReasonView::kFull: out->set_failure_reason(s.failure_reason); break;
    case ReasonView::kOwner: {
      GTB_ASSIGN_OR_RETURN(std::string reason, ReasonForSubmitter(s));
      out->set_failure_reason(reason);
      break;
    }
    case ReasonView::kNone: break;
  }
  out->set_submitter(s.submitter_name);
  out->set_create_time_ns(s.create_time_ns);
  out->set_update_time_ns(s.update_time_ns);
  if (s.state != SubmissionState::kSucceeded) return absl::OkStatus();
  std::map<std::string, bool> detail;  // per sequence: MaySeeScoreDetail
  for (const Score& score : s.scores) {
    if (!detail.count(score.sequence_id)) {
      GTB_ASSIGN_OR_RETURN(Sequence sequence, store_.GetSequence(s.benchmark_id, score.sequence_id));
      detail[score.sequence_id] = MaySeeScoreDetail(caller, s, sequence);
    }
    auto* p = out->add_scores();
    p->set_sequence(SequenceName(s.benchmark_id, score.sequence_id));
    p->set_metric(score.metric);
    p->set_ground_truth_version(score.gt_version);
    p->set_matched_poses(score.matched_poses);
    p->set_error_count(score.error_count);
    p->set_value(score.value);
    p->set_rmse(score.stats.rmse);
    p->set_mean(score.stats.mean);
    p->set_median(score.stats.median);
    p->set_std(score.stats.std);
    p->set_min(score.stats.min);
    p->set_max(score.stats.max);
    p->set_sse(score.stats.sse);
    p->set_kitti_translation_percent(score.kitti_translation_percent);
    p->set_kitti_rotation_deg_per_100m(score.kitti_rotation_deg_per_100m);
    // A property of this submission's score, not of the GT: shown wherever
    // the value is (the covariances themselves never leave the server).
    if (score.interval) {
      p->set_value_low(score.interval->low);
      p->set_value_high(score.interval->high);
    }
    if (view != v1::SUBMISSION_VIEW_FULL || !detail[score.sequence_id]) continue;
    if (score.alignment) Sim3ToProto(*score.alignment, p->mutable_alignment());
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> ScoringServiceImpl::ReasonForSubmitter(const Submission& s) {
  // Scoring failures read "sequence <id>, metric <m>: ..." (ScoreSubmission).
  constexpr std::string_view kPrefix = "sequence ";
  std::string_view reason = s.failure_reason;
  if (reason.rfind(kPrefix, 0) != 0) return std::string(reason);
  const size_t end = reason.find(',', kPrefix.size());
  const std::string sequence_id(reason.substr(kPrefix.size(), end - kPrefix.size()));
  auto sequence = store_.GetSequence(s.benchmark_id, sequence_id);
  if (!sequence.ok() || sequence->hidden) return RedactForHidden(reason);
  return std::string(reason);
}

// Errors per chunk: 8 B + 8 B each, ~1 MiB a chunk.
constexpr size_t kErrorsPerChunk = 65536;

grpc::Status ScoringServiceImpl::GetErrorSeries(grpc::ServerContext* context,
                                                const v1::GetErrorSeriesRequest* request,
                                                grpc::ServerWriter<v1::ErrorSeriesChunk>* writer) {
  GTB_GRPC_ASSIGN_OR_RETURN(Principal caller, Caller(context));
  GTB_GRPC_ASSIGN_OR_RETURN(int64_t id, ParseSubmissionName(request->submission(), "submission"));
  GTB_GRPC_ASSIGN_OR_RETURN(auto ids, ParseSequenceName(request->sequence(), "sequence"));
  GTB_GRPC_ASSIGN_OR_RETURN(Submission submission, store_.GetSubmission(id));
  GTB_GRPC_RETURN_IF_ERROR(MayReadErrorSeries(caller, submission));
  if (ids.first != submission.benchmark_id) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "sequence: not a sequence of the submission's benchmark");
  }
  GTB_GRPC_ASSIGN_OR_RETURN(Sequence sequence, store_.GetSequence(ids.first, ids.second));
  GTB_GRPC_RETURN_IF_ERROR(MayReadErrorSeriesOn(caller, submission, sequence, request->sequence()));
  const Score* score = nullptr;
  for (const Score& s : submission.scores) {
    if (s.sequence_id == ids.second && s.metric == request->metric()) score = &s;
  }
  if (score == nullptr || score->series_sha256.empty()) {
    return grpc::Status(grpc::StatusCode::NOT_FOUND,
                        StrCat("no error series for metric ", QuoteForMessage(request->metric()),
                               " on ", request->sequence()));
  }
  GTB_GRPC_ASSIGN_OR_RETURN(ErrorSeries series, store_.LoadSeries(score->series_sha256));
  const size_t n = series.errors.size();
  for (size_t begin = 0; begin < n || begin == 0; begin += kErrorsPerChunk) {
    if (context->IsCancelled()) break;
    const size_t end = std::min(n, begin + kErrorsPerChunk);
    v1::ErrorSeriesChunk chunk;
    chunk.mutable_errors()->Add(series.errors.begin() + begin, series.errors.begin() + end);
    if (series.stamps_ns.size() == n) {
      chunk.mutable_stamps_ns()->Add(series.stamps_ns.begin() + begin,
                                     series.stamps_ns.begin() + end);
    }
    if (!writer->Write(chunk) || end == n) break;
  }
  return grpc::Status::OK;
}

grpc::Status ScoringServiceImpl::GetSubmission(grpc::ServerContext* context,
                                               const v1::GetSubmissionRequest* request,
                                               v1::Submission* response) {
  GTB_GRPC_ASSIGN_OR_RETURN(Principal caller, Caller(context));
  GTB_GRPC_ASSIGN_OR_RETURN(int64_t id, ParseSubmissionName(request->name(), "name"));
  GTB_GRPC_ASSIGN_OR_RETURN(Submission submission, store_.GetSubmission(id));
  GTB_GRPC_RETURN_IF_ERROR(FillSubmission(submission, caller, request->view(), response));
  return grpc::Status::OK;
}

grpc::Status ScoringServiceImpl::ListSubmissions(grpc::ServerContext* context,
                                                 const v1::ListSubmissionsRequest* request,
                                                 v1::ListSubmissionsResponse* response) {
  GTB_GRPC_ASSIGN_OR_RETURN(Principal caller, Caller(context));
  GTB_GRPC_ASSIGN_OR_RETURN(std::string benchmark_id,
                            ParseBenchmarkName(request->benchmark(), "benchmark"));
  GTB_GRPC_RETURN_IF_ERROR(store_.GetBenchmark(benchmark_id).status());
  GTB_GRPC_ASSIGN_OR_RETURN(int page_size, PageSize(request->page_size()));
  GTB_GRPC_ASSIGN_OR_RETURN(int64_t after, ReadIntPageToken("m", request->page_token()));
  GTB_GRPC_ASSIGN_OR_RETURN(auto submissions,
                            store_.ListSubmissions(benchmark_id, std::nullopt, after, page_size + 1));
  bool more = static_cast<int>(submissions.size()) > page_size;
  if (more) submissions.resize(page_size);
  // A page ends early rather than grow past what a default client accepts.
  constexpr size_t kMaxReplyBytes = 3 << 20;
  int64_t last_id = 0;
  for (const auto& s : submissions) {
    if (response->ByteSizeLong() > kMaxReplyBytes) {
      more = true;
      break;
    }
    GTB_GRPC_RETURN_IF_ERROR(
        FillSubmission(s, caller, v1::SUBMISSION_VIEW_BASIC, response->add_submissions()));
    last_id = s.id;
  }
  if (more) response->set_next_page_token(MakePageToken("m", StrCat(last_id)));
  return grpc::Status::OK;
}

grpc::Status ScoringServiceImpl::WatchSubmission(grpc::ServerContext* context,
                                                 const v1::GetSubmissionRequest* request,
                                                 grpc::ServerWriter<v1::Submission>* writer) {
  GTB_GRPC_ASSIGN_OR_RETURN(Principal caller, Caller(context));
  GTB_GRPC_ASSIGN_OR_RETURN(int64_t id, ParseSubmissionName(request->name(), "name"));
  GTB_GRPC_ASSIGN_OR_RETURN(CallerSlots::Slot slot, TakeSlot(watch_slots_, caller, "watches"));
  std::optional<SubmissionState> sent;  // the state last written
  uint64_t seen = feed_.Current();
  while (!context->IsCancelled()) {
    GTB_GRPC_ASSIGN_OR_RETURN(Submission submission, store_.GetSubmission(id));
    if (sent != submission.state) {
      v1::Submission message;
      GTB_GRPC_RETURN_IF_ERROR(FillSubmission(submission, caller, request->view(), &message));
      if (!writer->Write(message)) return grpc::Status::OK;
      sent = submission.state;
    }
    if (IsTerminal(submission.state)) return grpc::Status::OK;
    if (shutting_down_) {
      return grpc::Status(grpc::StatusCode::UNAVAILABLE, "server is shutting down; watch again");
    }
    seen = feed_.WaitForChange(seen, std::chrono::milliseconds(500));
  }
  return grpc::Status(grpc::StatusCode::CANCELLED, "watch cancelled");
}

}  // namespace gtbench
