// gtbenchd: the gtbench server (ingestion, registration, fusion, scoring,
// leaderboards) on one port. Embedded
// SQLite + blob folder under --data-dir by default; with --database
// postgresql://... several gtbenchd (API replicas with --workers 0, worker
// replicas) share one database and one --blob-dir. Flags and wiring only.
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <algorithm>
#include <chrono>
#include <optional>
#include <cstdio>
#include <fstream>
#include <iostream>

#include <CLI/CLI.hpp>
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <spdlog/spdlog.h>

#include "common/auth/auth_service.h"
#include "common/auth/token.h"
#include "common/operations/operation_runner.h"
#include "common/operations/operations_service.h"
#include "common/storage/dir_lock.h"
#include "common/storage/sql/notifier.h"
#include "common/server/transport.h"
#include "common/time/clock.h"
#include "services/fusion/service/fusion_service.h"
#include "services/registration/service/registration_service.h"
#include "services/ingestion/ingestion_service.h"
#include "services/portal/demo.h"
#include "services/portal/demo_rig.h"
#include "services/scoring/scoring_service.h"

namespace {

// gRPC starts threads during static initialisation, so a signal mask set in
// main cannot cover them: a handler that writes to a pipe is what reaches the
// main thread whichever thread the kernel picks.
int g_signal_pipe[2] = {-1, -1};

void OnShutdownSignal(int signal) {
  const unsigned char byte = static_cast<unsigned char>(signal);
  [[maybe_unused]] ssize_t n = ::write(g_signal_pipe[1], &byte, 1);
}

int WaitForShutdownSignal() {
  unsigned char byte = 0;
  while (::read(g_signal_pipe[0], &byte, 1) < 0 && errno == EINTR) {
  }
  return byte;
}

// The token file is the one place the first curator's secret exists. It is
// written to a temp file first and renamed into place only once this
// process's curator row is committed, so when replicas start together on an
// empty database exactly one writes it (the unique owner name refuses the
// other inserts).
absl::Status WriteSecretTemp(const std::filesystem::path& tmp, const std::string& text) {
  std::ofstream out(tmp, std::ios::trunc);
  if (!out) return absl::FailedPreconditionError("cannot write " + tmp.string());
  ::chmod(tmp.c_str(), 0600);
  out << text << "\n";
  if (!out.flush()) return absl::FailedPreconditionError("cannot write " + tmp.string());
  return absl::OkStatus();
}

absl::StatusOr<gtbench::Principal> EnsureCurator(gtbench::AuthStore& auth,
                                                 const std::filesystem::path& data_dir) {
  auto existing = auth.FindPrincipalByName("curator");
  if (!existing.ok()) return existing.status();
  if (existing->has_value()) return **existing;
  gtbench::TokenRequest request;
  request.owner = "curator";
  request.role = gtbench::Role::kCurator;
  request.label = "first start";
  // The secret is on disk (as a temp file) before its row commits, so a
  // failed write creates no curator nobody can act as; a crash after the
  // commit leaves the token in the temp file.
  const std::string secret = gtbench::GenerateToken();
  const auto path = data_dir / "curator.token";
  const auto tmp = data_dir / ("curator.token.tmp." + std::to_string(::getpid()));
  if (auto status = WriteSecretTemp(tmp, secret); !status.ok()) return status;
  auto issued = auth.IssueToken(request, gtbench::NowNs(), secret);
  std::error_code ec;
  if (!issued.ok()) std::filesystem::remove(tmp, ec);
  if (absl::IsAlreadyExists(issued.status())) {
    // Another replica's first start won the race: its token is the one.
    auto winner = auth.FindPrincipalByName("curator");
    if (!winner.ok()) return winner.status();
    if (!winner->has_value()) return absl::InternalError("curator vanished after a lost race");
    return **winner;
  }
  if (!issued.ok()) return issued.status();
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    return absl::FailedPreconditionError("the curator was created but its token could not be "
                                         "moved to " + path.string() + ": it is in " +
                                         tmp.string());
  }
  spdlog::info("first start: curator token written to {} (mode 0600)", path.string());
  return issued->token.owner;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gtbenchd: the gtbench server (ingestion, scoring, leaderboards) on one port"};
  gtbench::ServerTransportOptions transport;
  std::string data_dir = "gtbench-data";
  std::string database_url;
  std::string blob_dir;
  int lease_seconds = 60;
  int poll_ms = 1000;
  int hold_ms = 0;
  std::string port_file;
  int workers = 2;
  int registration_threads = 2;
  // The service's own defaults are the flags' defaults (stated once there).
  gtbench::ScoringServiceOptions service_options;
  int64_t max_upload_mib = service_options.max_upload_bytes >> 20;
  bool demo = false;
  app.add_option("--listen", transport.listen_address, "host:port to serve on")
      ->capture_default_str();
  app.add_option("--data-dir", data_dir,
                 "the SQLite file (by default), blobs (by default) and the curator token")
      ->capture_default_str();
  app.add_option("--database", database_url,
                 "sqlite:PATH (default: DATA_DIR/gtbench.sqlite) or a libpq postgresql:// URI "
                 "shared by replicas");
  app.add_option("--blob-dir", blob_dir, "blob folder (default: DATA_DIR/blobs); replicas "
                 "on one database must share it");
  app.add_option("--lease-seconds", lease_seconds,
                 "how long a claimed scoring job stays leased without a renewal")
      ->capture_default_str()
      ->check(CLI::Range(1, 3600));
  app.add_option("--poll-ms", poll_ms,
                 "how often an idle worker looks for jobs queued by other replicas")
      ->capture_default_str()
      ->check(CLI::Range(10, 60000));
  app.add_option("--debug-hold-job-ms", hold_ms,
                 "testing only: hold each claimed job this long before scoring it")
      ->group("");
  int hold_operation_ms = 0;
  app.add_option("--debug-hold-operation-ms", hold_operation_ms,
                 "testing only: hold each claimed operation this long before running it")
      ->group("");
  app.add_option("--tls-cert", transport.tls_cert_path, "PEM certificate chain (enables TLS)");
  app.add_option("--tls-key", transport.tls_key_path, "PEM private key");
  app.add_option("--tls-client-ca", transport.tls_client_ca_path,
                 "PEM CA; clients must present a certificate it signed");
  app.add_flag("--insecure", transport.insecure, "allow plaintext on a non-loopback address");
  app.add_option("--workers", workers, "scoring threads (0 = API only)")
      ->capture_default_str()
      ->check(CLI::Range(0, 64));
  app.add_option("--registration-threads", registration_threads,
                 "threads one registration (a pair, or a sequence's pairs) may use")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--default-quota", service_options.quotas.submissions_per_24h,
                 "submissions per submitter and benchmark per rolling 24 h (0 = unlimited)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--default-failed-quota", service_options.quotas.failed_per_24h,
                 "failed submissions per submitter and benchmark per rolling 24 h (0 = unlimited)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--uploads-per-caller", service_options.max_uploads_per_caller,
                 "upload streams one token may have open at once")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--max-upload-mib", max_upload_mib, "bytes one upload stream may carry, MiB")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_flag("--demo", demo, "seed the demo benchmark (idempotent)");
  app.add_option("--port-file", port_file, "write the bound port here (for --listen host:0)");
  CLI11_PARSE(app, argc, argv);

  if (::pipe(g_signal_pipe) != 0) {
    std::cerr << "gtbenchd: pipe: " << std::strerror(errno) << "\n";
    return 1;
  }
  struct sigaction action = {};
  action.sa_handler = OnShutdownSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  auto credentials = gtbench::MakeServerCredentials(transport);
  if (!credentials.ok()) {
    std::cerr << "gtbenchd: " << credentials.status().message() << "\n";
    return 2;
  }
  const bool embedded = database_url.empty() || database_url.rfind("sqlite:", 0) == 0;
  if (database_url.empty()) {
    database_url = "sqlite:" + (std::filesystem::path(data_dir) / "gtbench.sqlite").string();
  }
  if (blob_dir.empty()) blob_dir = (std::filesystem::path(data_dir) / "blobs").string();
  std::error_code mkdir_error;
  std::filesystem::create_directories(data_dir, mkdir_error);
  if (mkdir_error) {
    std::cerr << "gtbenchd: cannot create " << data_dir << ": " << mkdir_error.message() << "\n";
    return 1;
  }
  // Embedded SQLite: one server per data directory, taken before anything
  // touches it. Replicas on PostgreSQL share a blob folder and rely on the
  // database and leases instead.
  std::optional<gtbench::DirLock> lock;
  if (embedded) {
    auto acquired = gtbench::DirLock::Acquire(data_dir);
    if (!acquired.ok()) {
      std::cerr << "gtbenchd: " << acquired.status().message() << "\n";
      return 1;
    }
    lock.emplace(std::move(*acquired));
  }
  gtbench::ScoringStoreOptions store_options;
  store_options.database_url = database_url;
  store_options.blob_dir = blob_dir;
  store_options.exclusive = embedded;
  store_options.pool_size = std::max(4, workers + 2);
  auto store = gtbench::ScoringStore::Open(store_options);
  if (!store.ok()) {
    std::cerr << "gtbenchd: " << store.status().message() << "\n";
    return 1;
  }
  auto auth_store = gtbench::AuthStore::Open((*store)->pool());
  if (!auth_store.ok()) {
    std::cerr << "gtbenchd: " << auth_store.status().message() << "\n";
    return 1;
  }
  // Clouds rest beside the scoring blobs, in a folder of their own.
  auto ingestion_store = gtbench::ingestion::IngestionStore::Open(
      (*store)->pool(), std::filesystem::path(blob_dir) / "clouds");
  if (!ingestion_store.ok()) {
    std::cerr << "gtbenchd: " << ingestion_store.status().message() << "\n";
    return 1;
  }
  auto operation_store = gtbench::OperationStore::Open((*store)->pool());
  if (!operation_store.ok()) {
    std::cerr << "gtbenchd: " << operation_store.status().message() << "\n";
    return 1;
  }
  auto curator = EnsureCurator(**auth_store, data_dir);
  if (!curator.ok()) {
    std::cerr << "gtbenchd: " << curator.status().message() << "\n";
    return 1;
  }
  // The only server on an embedded database resumes what its last run left
  // running at once; replicas leave it to lease expiry (another may be
  // running that job right now).
  if (embedded) {
    if (auto requeued = (*store)->RequeueRunning(gtbench::NowNs());
        requeued.ok() && *requeued > 0) {
      spdlog::info("resumed {} submission(s) left running by the last stop", *requeued);
    }
    if (auto requeued = operation_store->RequeueRunning(); requeued.ok() && *requeued > 0) {
      spdlog::info("resumed {} operation(s) left running by the last stop", *requeued);
    }
  }
  // Blobs a crash left unnamed by any row. Alone on the data, nothing is in
  // flight before the server starts, so every unnamed blob is garbage; with
  // replicas, a young unnamed blob may be an upload in flight elsewhere.
  if (auto removed = (*store)->CollectGarbage(embedded ? std::chrono::seconds(-1)
                                                       : std::chrono::seconds(3600));
      removed.ok() && *removed > 0) {
    spdlog::info("removed {} unreferenced blob(s)", *removed);
  }
  if (auto removed = (*ingestion_store)->CollectGarbage(embedded ? std::chrono::seconds(-1)
                                                                 : std::chrono::seconds(3600));
      removed.ok() && *removed > 0) {
    spdlog::info("removed {} cloud blob(s) no acquisition names", *removed);
  }
  if (demo) {
    const auto demo_dir = std::filesystem::path(data_dir) / "demo";
    if (auto status = gtbench::SeedDemo(**store, *curator, demo_dir); !status.ok()) {
      std::cerr << "gtbenchd: demo: " << status.message() << "\n";
      return 1;
    }
    spdlog::info("demo benchmark 'demo' ready; sample estimates in {}", demo_dir.string());
    if (auto status = gtbench::SeedDemoRig(**ingestion_store, **auth_store, demo_dir / "rig");
        !status.ok()) {
      std::cerr << "gtbenchd: demo rig: " << status.message() << "\n";
      return 1;
    }
  }

  gtbench::ChangeFeed feed;
  if (!embedded) {
    auto notifier = gtbench::sql::OpenNotifier(database_url);
    absl::Status connected =
        notifier.ok() ? feed.Connect(std::move(*notifier)) : notifier.status();
    if (!connected.ok()) {
      std::cerr << "gtbenchd: change notifications: " << connected.message() << "\n";
      return 1;
    }
  }
  gtbench::WorkerOptions worker_options;
  worker_options.lease_ns = int64_t{lease_seconds} * 1'000'000'000;
  worker_options.poll_interval = std::chrono::milliseconds(poll_ms);
  worker_options.hold = std::chrono::milliseconds(hold_ms);
  gtbench::WorkerPool pool(**store, feed, worker_options);
  service_options.max_upload_bytes = max_upload_mib << 20;
  gtbench::Authenticator authenticator(**auth_store);
  gtbench::AuthServiceImpl auth_service(**auth_store, authenticator);
  gtbench::ScoringServiceImpl service(**store, pool, feed, **auth_store, authenticator,
                                      service_options);
  gtbench::ingestion::IngestionServiceImpl ingestion(**ingestion_store, authenticator);
  gtbench::OperationRunnerOptions runner_options;
  runner_options.threads = workers > 0 ? 1 : 0;
  runner_options.poll_interval = std::chrono::milliseconds(poll_ms);
  runner_options.hold = std::chrono::milliseconds(hold_operation_ms);
  gtbench::OperationRunner runner(*operation_store, runner_options);
  gtbench::fusion::FusionJobDeps fusion_deps{**ingestion_store, **store, [&] {
                                               pool.Wake();
                                               feed.Notify();
                                             }};
  runner.Register(std::string(gtbench::fusion::kFusionOperationKind),
                  gtbench::fusion::MakeFusionHandler(fusion_deps));
  gtbench::registration::RegistrationJobDeps registration_deps{**ingestion_store,
                                                               registration_threads};
  runner.Register(std::string(gtbench::registration::kRegistrationOperationKind),
                  gtbench::registration::MakeRegistrationHandler(registration_deps));
  gtbench::OperationsServiceImpl operations(*operation_store, authenticator);
  gtbench::registration::RegistrationServiceImpl registration(registration_deps, *operation_store,
                                                              runner, authenticator);
  gtbench::fusion::FusionServiceImpl fusion(fusion_deps, *operation_store, runner, authenticator);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int bound_port = 0;
  // gRPC sets SO_REUSEPORT by default, so a second server on the same port
  // would start silently and share the traffic.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.AddListeningPort(transport.listen_address, *credentials, &bound_port);
  builder.RegisterService(&auth_service);
  builder.RegisterService(&service);
  builder.RegisterService(&ingestion);
  builder.RegisterService(&operations);
  builder.RegisterService(&fusion);
  builder.RegisterService(&registration);
  // Every call is authenticated once, there, before its handler runs.
  authenticator.InstallOn(builder);
  // Uploads arrive in chunks; 16 MiB leaves room for a generous chunk size.
  builder.SetMaxReceiveMessageSize(16 << 20);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || bound_port == 0) {
    std::cerr << "gtbenchd: cannot listen on " << transport.listen_address
              << " (is the port taken by another process, or the address not this machine's?)\n";
    return 1;
  }
  pool.Start(workers);
  runner.Start();
  server->GetHealthCheckService()->SetServingStatus(true);
  if (demo) {
    const auto rig_dir = std::filesystem::path(data_dir) / "demo" / "rig";
    const std::string address = "127.0.0.1:" + std::to_string(bound_port);
    if (auto status = gtbench::WriteDemoRigConfig(rig_dir, address); !status.ok()) {
      std::cerr << "gtbenchd: demo rig: " << status.message() << "\n";
      return 1;
    }
    spdlog::info("demo rig 'demo-rig' ready: gtbench-gateway run --config {} --once",
                 (rig_dir / "rig.yaml").string());
  }
  if (!port_file.empty()) {
    std::ofstream(port_file) << bound_port << "\n";
  }
  spdlog::info("gtbenchd serving on port {} ({} worker(s), {} database, blobs in {})",
               bound_port, workers, embedded ? "SQLite" : "PostgreSQL", blob_dir);

  const int received = WaitForShutdownSignal();
  spdlog::info("signal {}: finishing in-flight calls", received);
  server->GetHealthCheckService()->SetServingStatus(false);
  service.BeginShutdown();
  server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(10));
  spdlog::info("server stopped; stopping workers");
  runner.Stop();
  pool.Stop();
  if (auto status = (*store)->Close(); !status.ok()) {
    std::cerr << "gtbenchd: closing the database: " << status.message() << "\n";
    return 1;
  }
  spdlog::info("stopped cleanly");
  return 0;
}
