#include "support_run.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

namespace riser::test {

TempDir::TempDir() {
  std::random_device rd;
  path = std::filesystem::temp_directory_path() /
         ("riser-test-" + std::to_string(getpid()) + "-" + std::to_string(rd()));
  std::filesystem::create_directories(path);
}
TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path, ec);
}

Scene scene(const std::string& name, const std::vector<std::string>& sets) { return loadScene(name, sets); }

std::string runToFile(const TempDir& dir, const std::string& name, const Scene& s, std::uint64_t seed, RunOptions opt) {
  opt.out = dir.file(name);
  opt.progress = false;
  opt.handleSignals = false;
  RunResult r = runScene(s, seed, opt);
  EXPECT_EQ(r.status, RunResult::Status::Complete) << r.message;
  return opt.out;
}

int runCli(const std::string& args, std::string* stderrText) {
  TempDir tmp;
  std::string errFile = tmp.file("stderr.txt");
  std::string cmd = std::string(RISER_BIN) + " " + args + " >/dev/null 2>" + errFile;
  int rc = std::system(cmd.c_str());
  if (stderrText) {
    std::ifstream in(errFile);
    std::stringstream ss;
    ss << in.rdbuf();
    *stderrText = ss.str();
  }
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace riser::test
