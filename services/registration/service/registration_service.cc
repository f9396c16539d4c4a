#include "services/registration/service/registration_service.h"

#include <absl/cleanup/cleanup.h>

#include "common/operations/operations_service.h"
#include "common/server/grpc_status.h"
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"

namespace gtbench::registration {

OperationHandler MakeRegistrationHandler(RegistrationJobDeps deps) {
  return TypedOperationHandler<v1::SequenceRegistrationRequest>(
      [deps = std::move(deps)](const v1::SequenceRegistrationRequest& request,
                               const Operation& op, const RegistrationProgress& progress) {
        return RunSequenceRegistration(request, op.id, deps, progress);
      });
}

grpc::Status RegistrationServiceImpl::RegisterPair(grpc::ServerContext* context,
                                                   const v1::RegisterPairRequest* request,
                                                   v1::PairRegistration* response) {
  GTB_GRPC_ASSIGN_OR_RETURN(Authenticated caller, auth_.Caller(context));
  const ReadAccess access{caller.principal.role == Role::kCurator};
  // A pair holds this thread for its whole run: a slot, released on every return.
  const int running = pairs_running_.fetch_add(1);
  const absl::Cleanup release = [this] { pairs_running_.fetch_sub(1); };
  if (running >= kMaxConcurrentPairs) {
    return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                        StrCat(kMaxConcurrentPairs, " pairs are being registered; try again"));
  }
  auto result = registration::RegisterPair(*request, deps_, access);
  GTB_GRPC_RETURN_IF_ERROR(result.status());
  *response = std::move(*result);
  return grpc::Status::OK;
}

grpc::Status RegistrationServiceImpl::StartSequenceRegistration(
    grpc::ServerContext* context, const v1::StartSequenceRegistrationRequest* request,
    v1::Operation* response) {
  GTB_GRPC_ASSIGN_OR_RETURN(Authenticated caller, auth_.Curator(context));
  return StartOperation(operations_, runner_, kRegistrationOperationKind, caller,
                        request->request(), request->request_id(),
                        [&] { return CheckSequenceRequest(request->request(), deps_); }, response);
}

}  // namespace gtbench::registration
