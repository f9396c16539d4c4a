#include "common/operations/operations_service.h"

#include <chrono>
#include <thread>

#include <google/protobuf/any.pb.h>

#include "common/server/deterministic_bytes.h"

#include "common/server/grpc_status.h"
#include "common/server/pagination.h"
#include "common/server/resource_name.h"
#include "common/strings/str_cat.h"
#include "common/strings/text_safety.h"

namespace gtbench {
namespace {

constexpr std::string_view kPrefix = "operations/";  // of the names we make
constexpr int64_t kDefaultWaitMs = 10'000;
constexpr int64_t kMaxWaitMs = 60'000;

absl::Status NotFound(std::string_view name) {
  return absl::NotFoundError(StrCat(QuoteForMessage(name), " does not exist"));
}

}  // namespace

grpc::Status StartOperation(OperationStore& store, OperationRunner& runner, std::string_view kind,
                            const Authenticated& caller, const google::protobuf::Message& request,
                            std::string_view request_id,
                            const std::function<absl::Status()>& check, v1::Operation* response) {
  GTB_GRPC_RETURN_IF_ERROR(CheckText(request_id, "request_id", {128, true, false}));
  google::protobuf::Any any;
  any.PackFrom(request);
  const std::string bytes = DeterministicBytes(any);
  GTB_GRPC_ASSIGN_OR_RETURN(std::optional<Operation> repeat,
                            store.FindRepeat(kind, caller.principal.name, bytes, request_id));
  if (repeat) {
    *response = OperationToProto(*repeat);
    return grpc::Status::OK;
  }
  GTB_GRPC_RETURN_IF_ERROR(check());
  GTB_GRPC_ASSIGN_OR_RETURN(Operation op,
                            store.Create(kind, caller.principal.name, bytes, request_id));
  runner.Notify();
  *response = OperationToProto(op);
  return grpc::Status::OK;
}

absl::StatusOr<int64_t> ParseOperationName(std::string_view name, std::string_view field) {
  return ParseNumericResourceName(name, "operations/{id}", field);
}

v1::Operation OperationToProto(const Operation& op) {
  v1::Operation out;
  out.set_name(StrCat(kPrefix, op.id));
  out.set_kind(op.kind);
  out.set_state(static_cast<v1::OperationState>(kOperationStates.ToProto(op.state)));
  out.set_done(IsDone(op.state));
  out.set_progress(op.progress);
  out.set_stage(op.stage);
  out.mutable_request()->ParseFromString(op.request);
  if (op.state == OperationState::kSucceeded) {
    out.mutable_response()->ParseFromString(op.response);
  } else if (op.state == OperationState::kFailed || op.state == OperationState::kCancelled) {
    out.mutable_error()->set_code(op.error_code);
    out.mutable_error()->set_message(op.error_message);
  }
  out.set_creator(op.creator);
  out.set_attempts(op.attempts);
  out.set_cancel_requested(op.cancel_requested);
  out.set_create_time_ns(op.create_time_ns);
  out.set_update_time_ns(op.update_time_ns);
  out.set_end_time_ns(op.end_time_ns);
  return out;
}

absl::StatusOr<Operation> OperationsServiceImpl::Visible(const grpc::ServerContext* context,
                                                         std::string_view name) {
  GTB_ASSIGN_OR_RETURN(Authenticated caller, auth_.Caller(context));
  GTB_ASSIGN_OR_RETURN(int64_t id, ParseOperationName(name, "name"));
  auto op = store_.Get(id);
  if (absl::IsNotFound(op.status())) return NotFound(name);
  GTB_RETURN_IF_ERROR(op.status());
  if (caller.principal.role != Role::kCurator && op->creator != caller.principal.name) {
    return NotFound(name);
  }
  return op;
}

grpc::Status OperationsServiceImpl::GetOperation(grpc::ServerContext* context,
                                                 const v1::GetOperationRequest* request,
                                                 v1::Operation* response) {
  GTB_GRPC_ASSIGN_OR_RETURN(Operation op, Visible(context, request->name()));
  *response = OperationToProto(op);
  return grpc::Status::OK;
}

grpc::Status OperationsServiceImpl::ListOperations(grpc::ServerContext* context,
                                                   const v1::ListOperationsRequest* request,
                                                   v1::ListOperationsResponse* response) {
  GTB_GRPC_ASSIGN_OR_RETURN(Authenticated caller, auth_.Caller(context));
  GTB_GRPC_ASSIGN_OR_RETURN(int limit, PageSize(request->page_size()));
  GTB_GRPC_ASSIGN_OR_RETURN(int64_t before, ReadIntPageToken("operations", request->page_token()));
  if (request->kind().size() > 128) {
    return ToGrpcStatus(absl::InvalidArgumentError("kind: longer than 128 bytes"));
  }
  const std::string creator =
      caller.principal.role == Role::kCurator ? std::string() : caller.principal.name;
  GTB_GRPC_ASSIGN_OR_RETURN(std::vector<Operation> ops,
                            store_.List(creator, request->kind(), before, limit + 1));
  const bool more = static_cast<int>(ops.size()) > limit;
  if (more) ops.resize(limit);
  for (const Operation& op : ops) *response->add_operations() = OperationToProto(op);
  if (more) response->set_next_page_token(MakePageToken("operations", StrCat(ops.back().id)));
  return grpc::Status::OK;
}

grpc::Status OperationsServiceImpl::CancelOperation(grpc::ServerContext* context,
                                                    const v1::CancelOperationRequest* request,
                                                    v1::Operation* response) {
  GTB_GRPC_ASSIGN_OR_RETURN(Operation op, Visible(context, request->name()));
  GTB_GRPC_ASSIGN_OR_RETURN(Operation after, store_.RequestCancel(op.id));
  *response = OperationToProto(after);
  return grpc::Status::OK;
}

grpc::Status OperationsServiceImpl::WaitOperation(grpc::ServerContext* context,
                                                  const v1::WaitOperationRequest* request,
                                                  v1::Operation* response) {
  if (request->timeout_ms() < 0) {
    return ToGrpcStatus(absl::InvalidArgumentError("timeout_ms: must not be negative"));
  }
  const int64_t wait_ms = request->timeout_ms() == 0 ? kDefaultWaitMs
                                                     : std::min(request->timeout_ms(), kMaxWaitMs);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(wait_ms);
  GTB_GRPC_ASSIGN_OR_RETURN(Operation op, Visible(context, request->name()));
  // Polling the row keeps replicas out of it: whichever runs the operation,
  // its row says when it is done.
  while (!IsDone(op.state) && std::chrono::steady_clock::now() < deadline &&
         !context->IsCancelled()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    GTB_GRPC_ASSIGN_OR_RETURN(op, store_.Get(op.id));
  }
  *response = OperationToProto(op);
  return grpc::Status::OK;
}

}  // namespace gtbench
