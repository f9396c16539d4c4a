// Runs a body in a forked child process, for "another process" tests: the
// child shares nothing with this process but the files and URLs it names.
#pragma once

#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <functional>

namespace gtbench::testing {

// The child exits 0 when `body` returns true. Fork before this process
// starts any thread (a listener, a pool's): the child of a threaded
// process may inherit a lock another thread held and hang on it.
inline pid_t StartChild(const std::function<bool()>& body) {
  const pid_t pid = fork();
  // _exit: no gtest teardown, no atexit handlers over the parent's state.
  if (pid == 0) _exit(body() ? 0 : 1);
  return pid;
}

// The child's exit code (128 + the signal if one ended it; -1: the fork
// failed or the child is not ours).
inline int WaitChild(pid_t pid) {
  if (pid < 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace gtbench::testing
