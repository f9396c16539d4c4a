// The command tree of `gtbench`. The `gtbench` binary builds the offline
// tree (score in full, the remote commands by name only, since it hands them
// to `gtbench-remote`); `gtbench-remote` and the tests build the whole tree.
#pragma once

#include <functional>
#include <string_view>

#include <CLI/CLI.hpp>

namespace gtbench::cli {

// Which top-level commands to build in full (options, subcommands,
// callbacks); the others get only their name and one-line help, enough for
// `gtbench --help`. Building only the command that runs keeps start-up short.
using CommandFilter = std::function<bool(std::string_view name)>;

// Adds the remote top-level commands to `app`.
using RemoteCommandsAdder = void (*)(CLI::App& app, int* exit_code, const CommandFilter& wanted);

// The top-level help (environment variables, exit codes), `score` (in full
// when `wanted`), then the remote commands as `add_remote` adds them.
// `exit_code` receives the result of the command that ran.
void AddCommandTree(CLI::App& app, int* exit_code, const CommandFilter& wanted,
                    RemoteCommandsAdder add_remote);

// The remote commands by name and help only (what `gtbench` lists); the
// whole commands are AddRemoteCommands (remote_commands.h, links gRPC).
void AddRemoteCommandNames(CLI::App& app, int* exit_code, const CommandFilter& wanted);

// The top-level command argv names (its first argument not starting with
// '-'), or "" when there is none: the one command main() needs to build.
std::string_view SelectedCommand(int argc, const char* const* argv);

// Builds the tree for the command argv names (the others by name only),
// parses argv and runs it: the process's exit code (services/cli/exit_codes.h).
int RunCommandLine(int argc, const char* const* argv, RemoteCommandsAdder add_remote);

}  // namespace gtbench::cli
