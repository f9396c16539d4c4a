// gRPC adapter of the operation store: get, list, cancel and wait. The
// creator and curators see an operation; to anyone else it does not exist
// (the same NOT_FOUND as an absent one).
#pragma once

#include "common/auth/authenticator.h"
#include "common/operations/operation_store.h"
#include "gtbench/v1/operations.grpc.pb.h"

namespace gtbench {

v1::Operation OperationToProto(const Operation& op);
// "operations/{id}"; `field` names the request field in errors.
absl::StatusOr<int64_t> ParseOperationName(std::string_view name, std::string_view field);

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
