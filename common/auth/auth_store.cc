#include "common/auth/auth_store.h"

#include "common/auth/auth_schema.h"
#include "common/auth/token.h"
#include "common/server/resource_name.h"
#include "common/status/status_macros.h"
#include "common/storage/sql/transaction.h"
#include "common/strings/str_cat.h"
#include "common/strings/text_safety.h"

namespace gtbench {
namespace {

constexpr std::string_view kTokenColumns =
    "t.id, t.label, t.create_time_ns, t.expire_time_ns, t.revoke_time_ns, "
    "p.id, p.name, p.role";
constexpr std::string_view kTokenJoin = " FROM tokens t JOIN principals p ON p.id = t.principal_id";

absl::StatusOr<Principal> ReadPrincipal(const sql::Row& row, int first) {
  GTB_ASSIGN_OR_RETURN(Role role, kRoles.Parse(row.Text(first + 2)));
  return Principal{row.Int64(first), row.Text(first + 1), role};
}

absl::StatusOr<ApiToken> ReadToken(const sql::Row& row) {
  ApiToken token;
  token.id = row.Int64(0);
  token.label = row.Text(1);
  token.create_time_ns = row.Int64(2);
  token.expire_time_ns = row.Int64(3);
  token.revoke_time_ns = row.Int64(4);
  GTB_ASSIGN_OR_RETURN(token.owner, ReadPrincipal(row, 5));
  return token;
}

absl::Status ValidateTokenRequest(const TokenRequest& request) {
  if (auto status = ValidatePrincipalName(request.owner); !status.ok()) return status;
  GTB_RETURN_IF_ERROR(
      CheckText(request.label, "label", {.max_bytes = kMaxTokenLabelBytes, .allow_empty = true}));
  if (request.ttl_ns < 0 || request.ttl_ns > kMaxTokenTtlNs) {
    return absl::InvalidArgumentError("ttl_seconds: from 0 (never expires) to ten years");
  }
  return absl::OkStatus();
}

// The principal named `owner`, made with `role` when new, on the caller's
// transaction.
absl::StatusOr<Principal> OwnerOn(sql::Connection& db, const TokenRequest& request,
                                  int64_t now_ns) {
  GTB_ASSIGN_OR_RETURN(sql::Result found,
                       db.Execute("SELECT id, name, role FROM principals WHERE name = ?1",
                                  sql::Params::Of(request.owner)));
  if (!found.empty()) {
    if (!request.additional) {
      return absl::AlreadyExistsError(
          StrCat("owner ", QuoteForMessage(request.owner),
                 " exists already: owner names are unique (ask for an additional token to "
                 "rotate)"));
    }
    GTB_ASSIGN_OR_RETURN(Principal existing, ReadPrincipal(found.rows[0], 0));
    if (existing.role != request.role) {
      return absl::FailedPreconditionError(
          StrCat("owner ", QuoteForMessage(request.owner), " is a ", kRoles.Name(existing.role),
                 ", not a ", kRoles.Name(request.role), ": roles of an owner do not change"));
    }
    return existing;
  }
  auto inserted = db.Execute(
      "INSERT INTO principals (name, role, token_sha256, create_time_ns) "
      "VALUES (?1, ?2, ?3, ?4) RETURNING id",
      sql::Params::Of(request.owner, kRoles.Name(request.role), StrCat("none:", request.owner),
                      now_ns));
  if (absl::IsAlreadyExists(inserted.status())) {
    // Another call made the owner since the SELECT (PostgreSQL, READ COMMITTED).
    return absl::AlreadyExistsError(
        StrCat("owner ", QuoteForMessage(request.owner),
               " exists already: owner names are unique (made by a concurrent call)"));
  }
  GTB_RETURN_IF_ERROR(inserted.status());
  if (inserted->empty()) return absl::InternalError("INSERT INTO principals returned no id");
  return Principal{inserted->rows[0].Int64(0), request.owner, request.role};
}

}  // namespace

std::string TokenName(int64_t id) { return StrCat("tokens/", id); }

absl::StatusOr<int64_t> ParseTokenName(std::string_view name, std::string_view field) {
  return ParseNumericResourceName(name, "tokens/{id}", field);
}

absl::StatusOr<std::unique_ptr<AuthStore>> AuthStore::Open(sql::ConnectionPool& pool) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool.Acquire());
  GTB_RETURN_IF_ERROR(sql::MigrateComponent(*db, kAuthComponent, kAuthMigrations));
  return std::unique_ptr<AuthStore>(new AuthStore(pool));
}

