// gtbench-remote: the commands of `gtbench` that talk to a gtbenchd
// (benchmark, sequence, submit, submission, leaderboard, token). `gtbench`
// execs it for them, so that the offline client never initialises gRPC,
// OpenSSL or the protos; it is the same command line either way.
#include <CLI/CLI.hpp>

#include "services/cli/commands.h"
#include "services/cli/exit_codes.h"
#include "services/cli/remote_commands.h"

int main(int argc, char** argv) {
  CLI::App app{gtbench::cli::kAppDescription};
  app.name("gtbench");
  int exit_code = gtbench::cli::kExitOk;
  const std::string_view command = gtbench::cli::SelectedCommand(argc, argv);
  gtbench::cli::AddCommandTree(app, &exit_code,
                               [command](std::string_view name) { return name == command; },
                               gtbench::cli::AddRemoteCommands);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? gtbench::cli::kExitOk : gtbench::cli::kExitUsage;
  }
  return exit_code;
}
