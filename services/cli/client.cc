#include "services/cli/client.h"

#include <cstdlib>
#include <iostream>

#include "absl/strings/ascii.h"
#include "common/strings/text_safety.h"
#include "common/server/transport.h"
#include "services/cli/exit_codes.h"

namespace gtbench::cli {
namespace {

std::string_view CodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case grpc::StatusCode::NOT_FOUND: return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS: return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED: return "PERMISSION_DENIED";
    case grpc::StatusCode::UNAUTHENTICATED: return "UNAUTHENTICATED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED: return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION: return "FAILED_PRECONDITION";
    case grpc::StatusCode::UNAVAILABLE: return "UNAVAILABLE";
    case grpc::StatusCode::DEADLINE_EXCEEDED: return "DEADLINE_EXCEEDED";
    default: return "ERROR";
  }
}

}  // namespace

void AddConnectionFlags(CLI::App* app, ConnectionFlags* flags) {
  app->add_option("--server", flags->server, "host:port (default $GTBENCH_SERVER or 127.0.0.1:50051)");
  app->add_option("--token", flags->token, "bearer token (default $GTBENCH_TOKEN)");
  app->add_option("--token-file", flags->token_file, "read the token from this file")
      ->check(CLI::ExistingFile);
  app->add_option("--tls-ca", flags->tls_ca, "PEM roots: connect with TLS")->check(CLI::ExistingFile);
  app->add_option("--tls-cert", flags->tls_cert, "PEM client certificate (mutual TLS)")
      ->check(CLI::ExistingFile);
  app->add_option("--tls-key", flags->tls_key, "PEM client key")->check(CLI::ExistingFile);
  app->add_option("--timeout", flags->timeout_s, "deadline of each call, seconds")->capture_default_str();
}

std::unique_ptr<Client> Client::Connect(const ConnectionFlags& flags, int* error) {
  auto client = std::unique_ptr<Client>(new Client());
  std::string server = flags.server;
  if (server.empty()) {
    const char* env = std::getenv("GTBENCH_SERVER");
    server = env && *env ? env : "127.0.0.1:50051";
  }
  client->token_ = flags.token;
  if (client->token_.empty() && !flags.token_file.empty()) {
    auto text = ReadTextFile(flags.token_file);
    if (!text.ok()) {
      std::cerr << "gtbench: " << text.status().message() << "\n";
      *error = kExitUsage;
      return nullptr;
    }
    client->token_ = std::string(absl::StripAsciiWhitespace(*text));
  }
  if (client->token_.empty()) {
    if (const char* env = std::getenv("GTBENCH_TOKEN")) client->token_ = env;
  }
  auto credentials = MakeChannelCredentials({flags.tls_ca, flags.tls_cert, flags.tls_key});
  if (!credentials.ok()) {
    std::cerr << "gtbench: " << credentials.status().message() << "\n";
    *error = kExitUsage;
    return nullptr;
  }
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);
  auto channel = grpc::CreateCustomChannel(server, *credentials, args);
  client->stub_ = v1::ScoringService::NewStub(channel);
  client->auth_ = v1::AuthService::NewStub(channel);
  client->ingestion_ = v1::IngestionService::NewStub(channel);
  client->operations_ = v1::OperationsService::NewStub(channel);
  client->fusion_ = v1::FusionService::NewStub(channel);
  client->registration_ = v1::RegistrationService::NewStub(channel);
  client->timeout_s_ = flags.timeout_s;
  return client;
}

std::unique_ptr<grpc::ClientContext> Client::Context() const {
  auto context = std::make_unique<grpc::ClientContext>();
  if (!token_.empty()) context->AddMetadata("authorization", "Bearer " + token_);
  context->set_deadline(std::chrono::system_clock::now() +
                        std::chrono::milliseconds(static_cast<int64_t>(timeout_s_ * 1000)));
  return context;
}

namespace {

// Escapes control and bidi characters but keeps backslashes and quotes: the
// server already quotes what it echoes ("\x1b"), and doubling that is noise.
// No byte of a multi-byte UTF-8 character is '\\' or '"', so splitting there
// is safe.
std::string EscapeServerMessage(std::string_view message) {
  std::string out;
  size_t start = 0;
  for (size_t i = 0; i <= message.size(); ++i) {
    if (i == message.size() || message[i] == '\\' || message[i] == '"') {
      out += EscapeForTerminal(message.substr(start, i - start));
      if (i < message.size()) out.push_back(message[i]);
      start = i + 1;
    }
  }
  return out;
}

}  // namespace

int ReportRpcError(const grpc::Status& status) {
  // The message may quote what another user sent: escape it.
  std::cerr << "gtbench: " << CodeName(status.error_code()) << ": "
            << EscapeServerMessage(status.error_message()) << "\n";
  return status.error_code() == grpc::StatusCode::INVALID_ARGUMENT ? kExitBadInput
                                                                   : kExitServerError;
}

}  // namespace gtbench::cli
