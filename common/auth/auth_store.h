// Principals and their API tokens on the sql:: seam, for every service on the
// database. A token is stored as its SHA-256 only; authenticating looks the
// hash up and checks expiry and revocation, so revoking takes effect on the
// next call on every replica.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "common/auth/principal.h"
#include "common/storage/sql/pool.h"

namespace gtbench {

// A token without its secret.
struct ApiToken {
  int64_t id = 0;
  Principal owner;
  std::string label;
  int64_t create_time_ns = 0;
  int64_t expire_time_ns = 0;  // 0: never
  int64_t revoke_time_ns = 0;  // 0: in force

  bool InForce(int64_t now_ns) const {
    return revoke_time_ns == 0 && (expire_time_ns == 0 || now_ns < expire_time_ns);
  }
};

struct TokenRequest {
  std::string owner;
  Role role = Role::kSubmitter;
  std::string label;
  int64_t ttl_ns = 0;  // 0: never expires
  // Owner names are unique: a request for an existing owner is refused
  // (ALREADY_EXISTS) unless it asks for an additional token, for rotation
  // (issue the new one, switch, revoke the old). Replicas that start
  // together on an empty database race for the first curator, and exactly
  // one wins.
  bool additional = false;
};

struct IssuedToken {
  std::string secret;  // shown to its owner once, never stored
  ApiToken token;
};

// The result of authenticating one call.
struct Authenticated {
  Principal principal;
  int64_t token_id = 0;
};

inline constexpr size_t kMaxTokenLabelBytes = 128;
// Ten years; a longer lifetime is a typo for "never" (ttl 0).
inline constexpr int64_t kMaxTokenTtlNs = int64_t{10} * 366 * 86400 * 1'000'000'000;

// Thread-safe; borrows connections from the pool per call.
class AuthStore {
 public:
  // Applies the auth migrations. Precondition: `pool` outlives the store.
  static absl::StatusOr<std::unique_ptr<AuthStore>> Open(sql::ConnectionPool& pool);

  // Validates the request (owner name, label, ttl) and issues a token. A new
  // owner is created with the role. An existing owner: ALREADY_EXISTS, or
  // with `additional` one more token, when the role is the owner's
  // (FAILED_PRECONDITION otherwise).
  // `secret` is a fresh GenerateToken() unless the caller made one already
  // (the first start writes it to disk before the row commits).
  absl::StatusOr<IssuedToken> IssueToken(const TokenRequest& request, int64_t now_ns,
                                         std::string secret = {});

  // nullopt for a token this database never issued; UNAUTHENTICATED for an
  // expired or revoked one.
  absl::StatusOr<std::optional<Authenticated>> Authenticate(std::string_view secret,
                                                            int64_t now_ns);

  // Ordered by id, ids greater than `after_id`. `owner_id` 0: every owner.
  // Without `include_ended`, only tokens in force at `now_ns`.
  absl::StatusOr<std::vector<ApiToken>> ListTokens(int64_t owner_id, bool include_ended,
                                                   int64_t now_ns, int64_t after_id, int limit);
  // NOT_FOUND when absent.
  absl::StatusOr<ApiToken> GetToken(int64_t id);
  // Marks the token revoked at now_ns (an already revoked one keeps its time).
  absl::StatusOr<ApiToken> RevokeToken(int64_t id, int64_t now_ns);

  absl::StatusOr<std::optional<Principal>> FindPrincipalByName(std::string_view name);

 private:
  explicit AuthStore(sql::ConnectionPool& pool) : pool_(pool) {}

  sql::ConnectionPool& pool_;
};

// "tokens/{id}" and back (INVALID_ARGUMENT naming `field`).
std::string TokenName(int64_t id);
absl::StatusOr<int64_t> ParseTokenName(std::string_view name, std::string_view field);

}  // namespace gtbench
