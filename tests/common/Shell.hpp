#pragma once
// Test support shared by the tests that drive the riser binary through a shell: run a command
// line and capture what it printed.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace test_support {

struct Result {
  int rc = -1;
  std::string out;  // stdout and stderr together
};

//! Runs a shell command line, capturing stdout+stderr; rc is the exit status (128 + signal).
inline Result sh(const std::string& cmd) {
  Result r;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = ::pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return r;
}

//! Single-quotes a path for the shell.
inline std::string q(const std::string& s) { return "'" + s + "'"; }

}  // namespace test_support
