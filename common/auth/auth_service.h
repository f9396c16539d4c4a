// gRPC adapter of AuthService: who may do what with tokens, converted to and
// from the protos. The policy is small enough to read here whole: curators
// create tokens and see or revoke any; everyone else sees and revokes their
// own.
#pragma once

#include "common/auth/auth_store.h"
#include "common/auth/authenticator.h"
#include "gtbench/v1/auth.grpc.pb.h"

namespace gtbench {

class AuthServiceImpl final : public v1::AuthService::Service {
 public:
  AuthServiceImpl(AuthStore& store, const Authenticator& auth) : store_(store), auth_(auth) {}

  grpc::Status CreateToken(grpc::ServerContext* context, const v1::CreateTokenRequest* request,
                           v1::CreateTokenResponse* response) override;
  grpc::Status ListTokens(grpc::ServerContext* context, const v1::ListTokensRequest* request,
                          v1::ListTokensResponse* response) override;
  grpc::Status RevokeToken(grpc::ServerContext* context, const v1::RevokeTokenRequest* request,
                           v1::Token* response) override;
  grpc::Status GetCaller(grpc::ServerContext* context, const v1::GetCallerRequest* request,
                         v1::Caller* response) override;

 private:
  AuthStore& store_;
  const Authenticator& auth_;
};

// The one implementation of CreateToken, also behind ScoringService's older
// method of that name.
grpc::Status CreateTokenCall(AuthStore& store, const Authenticator& auth,
                             const grpc::ServerContext* context,
                             const v1::CreateTokenRequest& request,
                             v1::CreateTokenResponse* response);

}  // namespace gtbench
