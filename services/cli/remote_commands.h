// The subcommands that talk to a gtbenchd: benchmark, sequence, submit,
// submission, leaderboard, token.
#pragma once

#include <functional>
#include <string_view>

#include <CLI/CLI.hpp>

#include "services/cli/commands.h"

namespace gtbench::cli {

// Each remote command (remote_command_names.h), built in full when `wanted`.
void AddRemoteCommands(CLI::App& app, int* exit_code, const CommandFilter& wanted);

}  // namespace gtbench::cli
