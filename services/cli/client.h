// Connection settings every remote subcommand shares: server address, token
// and TLS roots, from flags or GTBENCH_SERVER / GTBENCH_TOKEN.
#pragma once

#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <grpcpp/grpcpp.h>

#include "gtbench/v1/auth.grpc.pb.h"
#include "gtbench/v1/ingestion.grpc.pb.h"
#include "gtbench/v1/fusion.grpc.pb.h"
#include "gtbench/v1/operations.grpc.pb.h"
#include "gtbench/v1/registration.grpc.pb.h"
#include "gtbench/v1/scoring.grpc.pb.h"

namespace gtbench::cli {

struct ConnectionFlags {
  std::string server;  // default: $GTBENCH_SERVER or 127.0.0.1:50051
  std::string token;   // default: $GTBENCH_TOKEN
  std::string token_file;
  std::string tls_ca;
  std::string tls_cert;
  std::string tls_key;
  double timeout_s = 600;
};

void AddConnectionFlags(CLI::App* app, ConnectionFlags* flags);

class Client {
 public:
  // Exit code (usage) in *error when the flags don't make a channel.
  static std::unique_ptr<Client> Connect(const ConnectionFlags& flags, int* error);

  // A context with the bearer token and the deadline.
  std::unique_ptr<grpc::ClientContext> Context() const;
  v1::ScoringService::Stub& scoring() { return *stub_; }
  v1::AuthService::Stub& auth() { return *auth_; }
  v1::IngestionService::Stub& ingestion() { return *ingestion_; }
  v1::OperationsService::Stub& operations() { return *operations_; }
  v1::FusionService::Stub& fusion() { return *fusion_; }
  v1::RegistrationService::Stub& registration() { return *registration_; }

 private:
  std::unique_ptr<v1::ScoringService::Stub> stub_;
  std::unique_ptr<v1::AuthService::Stub> auth_;
  std::unique_ptr<v1::IngestionService::Stub> ingestion_;
  std::unique_ptr<v1::OperationsService::Stub> operations_;
  std::unique_ptr<v1::FusionService::Stub> fusion_;
  std::unique_ptr<v1::RegistrationService::Stub> registration_;
  std::string token_;
  double timeout_s_ = 600;
};

// Prints "gtbench: CODE: message" and returns the CLI exit code for it.
int ReportRpcError(const grpc::Status& status);

}  // namespace gtbench::cli