absl::StatusOr<IssuedToken> AuthStore::IssueToken(const TokenRequest& request, int64_t now_ns,
                                                   std::string secret) {
  GTB_RETURN_IF_ERROR(ValidateTokenRequest(request));
  IssuedToken issued;
  issued.secret = secret.empty() ? GenerateToken() : std::move(secret);
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_.Acquire());
  GTB_ASSIGN_OR_RETURN(sql::Transaction tx, sql::Transaction::Begin(*db));
  GTB_ASSIGN_OR_RETURN(Principal owner, OwnerOn(*db, request, now_ns));
  const int64_t expire_ns = request.ttl_ns == 0 ? 0 : now_ns + request.ttl_ns;
  GTB_ASSIGN_OR_RETURN(
      sql::Result inserted,
      db->Execute("INSERT INTO tokens (principal_id, token_sha256, label, create_time_ns, "
                  "expire_time_ns, revoke_time_ns) VALUES (?1, ?2, ?3, ?4, ?5, 0) RETURNING id",
                  sql::Params::Of(owner.id, HashToken(issued.secret), request.label, now_ns,
                                  expire_ns)));
  if (inserted.empty()) return absl::InternalError("INSERT INTO tokens returned no id");
  GTB_RETURN_IF_ERROR(tx.Commit());
  issued.token = ApiToken{inserted.rows[0].Int64(0), std::move(owner), request.label, now_ns,
                          expire_ns, 0};
  return issued;
}

absl::StatusOr<std::optional<Authenticated>> AuthStore::Authenticate(std::string_view secret,
                                                                     int64_t now_ns) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_.Acquire());
  GTB_ASSIGN_OR_RETURN(sql::Result found,
                       db->Execute(StrCat("SELECT ", kTokenColumns, kTokenJoin,
                                          " WHERE t.token_sha256 = ?1"),
                                   sql::Params::Of(HashToken(secret))));
  if (found.empty()) return std::optional<Authenticated>();
  GTB_ASSIGN_OR_RETURN(ApiToken token, ReadToken(found.rows[0]));
  if (token.revoke_time_ns != 0) return absl::UnauthenticatedError("the token was revoked");
  if (!token.InForce(now_ns)) return absl::UnauthenticatedError("the token has expired");
  return std::optional<Authenticated>(Authenticated{std::move(token.owner), token.id});
}

absl::StatusOr<std::vector<ApiToken>> AuthStore::ListTokens(int64_t owner_id, bool include_ended,
                                                            int64_t now_ns, int64_t after_id,
                                                            int limit) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_.Acquire());
  GTB_ASSIGN_OR_RETURN(
      sql::Result found,
      db->Execute(StrCat("SELECT ", kTokenColumns, kTokenJoin,
                         " WHERE t.id > ?1 AND (?2 = 0 OR t.principal_id = ?2)"
                         " AND (?3 = 1 OR (t.revoke_time_ns = 0 AND"
                         " (t.expire_time_ns = 0 OR t.expire_time_ns > ?4)))"
                         " ORDER BY t.id LIMIT ?5"),
                  sql::Params::Of(after_id, owner_id, include_ended ? 1 : 0, now_ns, limit)));
  std::vector<ApiToken> tokens;
  tokens.reserve(found.rows.size());
  for (const auto& row : found.rows) {
    GTB_ASSIGN_OR_RETURN(ApiToken token, ReadToken(row));
    tokens.push_back(std::move(token));
  }
  return tokens;
}

absl::StatusOr<ApiToken> AuthStore::GetToken(int64_t id) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_.Acquire());
  GTB_ASSIGN_OR_RETURN(sql::Result found,
                       db->Execute(StrCat("SELECT ", kTokenColumns, kTokenJoin, " WHERE t.id = ?1"),
                                   sql::Params::Of(id)));
  if (found.empty()) return absl::NotFoundError(StrCat(TokenName(id), " does not exist"));
  return ReadToken(found.rows[0]);
}

absl::StatusOr<ApiToken> AuthStore::RevokeToken(int64_t id, int64_t now_ns) {
  {
    GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_.Acquire());
    GTB_RETURN_IF_ERROR(db->Execute("UPDATE tokens SET revoke_time_ns = ?2 "
                                    "WHERE id = ?1 AND revoke_time_ns = 0",
                                    sql::Params::Of(id, now_ns))
                            .status());
  }
  return GetToken(id);
}

absl::StatusOr<std::optional<Principal>> AuthStore::FindPrincipalByName(std::string_view name) {
  GTB_ASSIGN_OR_RETURN(sql::PooledConnection db, pool_.Acquire());
  GTB_ASSIGN_OR_RETURN(sql::Result found,
                       db->Execute("SELECT id, name, role FROM principals WHERE name = ?1",
                                   sql::Params::Of(name)));
  if (found.empty()) return std::optional<Principal>();
  GTB_ASSIGN_OR_RETURN(Principal principal, ReadPrincipal(found.rows[0], 0));
  return std::optional<Principal>(std::move(principal));
}

}  // namespace gtbench
