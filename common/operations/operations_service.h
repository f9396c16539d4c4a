// gRPC adapter of the operation store: get, list, cancel and wait. The
// creator and curators see an operation; to anyone else it does not exist
// (the same NOT_FOUND as an absent one).
#pragma once

#include <functional>

#include <google/protobuf/any.pb.h>
#include <google/protobuf/message.h>

#include "common/auth/authenticator.h"
#include "common/operations/operation_runner.h"
#include "common/operations/operation_store.h"
#include "common/strings/str_cat.h"
#include "gtbench/v1/operations.grpc.pb.h"

namespace gtbench {

v1::Operation OperationToProto(const Operation& op);
// "operations/{id}"; `field` names the request field in errors.
absl::StatusOr<int64_t> ParseOperationName(std::string_view name, std::string_view field);

// What every Start call does: a repeated `request_id` (same caller, same
// request) answers with the first operation at once, even when the request
// would no longer pass `check` (its outputs exist now); otherwise `check`
// runs and, when it passes, the request (packed in an Any, serialized
// deterministically so equal requests compare equal) is queued and the
// runner woken.
grpc::Status StartOperation(OperationStore& store, OperationRunner& runner, std::string_view kind,
                            const Authenticated& caller, const google::protobuf::Message& request,
                            std::string_view request_id,
                            const std::function<absl::Status()>& check, v1::Operation* response);

// A runner handler for operations whose request is a `Request`: the stored
// Any unpacked, `run(request, op, progress)` called with progress going to
// the operation's reports, its result packed as the response.
template <typename Request, typename Run>
OperationHandler TypedOperationHandler(Run run) {
  return [run = std::move(run)](const Operation& op,
                                OperationContext& context) -> absl::StatusOr<std::string> {
    google::protobuf::Any any;
    Request request;
    if (!any.ParseFromString(op.request) || !any.UnpackTo(&request)) {
      return absl::InternalError(StrCat("the stored request is not a ",
                                        Request::descriptor()->full_name()));
    }
    auto progress = [&](double done, std::string_view stage) {
      return context.Report(done, stage);
    };
    auto result = run(request, op, progress);
    if (!result.ok()) return result.status();
    google::protobuf::Any response;
    response.PackFrom(*result);
    return response.SerializeAsString();
  };
}

class OperationsServiceImpl final : public v1::OperationsService::Service {
 public:
  OperationsServiceImpl(OperationStore& store, const Authenticator& auth)
      : store_(store), auth_(auth) {}

  grpc::Status GetOperation(grpc::ServerContext*, const v1::GetOperationRequest*,
                            v1::Operation*) override;
  grpc::Status ListOperations(grpc::ServerContext*, const v1::ListOperationsRequest*,
                              v1::ListOperationsResponse*) override;
  grpc::Status CancelOperation(grpc::ServerContext*, const v1::CancelOperationRequest*,
                               v1::Operation*) override;
  grpc::Status WaitOperation(grpc::ServerContext*, const v1::WaitOperationRequest*,
                             v1::Operation*) override;

 private:
  absl::StatusOr<Operation> Visible(const grpc::ServerContext* context, std::string_view name);

  OperationStore& store_;
  const Authenticator& auth_;
};

}  // namespace gtbench
