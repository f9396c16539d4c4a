// The top-level commands that talk to a gtbenchd, by name and one-line help.
// The `gtbench` binary lists them in its --help and hands them to
// `gtbench-remote` (as it hands `register` to `gtbench-register`), so that
// starting it for --help or an offline `score` initialises none of gRPC,
// OpenSSL or the protos.
#pragma once

#include <string_view>

namespace gtbench::cli {

struct RemoteCommandName {
  const char* name;
  const char* help;
};

inline constexpr RemoteCommandName kRemoteCommandNames[] = {
    {"benchmark", "create, inspect, close and open benchmarks"},
    {"sequence", "ground-truth sequences"},
    {"submit", "submit a method's trajectories to a benchmark"},
    {"submission", "inspect submissions"},
    {"leaderboard", "a benchmark's ranking"},
    {"token", "access tokens"},
    {"dataset", "datasets of acquisition streams"},
    {"stream", "a dataset's streams"},
    {"acquisitions", "a stream's acquisitions"},
    {"cloud", "export stored point clouds"},
    {"import", "import scans, trajectories, RAWSEEDS GT, ROS 2 bags"},
    {"fusion", "fuse a dataset's streams into a new GT version, on the server"},
    {"registration", "register a pair, or a dataset's scan sequence, on the server"},
    {"operation", "long jobs on the server: get, list, wait for, cancel"},
};

inline bool IsRemoteCommand(std::string_view name) {
  for (const auto& command : kRemoteCommandNames) {
    if (name == command.name) return true;
  }
  return false;
}

}  // namespace gtbench::cli
