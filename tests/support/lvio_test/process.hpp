#pragma once
// Running one of the project's executables from a test: started with its arguments (no shell, so paths need no
// quoting), optionally signalled while it runs, then waited for.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <string>
#include <vector>

extern char** environ;

namespace lvio::test {

// Starts args[0] with args[1..] and this process's environment; -1 when it cannot be started.
inline pid_t spawn(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  return posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) == 0 ? pid : -1;
}

// Waits for pid; its exit code, or -1 when it was killed by a signal or cannot be waited for.
inline int wait_exit_code(pid_t pid) {
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Runs args to its end; its exit code as wait_exit_code gives it.
inline int run(std::vector<std::string> args) { return wait_exit_code(spawn(std::move(args))); }

}  // namespace lvio::test
