// Tokens end to end on a real gtbenchd: AuthService create/list/revoke/
// get-caller, expiry, and the one interceptor that every service's calls go
// through (a revoked or expired token fails on ScoringService at once).
#include <chrono>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "gtbench/v1/auth.grpc.pb.h"
#include "tests/integration/harness.h"

namespace gtbench::testing {
namespace {

class AuthTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = ServerProcess::Start(dir_.path());
    ASSERT_TRUE(server_);
    curator_token_ = ReadCuratorToken(dir_.path());
    channel_ = grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials());
    auth_ = v1::AuthService::NewStub(channel_);
    scoring_ = v1::ScoringService::NewStub(channel_);
  }

  std::unique_ptr<grpc::ClientContext> As(const std::string& token) {
    auto context = std::make_unique<grpc::ClientContext>();
    if (!token.empty()) context->AddMetadata("authorization", "Bearer " + token);
    context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
    return context;
  }

  v1::CreateTokenResponse Create(const std::string& owner, v1::Role role, int64_t ttl = 0,
                                 const std::string& label = "", bool additional = false) {
    v1::CreateTokenRequest request;
    request.set_additional(additional);
    request.set_owner(owner);
    request.set_role(role);
    request.set_ttl_seconds(ttl);
    request.set_label(label);
    v1::CreateTokenResponse response;
    const grpc::Status status = auth_->CreateToken(As(curator_token_).get(), request, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return response;
  }

  grpc::StatusCode ListBenchmarksAs(const std::string& token) {
    v1::ListBenchmarksRequest request;
    v1::ListBenchmarksResponse response;
    return scoring_->ListBenchmarks(As(token).get(), request, &response).error_code();
  }

  TempDir dir_;
  std::unique_ptr<ServerProcess> server_;
  std::string curator_token_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::AuthService::Stub> auth_;
  std::unique_ptr<v1::ScoringService::Stub> scoring_;
};

