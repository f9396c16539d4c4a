#include "common/auth/authenticator.h"

#include <string_view>
#include <utility>
#include <vector>

#include "common/auth/token.h"
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "common/time/clock.h"

namespace gtbench {

// One per call. It lives as long as the call's ServerContext, so the record
// it makes is dropped exactly when the context can no longer be asked.
class Authenticator::Interceptor final : public grpc::experimental::Interceptor {
 public:
  Interceptor(Authenticator& owner, const grpc::ServerContextBase* context)
      : owner_(owner), context_(context) {}
  ~Interceptor() override { owner_.Forget(context_); }

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(
            grpc::experimental::InterceptionHookPoints::POST_RECV_INITIAL_METADATA)) {
      owner_.Record(context_, owner_.Resolve(*methods->GetRecvInitialMetadata()));
    }
    methods->Proceed();
  }

 private:
  Authenticator& owner_;
  const grpc::ServerContextBase* context_;
};

class Authenticator::Factory final
    : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  explicit Factory(Authenticator& owner) : owner_(owner) {}
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override {
    return new Interceptor(owner_, info->server_context());
  }

 private:
  Authenticator& owner_;
};

Authenticator::Authenticator(AuthStore& store, Clock now_ns)
    : store_(store), now_ns_(now_ns ? std::move(now_ns) : Clock(NowNs)) {}

void Authenticator::InstallOn(grpc::ServerBuilder& builder) {
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> creators;
  creators.push_back(std::make_unique<Factory>(*this));
  builder.experimental().SetInterceptorCreators(std::move(creators));
}

absl::StatusOr<std::optional<Authenticated>> Authenticator::Resolve(
    const std::multimap<grpc::string_ref, grpc::string_ref>& metadata) {
  auto [begin, end] = metadata.equal_range("authorization");
  if (begin == end) return std::optional<Authenticated>();
  if (std::next(begin) != end) {
    return absl::UnauthenticatedError("more than one `authorization` metadata entry");
  }
  GTB_ASSIGN_OR_RETURN(std::string secret,
                       ExtractBearerToken(std::string_view(begin->second.data(),
                                                           begin->second.size())));
  GTB_ASSIGN_OR_RETURN(std::optional<Authenticated> found,
                       store_.Authenticate(secret, now_ns_()));
  if (!found) return absl::UnauthenticatedError("unknown token");
  return found;
}

void Authenticator::Record(const grpc::ServerContextBase* context,
                           absl::StatusOr<std::optional<Authenticated>> outcome) {
  std::lock_guard lock(mu_);
  calls_.insert_or_assign(context, std::move(outcome));
}

void Authenticator::Forget(const grpc::ServerContextBase* context) {
  std::lock_guard lock(mu_);
  calls_.erase(context);
}

absl::StatusOr<std::optional<Authenticated>> Authenticator::Anyone(
    const grpc::ServerContextBase* context) const {
  std::lock_guard lock(mu_);
  auto it = calls_.find(context);
  if (it == calls_.end()) {
    return absl::InternalError("the server authenticates no calls (interceptor not installed)");
  }
  return it->second;
}

absl::StatusOr<Authenticated> Authenticator::Caller(const grpc::ServerContextBase* context) const {
  GTB_ASSIGN_OR_RETURN(std::optional<Authenticated> caller, Anyone(context));
  if (!caller) {
    return absl::UnauthenticatedError("this call needs `authorization: Bearer <token>` metadata");
  }
  return *std::move(caller);
}

absl::StatusOr<Authenticated> Authenticator::Curator(const grpc::ServerContextBase* context) const {
  GTB_ASSIGN_OR_RETURN(Authenticated caller, Caller(context));
  if (caller.principal.role != Role::kCurator) {
    return absl::PermissionDeniedError(StrCat(caller.principal.name, " is not a curator"));
  }
  return caller;
}

}  // namespace gtbench
