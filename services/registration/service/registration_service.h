// gRPC adapter of registration: RegisterPair answers at once;
// StartSequenceRegistration checks the request against the streams that
// exist, then queues an operation of kind "registration" that the
// operation runner hands to RunSequenceRegistration.
#pragma once

#include <atomic>

#include "common/auth/authenticator.h"
#include "common/operations/operation_runner.h"
#include "gtbench/v1/registration.grpc.pb.h"
#include "services/registration/service/registration_job.h"

namespace gtbench::registration {

inline constexpr std::string_view kRegistrationOperationKind = "registration";

// The handler the runner calls for "registration" operations.
OperationHandler MakeRegistrationHandler(RegistrationJobDeps deps);

class RegistrationServiceImpl final : public v1::RegistrationService::Service {
 public:
  RegistrationServiceImpl(RegistrationJobDeps deps, OperationStore& operations,
                          OperationRunner& runner, const Authenticator& auth)
      : deps_(std::move(deps)), operations_(operations), runner_(runner), auth_(auth) {}

  grpc::Status RegisterPair(grpc::ServerContext*, const v1::RegisterPairRequest*,
                            v1::PairRegistration*) override;
  grpc::Status StartSequenceRegistration(grpc::ServerContext*,
                                         const v1::StartSequenceRegistrationRequest*,
                                         v1::Operation*) override;

 private:
  RegistrationJobDeps deps_;
  OperationStore& operations_;
  OperationRunner& runner_;
  const Authenticator& auth_;
  // Pairs registering right now: a pair holds a server thread and CPU for
  // its whole run, so past kMaxConcurrentPairs callers are told to retry
  // (RESOURCE_EXHAUSTED) rather than queue behind each other.
  static constexpr int kMaxConcurrentPairs = 4;
  std::atomic<int> pairs_running_{0};
};

}  // namespace gtbench::registration
