// gRPC adapter of fusion: StartFusion checks the request against the
// streams and sequences that exist, then queues an operation of kind
// "fusion" that the operation runner hands to RunFusion.
#pragma once

#include "common/auth/authenticator.h"
#include "common/operations/operation_runner.h"
#include "gtbench/v1/fusion.grpc.pb.h"
#include "services/fusion/service/fusion_job.h"

namespace gtbench::fusion {

inline constexpr std::string_view kFusionOperationKind = "fusion";

// The handler the runner calls for "fusion" operations.
OperationHandler MakeFusionHandler(FusionJobDeps deps);

class FusionServiceImpl final : public v1::FusionService::Service {
 public:
  FusionServiceImpl(FusionJobDeps deps, OperationStore& operations, OperationRunner& runner,
                    const Authenticator& auth)
      : deps_(std::move(deps)), operations_(operations), runner_(runner), auth_(auth) {}

  grpc::Status StartFusion(grpc::ServerContext*, const v1::StartFusionRequest*,
                           v1::Operation*) override;

 private:
  FusionJobDeps deps_;
  OperationStore& operations_;
  OperationRunner& runner_;
  const Authenticator& auth_;
};

}  // namespace gtbench::fusion
