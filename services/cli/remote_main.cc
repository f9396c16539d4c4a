// gtbench-remote: the commands of `gtbench` that talk to a gtbenchd
// (benchmark, sequence, submit, submission, leaderboard, token). `gtbench`
// execs it for them, so that the offline client never initialises gRPC,
// OpenSSL or the protos; it is the same command line either way.
#include "services/cli/commands.h"
#include "services/cli/remote_commands.h"

int main(int argc, char** argv) {
  return gtbench::cli::RunCommandLine(argc, argv, gtbench::cli::AddRemoteCommands);
}
