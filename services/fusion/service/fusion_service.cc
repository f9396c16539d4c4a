#include "services/fusion/service/fusion_service.h"

#include <google/protobuf/any.pb.h>
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include "common/operations/operations_service.h"
#include "common/server/grpc_status.h"
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "common/strings/text_safety.h"

namespace gtbench::fusion {

OperationHandler MakeFusionHandler(FusionJobDeps deps) {
  return [deps = std::move(deps)](const Operation& op,
                                  OperationContext& context) -> absl::StatusOr<std::string> {
    google::protobuf::Any any;
    v1::FusionRequest request;
    if (!any.ParseFromString(op.request) || !any.UnpackTo(&request)) {
      return absl::InternalError("the stored request is not a gtbench.v1.FusionRequest");
    }
    GTB_ASSIGN_OR_RETURN(
        v1::FusionResult result,
        RunFusion(request, deps, [&](double progress, std::string_view stage) {
          return context.Report(progress, stage);
        }));
    google::protobuf::Any response;
    response.PackFrom(result);
    return response.SerializeAsString();
  };
}

grpc::Status FusionServiceImpl::StartFusion(grpc::ServerContext* context,
                                            const v1::StartFusionRequest* request,
                                            v1::Operation* response) {
  GTB_GRPC_ASSIGN_OR_RETURN(Authenticated caller, auth_.Curator(context));
  GTB_GRPC_RETURN_IF_ERROR(CheckText(request->request_id(), "request_id", {128, true, false}));
  GTB_GRPC_RETURN_IF_ERROR(CheckFusionRequest(request->request(), deps_));
  google::protobuf::Any any;
  any.PackFrom(request->request());
  // Deterministic bytes, so a repeated request_id with the same request matches.
  std::string bytes;
  {
    google::protobuf::io::StringOutputStream stream(&bytes);
    google::protobuf::io::CodedOutputStream coded(&stream);
    coded.SetSerializationDeterministic(true);
    any.SerializeToCodedStream(&coded);
  }
  GTB_GRPC_ASSIGN_OR_RETURN(Operation op,
                            operations_.Create(kFusionOperationKind, caller.principal.name, bytes,
                                               request->request_id()));
  runner_.Notify();
  *response = OperationToProto(op);
  return grpc::Status::OK;
}

}  // namespace gtbench::fusion
