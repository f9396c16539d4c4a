// gtbench-gateway as a child process of a test: started with a config,
// waited for or killed.
#pragma once

#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "tests/integration/harness.h"

namespace gtbench::testing {

class GatewayProcess {
 public:
  GatewayProcess(const std::filesystem::path& config, const std::filesystem::path& log,
                 bool once) {
    std::vector<std::string> argv = {(BinDir() / "gtbench-gateway").string(), "run", "--config",
                                     config.string(), "--progress-ms", "200"};
    if (once) argv.push_back("--once");
    pid_ = Spawn(argv, log, log, {});
  }
  ~GatewayProcess() { Kill(); }
  void Kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  // The exit code, or -1 when it did not exit within `limit`.
  int Wait(std::chrono::seconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return -1;
  }

 private:
  pid_t pid_ = -1;
};

}  // namespace gtbench::testing
