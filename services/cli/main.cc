// gtbench: the command-line client. Offline scoring (`score`) and the calls
// to a gtbenchd. Exit codes: services/cli/exit_codes.h.
//
// `gtbench register ...` and `gtbench fuse ...` run the gtbench-register and
// gtbench-fuse binaries beside this one (as git runs git-<command>), and the
// commands that talk to a server run gtbench-remote, so this binary loads
// neither PCL, the smoother nor gRPC, and starts in a few ms.
#include <unistd.h>

#include <climits>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>


#include "services/cli/commands.h"
#include "services/cli/exit_codes.h"
#include "services/cli/remote_command_names.h"

namespace {

// Replaces this process with gtbench-<helper>, passing argv from `first` on;
// returns only on failure.
int RunHelperBinary(const std::string& helper, int first, int argc, char** argv) {
  char self[PATH_MAX] = {0};
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
  const std::filesystem::path dir =
      n > 0 ? std::filesystem::path(std::string(self, static_cast<size_t>(n))).parent_path()
            : std::filesystem::path(".");
  const std::string binary = (dir / ("gtbench-" + helper)).string();
  std::vector<char*> args;
  std::string argv0 = first == 2 ? "gtbench " + helper : "gtbench";
  args.push_back(argv0.data());
  for (int i = first; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  ::execv(binary.c_str(), args.data());
  std::cerr << "gtbench: cannot run " << binary << ": " << std::strerror(errno) << "\n";
  return gtbench::cli::kExitUsage;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && (std::strcmp(argv[1], "register") == 0 || std::strcmp(argv[1], "fuse") == 0)) {
    return RunHelperBinary(argv[1], 2, argc, argv);
  }
  // The offline cloud commands live in gtbench-register too (no PCL here);
  // it sees the command name as its first argument.
  if (argc >= 2 && (std::strcmp(argv[1], "cloud-stats") == 0 ||
                    std::strcmp(argv[1], "filter") == 0 || std::strcmp(argv[1], "assemble") == 0 ||
                    std::strcmp(argv[1], "reconstruct") == 0 ||
                    std::strcmp(argv[1], "control-points") == 0)) {
    return RunHelperBinary("register", 1, argc, argv);
  }
  const std::string_view command = gtbench::cli::SelectedCommand(argc, argv);
  if (gtbench::cli::IsRemoteCommand(command)) return RunHelperBinary("remote", 1, argc, argv);
  return gtbench::cli::RunCommandLine(argc, argv, gtbench::cli::AddRemoteCommandNames);
}
