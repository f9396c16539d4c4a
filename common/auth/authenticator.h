// Authentication done once per call, before any handler runs: a gRPC server
// interceptor reads `authorization: Bearer <token>`, resolves it through the
// AuthStore and files the outcome under the call's context until the call
// ends. Handlers then only ask what they need (Anyone, Caller, Curator); none
// reads metadata or the token table itself.
#pragma once

#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <unordered_map>

#include <grpcpp/server_builder.h>
#include <grpcpp/server_context.h>
#include <grpcpp/support/server_interceptor.h>

#include "absl/status/statusor.h"
#include "common/auth/auth_store.h"

namespace gtbench {

class Authenticator {
 public:
  using Clock = std::function<int64_t()>;
  // Preconditions: `store` outlives this; this outlives the server.
  explicit Authenticator(AuthStore& store, Clock now_ns = nullptr);

  // Installs the interceptor on a server being built (replacing any other
  // interceptor creators the builder had).
  void InstallOn(grpc::ServerBuilder& builder);

  // The caller of a call in progress, nullopt when it carried no token.
  // UNAUTHENTICATED for a malformed, unknown, expired or revoked token (a
  // bad token is refused even where anonymous calls are fine: the caller
  // meant to be someone). INTERNAL when the interceptor did not run, so a
  // server built without it fails closed.
  absl::StatusOr<std::optional<Authenticated>> Anyone(const grpc::ServerContextBase* context) const;
  // A caller with a token; UNAUTHENTICATED when anonymous.
  absl::StatusOr<Authenticated> Caller(const grpc::ServerContextBase* context) const;
  // A curator; PERMISSION_DENIED for a submitter.
  absl::StatusOr<Authenticated> Curator(const grpc::ServerContextBase* context) const;

 private:
  class Interceptor;
  class Factory;

  absl::StatusOr<std::optional<Authenticated>> Resolve(
      const std::multimap<grpc::string_ref, grpc::string_ref>& metadata);
  void Record(const grpc::ServerContextBase* context,
              absl::StatusOr<std::optional<Authenticated>> outcome);
  void Forget(const grpc::ServerContextBase* context);

  AuthStore& store_;
  Clock now_ns_;
  mutable std::mutex mu_;
  std::unordered_map<const grpc::ServerContextBase*,
                     absl::StatusOr<std::optional<Authenticated>>>
      calls_;
};

}  // namespace gtbench
