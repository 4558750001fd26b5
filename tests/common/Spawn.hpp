#pragma once
// Test support shared by the ensemble and hardening tests: start a program as a child process.
#include <sys/resource.h>
#include <sys/types.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <string>
#include <vector>

namespace test_support {

//! Starts argv (argv[0] a path) in the background with stdout and stderr to `log`; with
//! fileSizeLimit >= 0 (bytes) the child gets RLIMIT_FSIZE and ignores SIGXFSZ, so a write past
//! the limit fails with EFBIG as on a full disk. Returns the child's pid.
inline pid_t spawnLogged(const std::vector<std::string>& args, const std::string& log, long fileSizeLimit = -1) {
  pid_t pid = fork();
  if (pid == 0) {
    if (fileSizeLimit >= 0) {
      struct rlimit rl {};
      rl.rlim_cur = rl.rlim_max = static_cast<rlim_t>(fileSizeLimit);
      setrlimit(RLIMIT_FSIZE, &rl);
      std::signal(SIGXFSZ, SIG_IGN);
    }
    std::FILE* f = std::freopen(log.c_str(), "w", stderr);
    (void)f;
    dup2(2, 1);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

}  // namespace test_support
