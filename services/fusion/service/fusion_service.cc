#include "services/fusion/service/fusion_service.h"

#include "common/operations/operations_service.h"
#include "common/server/grpc_status.h"
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "common/strings/text_safety.h"

namespace gtbench::fusion {

OperationHandler MakeFusionHandler(FusionJobDeps deps) {
  return TypedOperationHandler<v1::FusionRequest>(
      [deps = std::move(deps)](const v1::FusionRequest& request, const Operation&,
                               const FusionProgress& progress) {
        return RunFusion(request, deps, progress);
      });
}

grpc::Status FusionServiceImpl::StartFusion(grpc::ServerContext* context,
                                            const v1::StartFusionRequest* request,
                                            v1::Operation* response) {
  GTB_GRPC_ASSIGN_OR_RETURN(Authenticated caller, auth_.Curator(context));
  return StartOperation(operations_, runner_, kFusionOperationKind, caller, request->request(),
                        request->request_id(),
                        [&] { return CheckFusionRequest(request->request(), deps_); }, response);
}

}  // namespace gtbench::fusion
