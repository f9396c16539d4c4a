#include "common/auth/auth_service.h"

#include "common/server/grpc_status.h"
#include "common/server/pagination.h"
#include "common/strings/str_cat.h"
#include "common/time/clock.h"

namespace gtbench {
namespace {

v1::Token TokenToProto(const ApiToken& token) {
  v1::Token p;
  p.set_name(TokenName(token.id));
  p.set_owner(token.owner.name);
  p.set_role(static_cast<v1::Role>(kRoles.ToProto(token.owner.role)));
  p.set_label(token.label);
  p.set_create_time_ns(token.create_time_ns);
  p.set_expire_time_ns(token.expire_time_ns);
  p.set_revoke_time_ns(token.revoke_time_ns);
  return p;
}

// Curators any token; others only their own, and a token of someone else is
// reported as absent so ids cannot be probed for owners.
absl::StatusOr<ApiToken> VisibleToken(AuthStore& store, const Authenticated& caller,
                                      int64_t id) {
  auto token = store.GetToken(id);
  if (token.ok() && caller.principal.role != Role::kCurator &&
      token->owner.id != caller.principal.id) {
    return absl::NotFoundError(StrCat(TokenName(id), " does not exist"));
  }
  return token;
}

}  // namespace

grpc::Status CreateTokenCall(AuthStore& store, const Authenticator& auth,
                             const grpc::ServerContext* context,
                             const v1::CreateTokenRequest& request,
                             v1::CreateTokenResponse* response) {
  GTB_GRPC_RETURN_IF_ERROR(auth.Curator(context).status());
  TokenRequest wanted;
  wanted.owner = request.owner();
  GTB_GRPC_ASSIGN_OR_RETURN(wanted.role, kRoles.FromProto(request.role(), "role"));
  wanted.label = request.label();
  wanted.additional = request.additional();
  // Checked here as well as in IssueToken: the product must not overflow.
  if (request.ttl_seconds() < 0 || request.ttl_seconds() > kMaxTokenTtlNs / 1'000'000'000) {
    return ToGrpcStatus(
        absl::InvalidArgumentError("ttl_seconds: from 0 (never expires) to ten years"));
  }
  wanted.ttl_ns = request.ttl_seconds() * 1'000'000'000;
  auto issued = store.IssueToken(wanted, NowNs());
  GTB_GRPC_RETURN_IF_ERROR(issued.status());
  response->set_token(issued->secret);
  response->set_owner(issued->token.owner.name);
  response->set_role(static_cast<v1::Role>(kRoles.ToProto(issued->token.owner.role)));
  *response->mutable_info() = TokenToProto(issued->token);
  return grpc::Status::OK;
}

grpc::Status AuthServiceImpl::CreateToken(grpc::ServerContext* context,
                                          const v1::CreateTokenRequest* request,
                                          v1::CreateTokenResponse* response) {
  return CreateTokenCall(store_, auth_, context, *request, response);
}

grpc::Status AuthServiceImpl::ListTokens(grpc::ServerContext* context,
                                         const v1::ListTokensRequest* request,
                                         v1::ListTokensResponse* response) {
  GTB_GRPC_ASSIGN_OR_RETURN(Authenticated caller, auth_.Caller(context));
  GTB_GRPC_ASSIGN_OR_RETURN(int page_size, PageSize(request->page_size()));
  GTB_GRPC_ASSIGN_OR_RETURN(int64_t after, ReadIntPageToken("t", request->page_token()));
  int64_t owner_id = caller.principal.id;
  if (caller.principal.role == Role::kCurator) {
    owner_id = 0;
    if (!request->owner().empty()) {
      GTB_GRPC_ASSIGN_OR_RETURN(auto owner, store_.FindPrincipalByName(request->owner()));
      if (!owner) return grpc::Status::OK;  // nobody of that name holds tokens
      owner_id = owner->id;
    }
  }
  GTB_GRPC_ASSIGN_OR_RETURN(auto tokens, store_.ListTokens(owner_id, request->show_revoked(),
                                                           NowNs(), after, page_size + 1));
  const bool more = static_cast<int>(tokens.size()) > page_size;
  if (more) tokens.resize(page_size);
  for (const auto& token : tokens) *response->add_tokens() = TokenToProto(token);
  if (more) response->set_next_page_token(MakePageToken("t", StrCat(tokens.back().id)));
  return grpc::Status::OK;
}

grpc::Status AuthServiceImpl::RevokeToken(grpc::ServerContext* context,
                                          const v1::RevokeTokenRequest* request,
                                          v1::Token* response) {
  GTB_GRPC_ASSIGN_OR_RETURN(Authenticated caller, auth_.Caller(context));
  GTB_GRPC_ASSIGN_OR_RETURN(int64_t id, ParseTokenName(request->name(), "name"));
  GTB_GRPC_RETURN_IF_ERROR(VisibleToken(store_, caller, id).status());
  GTB_GRPC_ASSIGN_OR_RETURN(ApiToken revoked, store_.RevokeToken(id, NowNs()));
  *response = TokenToProto(revoked);
  return grpc::Status::OK;
}

grpc::Status AuthServiceImpl::GetCaller(grpc::ServerContext* context, const v1::GetCallerRequest*,
                                        v1::Caller* response) {
  GTB_GRPC_ASSIGN_OR_RETURN(Authenticated caller, auth_.Caller(context));
  response->set_owner(caller.principal.name);
  response->set_role(static_cast<v1::Role>(kRoles.ToProto(caller.principal.role)));
  response->set_token(TokenName(caller.token_id));
  return grpc::Status::OK;
}

}  // namespace gtbench
