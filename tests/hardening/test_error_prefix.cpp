// Every command says who is speaking in one form: bad input to any `riser` command exits 2 with a
// first stderr line "riser COMMAND: ..." (riser::reportCommandError, app/cli.hpp's cliExit), never
// with the command named twice nor under another prefix ("error: ", "bad input: ").
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

struct Outcome {
  int status = -1;
  std::string err;
};

Outcome runRiser(const std::string& args) {
  const std::string errFile =
      (std::filesystem::temp_directory_path() / ("riser-prefix-" + std::to_string(::getpid()) + ".err")).string();
  const std::string cmd = std::string(RISER_BIN) + " " + args + " >/dev/null 2>" + errFile;
  const int rc = std::system(cmd.c_str());
  Outcome o;
  o.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::ifstream in(errFile);
  std::stringstream ss;
  ss << in.rdbuf();
  o.err = ss.str();
  std::filesystem::remove(errFile);
  return o;
}

}  // namespace

TEST(ErrorPrefix, BadInputToEveryCommandIsNamedByItsCommandOnce) {
  const std::string missing = "/nonexistent-riser-input.json";
  const struct {
    const char* command;
    std::string args;
  } cases[] = {
      {"riser run", "run no_such_scene --seed 1 --out /tmp/never-written.h5"},
      {"riser run", "run paper --seed 1"},  // a CLI11 parse error: --out is required
      {"riser validate", "validate " + missing},
      {"riser scene", "scene no_such_scene"},
      {"riser analyze", "analyze " + missing},
      {"riser threshold", "threshold " + missing + " table.csv"},
      {"riser study", "study plan " + missing},
      {"riser bench", "bench no_such_benchmark"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.args);
    const Outcome o = runRiser(c.args);
    EXPECT_EQ(o.status, 2) << o.err;
    std::string prefix = c.command;
    prefix += ": ";
    std::string twice = prefix;
    twice += prefix;
    EXPECT_EQ(o.err.rfind(prefix, 0), 0u) << o.err;
    EXPECT_EQ(o.err.find(twice), std::string::npos) << o.err;
    EXPECT_EQ(o.err.find("error: "), std::string::npos) << o.err;
    EXPECT_EQ(o.err.find("bad input: "), std::string::npos) << o.err;
  }
}
