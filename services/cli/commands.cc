#include "services/cli/commands.h"

#include "services/cli/exit_codes.h"
#include "services/cli/remote_command_names.h"
#include "services/cli/score_command.h"

namespace gtbench::cli {
namespace {

void AddTopLevelHelp(CLI::App& app) {
  app.require_subcommand(1);
  app.footer(
      "Environment (remote commands):\n"
      "  GTBENCH_SERVER  host:port of the gtbenchd (default 127.0.0.1:50051; --server)\n"
      "  GTBENCH_TOKEN   bearer token (--token, --token-file)\n"
      "\n"
      "Exit codes:\n"
      "  0  ok\n"
      "  2  usage: bad flags or flag values\n"
      "  3  input rejected: a file or request (reason with file:line on stderr)\n"
      "  4  server refused the call or is unreachable\n"
      "\n"
      "Every command takes --json; --help on any command lists its flags.");
}

}  // namespace

int RunCommandLine(int argc, const char* const* argv, RemoteCommandsAdder add_remote) {
  CLI::App app{"gtbench: score trajectories offline, or talk to a gtbenchd\n"
               "  (also, offline: gtbench register pair ..., gtbench fuse ..., gtbench cloud-stats ...,\n"
               "   gtbench filter ..., gtbench assemble ...: see their --help)"};
  app.name("gtbench");
  int exit_code = kExitOk;
  const std::string_view command = SelectedCommand(argc, argv);
  AddCommandTree(app, &exit_code, [command](std::string_view name) { return name == command; },
                 add_remote);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  return exit_code;
}

void AddCommandTree(CLI::App& app, int* exit_code, const CommandFilter& wanted,
                    RemoteCommandsAdder add_remote) {
  AddTopLevelHelp(app);
  AddScoreCommand(app, exit_code, wanted("score"));
  add_remote(app, exit_code, wanted);
}

void AddRemoteCommandNames(CLI::App& app, int*, const CommandFilter&) {
  for (const auto& command : kRemoteCommandNames) app.add_subcommand(command.name, command.help);
}

std::string_view SelectedCommand(int argc, const char* const* argv) {
  // The top level has no option that takes a value, so the first word that
  // is not an option names the command.
  for (int i = 1; i < argc; ++i) {
    if (argv[i][0] != '-') return argv[i];
  }
  return "";
}

}  // namespace gtbench::cli
