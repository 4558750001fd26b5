// Progress lines of `riser study run`: off a terminal one newline-terminated line per event with
// counts that add up; on a terminal one line refreshed in place; and the closing hint that names
// the analysis command.
#include <gtest/gtest.h>

#include <regex>

#include "Support.hpp"

using namespace ens_test;

namespace {

struct Event {
  std::string kind, id;
  int done = 0, total = 0, failed = 0, running = 0;
};

// "[tiny] started ID: 0/4 done, 0 failed, 1 running, elapsed 0:00, left ?"
// "[tiny] done ID (0.41 s): 1/4 done, 0 failed, 1 running, elapsed 0:01, left ~0:01"
std::vector<Event> events(const std::string& out, const std::string& name) {
  static const std::regex re(
      R"(^\[([^\]]+)\] (started|done|failed) (\S+)(?: \([0-9.]+ s\))?: ([0-9]+)/([0-9]+) done, ([0-9]+) failed, )"
      R"(([0-9]+) running, elapsed [0-9:]+, left (\?|~?[0-9:]+)(; error: .*)?$)");
  std::vector<Event> ev;
  std::stringstream ss(out);
  std::string line;
  while (std::getline(ss, line)) {
    std::smatch m;
    if (line.rfind("[" + name + "] started ", 0) != 0 && line.rfind("[" + name + "] done ", 0) != 0 &&
        line.rfind("[" + name + "] failed ", 0) != 0)
      continue;
    EXPECT_TRUE(std::regex_match(line, m, re)) << "not an event line: " << line;
    if (m.empty()) continue;
    ev.push_back({m[2], m[3], std::stoi(m[4]), std::stoi(m[5]), std::stoi(m[6]), std::stoi(m[7])});
  }
  return ev;
}

}  // namespace

TEST(Progress, OffATerminalOneLinePerEventWithConsistentCounts) {
  Scratch s("progress");
  std::string spec = std::string(RISER_SOURCE_DIR) + "/studies/tiny.json";
  std::string res = s.path("res");
  auto r = sh(riser() + " study run " + q(spec) + " --results " + q(res) + " --jobs 2");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_EQ(r.out.find('\r'), std::string::npos) << "carriage return off a terminal:\n" << r.out;
  EXPECT_EQ(r.out.find('\033'), std::string::npos) << "terminal escape off a terminal:\n" << r.out;
  ASSERT_FALSE(r.out.empty());
  EXPECT_EQ(r.out.back(), '\n');

  auto ev = events(r.out, "tiny");
  ASSERT_EQ(ev.size(), 8u) << "4 starts and 4 finishes:\n" << r.out;
  int started = 0, finished = 0, maxRunning = 0;
  std::set<std::string> ids;
  for (auto& e : ev) {
    if (e.kind == "started") {
      ++started;
      EXPECT_TRUE(ids.insert(e.id).second) << e.id << " started twice";
    } else {
      ++finished;
      EXPECT_TRUE(ids.count(e.id)) << e.id << " finished before it started";
    }
    EXPECT_EQ(e.kind, e.kind == "failed" ? "failed" : e.kind);
    EXPECT_EQ(e.total, 4);
    EXPECT_EQ(e.failed, 0);
    EXPECT_EQ(e.done, finished) << "done count after " << e.kind << " " << e.id << ":\n" << r.out;
    EXPECT_EQ(e.running, started - finished) << "running count after " << e.kind << " " << e.id << ":\n" << r.out;
    EXPECT_LE(e.running, 2);
    maxRunning = std::max(maxRunning, e.running);
  }
  EXPECT_EQ(maxRunning, 2) << "two jobs never ran together:\n" << r.out;
  EXPECT_EQ(ev.back().kind, "done");
  EXPECT_EQ(ev.back().running, 0);

  // The closing hint: the analysis command as it can be pasted, and the make target.
  EXPECT_NE(r.out.find("next: " + std::string(RISER_BIN) + " analyze " + spec + " --results " + res), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("make -f Makefile.studies analyze STUDY=" + spec + " RESULTS=" + res), std::string::npos)
      << r.out;

  // Nothing to do: no event, and the hint again.
  auto again = sh(riser() + " study run " + q(spec) + " --results " + q(res) + " --jobs 2");
  ASSERT_EQ(again.rc, 0) << again.out;
  EXPECT_TRUE(events(again.out, "tiny").empty()) << again.out;
  EXPECT_NE(again.out.find(" analyze "), std::string::npos) << again.out;
  // --quiet: neither progress nor hint.
  auto quiet = sh(riser() + " study run " + q(spec) + " --results " + q(res) + " --quiet");
  EXPECT_EQ(quiet.rc, 0);
  EXPECT_EQ(quiet.out, "");
}

TEST(Progress, FailureIsOneEventLineWithTheError) {
  Scratch s("progress-fail");
  // The second point cannot converge its gas solve (as in run.cpp); the first one runs.
  json spec = tinySpec("pf", 0.02, {5.0}, 2);
  spec["set"]["gas.model"] = "simple";
  spec["points"] =
      json::array({{{"gas.tolerance", 1e-6}, {"gas.max_iterations", 200}, {"gas.max_unconverged_steps", 50}},
                   {{"gas.tolerance", 1e-300}, {"gas.max_iterations", 1}, {"gas.max_unconverged_steps", 0}}});
  std::string path = writeSpec(s, "pf.json", spec);
  auto r = sh(riser() + " study run " + q(path) + " --results " + q(s.path("res")) + " --jobs 2");
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_EQ(r.out.find('\r'), std::string::npos) << r.out;
  auto ev = events(r.out, "pf");
  ASSERT_EQ(ev.size(), 8u) << r.out;
  int failed = 0, finished = 0, started = 0;
  for (auto& e : ev) {
    failed += e.kind == "failed";
    finished += e.kind != "started";
    started += e.kind == "started";
    EXPECT_EQ(e.failed, failed) << r.out;
    EXPECT_EQ(e.done + e.failed, finished) << r.out;
    EXPECT_EQ(e.running, started - finished) << r.out;
  }
  EXPECT_EQ(failed, 2) << r.out;
  EXPECT_EQ(linesWith(r.out, "; error: riser run: exit status").size(), 2u) << r.out;
}

TEST(Progress, OnATerminalOneLineRefreshedInPlace) {
  if (sh("command -v script").rc != 0) GTEST_SKIP() << "script(1) (util-linux) is absent: no pseudo-terminal";
  Scratch s("progress-tty");
  std::string spec = writeSpec(s, "tt.json", tinySpec("tt", 0.02, {5.0, 8.0}, 2));
  std::string log = s.path("tty.log");
  // script runs the command on a pseudo-terminal and copies what it prints to the log.
  std::string cmd = riser() + " study run " + q(spec) + " --results " + q(s.path("res")) + " --jobs 2";
  auto r = sh("script -qec " + q(cmd) + " " + q(log) + " > /dev/null");
  ASSERT_EQ(r.rc, 0) << r.out;
  std::string out;
  {
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    out = ss.str();
  }
  EXPECT_TRUE(events(out, "tt").empty()) << "event lines on a terminal:\n" << out;
  EXPECT_NE(out.find("\r[tt] "), std::string::npos) << out;
  EXPECT_NE(out.find("[tt] 4/4 done, 0 failed, 0 running"), std::string::npos) << out;
  EXPECT_NE(out.find(" analyze "), std::string::npos) << out;
}