TEST_F(AuthTest, CallerIsWhoTheTokenSays) {
  const auto ci = Create("ci@lab", v1::ROLE_SUBMITTER, 0, "nightly");
  EXPECT_EQ(ci.info().owner(), "ci@lab");
  EXPECT_EQ(ci.info().label(), "nightly");
  EXPECT_EQ(ci.info().name().rfind("tokens/", 0), 0u);
  v1::Caller caller;
  ASSERT_TRUE(auth_->GetCaller(As(ci.token()).get(), {}, &caller).ok());
  EXPECT_EQ(caller.owner(), "ci@lab");
  EXPECT_EQ(caller.role(), v1::ROLE_SUBMITTER);
  EXPECT_EQ(caller.token(), ci.info().name());
  // Anonymous: refused here, fine where the call allows it.
  EXPECT_EQ(auth_->GetCaller(As("").get(), {}, &caller).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(ListBenchmarksAs(""), grpc::StatusCode::OK);
}

TEST_F(AuthTest, OnlyCuratorsCreateAndSubmittersSeeTheirOwn) {
  const auto alice = Create("alice", v1::ROLE_SUBMITTER);
  const auto bob = Create("bob", v1::ROLE_SUBMITTER);
  v1::CreateTokenRequest request;
  request.set_owner("mallory");
  request.set_role(v1::ROLE_CURATOR);
  v1::CreateTokenResponse created;
  EXPECT_EQ(auth_->CreateToken(As(alice.token()).get(), request, &created).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);

  v1::ListTokensResponse mine;
  ASSERT_TRUE(auth_->ListTokens(As(alice.token()).get(), {}, &mine).ok());
  ASSERT_EQ(mine.tokens_size(), 1);
  EXPECT_EQ(mine.tokens(0).owner(), "alice");
  v1::ListTokensResponse everyone;
  ASSERT_TRUE(auth_->ListTokens(As(curator_token_).get(), {}, &everyone).ok());
  EXPECT_EQ(everyone.tokens_size(), 3);  // curator, alice, bob
  // Secrets are never listed.
  const std::string listed = everyone.DebugString();
  for (const std::string& secret : {alice.token(), bob.token(), curator_token_}) {
    EXPECT_EQ(listed.find(secret.substr(4)), std::string::npos);
  }
  // Someone else's token is "not found" to a submitter, so ids reveal no owners.
  v1::RevokeTokenRequest revoke;
  revoke.set_name(bob.info().name());
  v1::Token revoked;
  EXPECT_EQ(auth_->RevokeToken(As(alice.token()).get(), revoke, &revoked).error_code(),
            grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(ListBenchmarksAs(bob.token()), grpc::StatusCode::OK);
}

TEST_F(AuthTest, ARevokedTokenFailsOnEveryServiceFromTheNextCall) {
  const auto old_token = Create("ci", v1::ROLE_SUBMITTER, 0, "old");
  const auto new_token = Create("ci", v1::ROLE_SUBMITTER, 0, "new", /*additional=*/true);
  EXPECT_EQ(ListBenchmarksAs(old_token.token()), grpc::StatusCode::OK);
  v1::RevokeTokenRequest revoke;
  revoke.set_name(old_token.info().name());
  v1::Token revoked;
  ASSERT_TRUE(auth_->RevokeToken(As(new_token.token()).get(), revoke, &revoked).ok());
  EXPECT_GT(revoked.revoke_time_ns(), 0);
  // A bad token is refused even on a call open to anonymous callers.
  EXPECT_EQ(ListBenchmarksAs(old_token.token()), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(ListBenchmarksAs(new_token.token()), grpc::StatusCode::OK);

  v1::ListTokensRequest list;
  v1::ListTokensResponse in_force;
  ASSERT_TRUE(auth_->ListTokens(As(new_token.token()).get(), list, &in_force).ok());
  EXPECT_EQ(in_force.tokens_size(), 1);
  list.set_show_revoked(true);
  v1::ListTokensResponse all;
  ASSERT_TRUE(auth_->ListTokens(As(new_token.token()).get(), list, &all).ok());
  EXPECT_EQ(all.tokens_size(), 2);
}

TEST_F(AuthTest, ATokenStopsWorkingWhenItExpires) {
  const auto short_lived = Create("temp", v1::ROLE_SUBMITTER, 1);
  EXPECT_GT(short_lived.info().expire_time_ns(), short_lived.info().create_time_ns());
  EXPECT_EQ(ListBenchmarksAs(short_lived.token()), grpc::StatusCode::OK);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  v1::ListBenchmarksRequest request;
  v1::ListBenchmarksResponse response;
  const grpc::Status status =
      scoring_->ListBenchmarks(As(short_lived.token()).get(), request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_NE(status.error_message().find("expired"), std::string::npos);
}

TEST_F(AuthTest, MalformedRequestsAndHeadersAreRefused) {
  v1::CreateTokenRequest request;
  request.set_owner("ok");
  request.set_role(v1::ROLE_SUBMITTER);
  request.set_ttl_seconds(-5);
  v1::CreateTokenResponse response;
  auto status = auth_->CreateToken(As(curator_token_).get(), request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(status.error_message().find("ttl_seconds"), std::string::npos);
  request.set_ttl_seconds(0);
  request.set_role(v1::ROLE_UNSPECIFIED);
  status = auth_->CreateToken(As(curator_token_).get(), request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(status.error_message().find("role"), std::string::npos);

  v1::RevokeTokenRequest revoke;
  revoke.set_name("tokens/../1");
  v1::Token token;
  EXPECT_EQ(auth_->RevokeToken(As(curator_token_).get(), revoke, &token).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);

  // Two authorization entries: which one would count? Neither.
  grpc::ClientContext twice;
  twice.AddMetadata("authorization", "Bearer " + curator_token_);
  twice.AddMetadata("authorization", "Bearer gtb_00");
  v1::Caller caller;
  EXPECT_EQ(auth_->GetCaller(&twice, {}, &caller).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  grpc::ClientContext basic;
  basic.AddMetadata("authorization", "Basic YWxpY2U6cGFzcw==");
  EXPECT_EQ(auth_->GetCaller(&basic, {}, &caller).error_code(), grpc::StatusCode::UNAUTHENTICATED);
}

TEST_F(AuthTest, TheOlderScoringCreateTokenIsTheSameCall) {
  v1::CreateTokenRequest request;
  request.set_owner("legacy-client");
  request.set_role(v1::ROLE_SUBMITTER);
  v1::CreateTokenResponse response;
  ASSERT_TRUE(scoring_->CreateToken(As(curator_token_).get(), request, &response).ok());
  v1::Caller caller;
  ASSERT_TRUE(auth_->GetCaller(As(response.token()).get(), {}, &caller).ok());
  EXPECT_EQ(caller.owner(), "legacy-client");
  EXPECT_EQ(caller.token(), response.info().name());
}

// The CLI a CI operator uses to rotate its token: issue an additional one,
// check it, list, revoke the old one, and see the old one refused.
TEST_F(AuthTest, TheCliRotatesAToken) {
  const std::map<std::string, std::string> as_curator = {{"GTBENCH_TOKEN", curator_token_}};
  const std::vector<std::string> server = {"--server", server_->address()};
  auto run = [&](std::vector<std::string> args, const std::map<std::string, std::string>& env) {
    args.insert(args.end(), server.begin(), server.end());
    return RunCli(args, env);
  };
  const CommandResult first =
      run({"token", "create", "--owner", "ci", "--label", "2026-q4", "--json"}, as_curator);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const auto first_json = nlohmann::json::parse(first.out);
  const std::string old_secret = first_json.at("token");
  const std::string old_name = first_json.at("info").at("name");

  const CommandResult again = run({"token", "create", "--owner", "ci"}, as_curator);
  EXPECT_EQ(again.exit_code, 4);
  EXPECT_NE(again.err.find("unique"), std::string::npos) << again.err;
  const CommandResult second =
      run({"token", "create", "--owner", "ci", "--additional", "--ttl-seconds", "86400"},
          as_curator);
  ASSERT_EQ(second.exit_code, 0) << second.err;
  const std::string new_secret = second.out.substr(0, second.out.find('\n'));

  const CommandResult whoami = run({"token", "whoami"}, {{"GTBENCH_TOKEN", new_secret}});
  ASSERT_EQ(whoami.exit_code, 0) << whoami.err;
  EXPECT_NE(whoami.out.find("ci (submitter)"), std::string::npos) << whoami.out;
  const CommandResult list = run({"token", "list"}, {{"GTBENCH_TOKEN", new_secret}});
  ASSERT_EQ(list.exit_code, 0) << list.err;
  EXPECT_NE(list.out.find("2026-q4"), std::string::npos) << list.out;
  EXPECT_EQ(list.out.find(old_secret.substr(4)), std::string::npos);

  const CommandResult revoke =
      run({"token", "revoke", old_name.substr(old_name.find('/') + 1)}, {{"GTBENCH_TOKEN", new_secret}});
  ASSERT_EQ(revoke.exit_code, 0) << revoke.err;
  const CommandResult refused = run({"token", "whoami"}, {{"GTBENCH_TOKEN", old_secret}});
  EXPECT_EQ(refused.exit_code, 4);
  EXPECT_NE(refused.err.find("revoked"), std::string::npos) << refused.err;
}

}  // namespace
}  // namespace gtbench::testing
