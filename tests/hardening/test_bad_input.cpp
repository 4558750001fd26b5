// Bad input through the real CLI: study specs, scenes beyond the core's table
// (tests/core/test_scene_validation.cpp, 25 cases), unwritable and full output directories, and
// results directories holding foreign or corrupt HDF5 files. Every case: the exit status (2 for
// bad input, 1 for a runtime I/O fault), a message naming the path or key and what was expected,
// nothing written that looks complete, existing results untouched. docs/HARDENING.md lists them.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <functional>

#include "Hardening.hpp"

using namespace hard_test;

namespace {

int gCases = 0;  // cases run by this file (the count is checked at the end)

std::string spliced(std::string text, const std::string& key, const std::string& value) {
  for (std::size_t p; (p = text.find(key)) != std::string::npos;) text.replace(p, key.size(), value);
  return text;
}

// ---- study specs ---------------------------------------------------------------------------

struct BadSpec {
  const char* name;
  const char* json;      // spec file contents; {SCENE} is replaced by a path to a scene file
  const char* expected;  // substring the message must contain (the JSON path and what was expected)
};

const BadSpec kBadSpecs[] = {
    {"malformed JSON", R"({"name": "a", "scene": "paper",})", "malformed JSON: parse error at line 1"},
    {"truncated file", R"({"name": "a", "scene": "paper", "grid": {"gas.superficial_velocity": [4.0, 5)",
     "malformed JSON: parse error"},
    {"empty file", "", "malformed JSON"},
    // A key given twice: the last value would win silently (2 then 3 seeds ran 504 realizations).
    {"duplicated key", R"({"name": "a", "scene": "paper", "seeds": {"count": 2, "count": 3}})",
     "/seeds/count: the key is given twice in its object"},
    {"duplicated key in an array's object",
     R"({"name": "a", "scene": "paper", "points": [{"gas.superficial_velocity": 5}, {"x": 1, "x": 2}]})",
     "/points/1/x: the key is given twice in its object"},
    {"top level not an object", R"(["a", "paper"])", "/: expected a JSON object at the top level, got an array"},
    {"misspelled top-level key", R"({"name": "a", "scene": "paper", "seedz": {"count": 2}})",
     "/seedz: unknown key (did you mean 'seeds'?)"},
    {"misspelled grid key", R"({"name": "a", "scene": "paper", "grid": {"gas.superficial_velocty": [5.0]}})",
     "/grid/gas.superficial_velocty: 'gas.superficial_velocty' is not a scene key (did you mean "
     "'gas.superficial_velocity'?)"},
    {"grid refers to a non-existent key", R"({"name": "a", "scene": "paper", "grid": {"gas.colour": ["red"]}})",
     "/grid/gas.colour: 'gas.colour' is not a scene key"},
    {"grid key names a group", R"({"name": "a", "scene": "paper", "grid": {"gas": [5.0]}})",
     "/grid/gas: 'gas' is a group of scene keys, not a value"},
    {"empty grid list", R"({"name": "a", "scene": "paper", "grid": {"gas.superficial_velocity": []}})",
     "/grid/gas.superficial_velocity: expected a non-empty array of numbers, got []"},
    {"grid value not a list", R"({"name": "a", "scene": "paper", "grid": {"gas.superficial_velocity": 5.0}})",
     "/grid/gas.superficial_velocity: expected a non-empty array of numbers, got 5.0"},
    {"grid value of the wrong type", R"({"name": "a", "scene": "paper", "grid": {"gas.superficial_velocity": [4.0, "fast"]}})",
     "/grid/gas.superficial_velocity/1: expected a number, got \"fast\""},
    {"duplicated grid value (5 and 5.0)", R"({"name": "a", "scene": "paper", "grid": {"gas.superficial_velocity": [5, 6, 5.0]}})",
     "/grid/gas.superficial_velocity/2: duplicate value 5.0"},
    {"duplicated explicit points", R"({"name": "a", "scene": "paper", "points": [{"particles.restitution": 0.9}, {"particles.restitution": 0.90}]})",
     "point particles.restitution=0.9 appears twice"},
    {"points with different keys", R"({"name": "a", "scene": "paper", "points": [{"particles.restitution": 0.9}, {"particles.friction": 0.1}]})",
     "/points/1: expected the same keys as /points/0 (particles.restitution)"},
    {"empty points list", R"({"name": "a", "scene": "paper", "points": []})", "/points: expected a non-empty array"},
    {"grid value out of range", R"({"name": "a", "scene": "paper", "grid": {"particles.restitution": [0.9, 1.3]}})",
     "/grid/particles.restitution/1: expected a number in [0, 1], got 1.3"},
    {"seeds count 0", R"({"name": "a", "scene": "paper", "seeds": {"count": 0}})",
     "/seeds/count: expected an integer in [1, 1000000], got 0"},
    {"seeds count not an integer", R"({"name": "a", "scene": "paper", "seeds": {"count": 2.5}})",
     "/seeds/count: expected an integer in [1, 1000000], got 2.5"},
    {"seeds count a string", R"({"name": "a", "scene": "paper", "seeds": {"count": "3"}})",
     "/seeds/count: expected an integer in [1, 1000000], got \"3\""},
    {"seeds without count", R"({"name": "a", "scene": "paper", "seeds": {"root": 4}})", "/seeds/count: missing"},
    {"NaN literal", R"({"name": "a", "scene": "paper", "set": {"numerics.dt": NaN}})",
     "malformed JSON: parse error at line 1, column 56: syntax error while parsing value - invalid literal"},
    {"Infinity literal", R"({"name": "a", "scene": "paper", "set": {"run.t_end": Infinity}})",
     "malformed JSON: parse error at line 1"},
    {"number beyond double range (fuzz regression)", R"({"name": "a", "scene": "paper", "set": {"run.t_end": 1e999}})",
     "malformed JSON: number overflow parsing '1e999'; expected a finite number"},
    {"integer key given 1e300 (fuzz regression)", R"({"name": "a", "scene": "paper", "set": {"inlet.particles_per_step": 1e300}})",
     "/set/inlet.particles_per_step: expected an integer, got 1e+300"},
    {"integer array given 2^64-1 (fuzz regression)",
     R"({"name": "a", "scene": "paper", "grid": {"geometry.cells": [[18446744073709551615, 50]]}})",
     "/grid/geometry.cells/0: expected an array of 2 integers"},
    {"set value of the wrong type", R"({"name": "a", "scene": "paper", "set": {"run.t_end": "long"}})",
     "/set/run.t_end: expected a number, got \"long\""},
    {"name missing", R"({"scene": "paper"})", "/name: missing; expected the study name"},
    {"name with a path separator", R"({"name": "../a", "scene": "paper"})",
     "/name: expected a non-empty string of letters, digits"},
    {"scene missing", R"({"name": "a"})", "/scene: missing"},
    {"scene file does not exist", R"({"name": "a", "scene": "nosuch.json"})",
     "/scene: 'nosuch.json' is neither a built-in scene (paper, box, particle) nor a file"},
    {"scene file malformed", R"({"name": "a", "scene": "{SCENE}"})", "/scene: {SCENE}: malformed JSON"},
    {"inline scene with a misspelled key", R"({"name": "a", "scene": {"geometry": {"widht": 0.08}}})",
     "/scene: inline: /geometry/widht: unknown key (did you mean 'width'?)"},
    {"t_discard beyond run.t_end", R"({"name": "a", "scene": "paper", "set": {"run.t_end": 1.0}, "developed": {"t_discard": 2.0}})",
     "/developed/t_discard: expected less than run.t_end"},
    {"z_max beyond the channel", R"({"name": "a", "scene": "paper", "developed": {"z_max": 5.0}})",
     "/developed/z_max: expected at most geometry.height"},
    {"unknown inlet rule", R"({"name": "a", "scene": "paper", "rules": {"inlet_count": "papr"}})",
     "/rules/inlet_count: expected \"paper\", \"off\" or"},
};

}  // namespace

TEST(BadInput, StudySpecsExit2NamingThePathAndWriteNothing) {
  Scratch s("hard-spec");
  std::string badScene = s.path("bad-scene.json");
  writeFile(badScene, "{\"geometry\": ");
  // An existing results root with a previous study of the same name: it must stay as it is.
  std::string results = s.path("results");
  fs::create_directories(results + "/a/runs");
  writeFile(results + "/a/index.json", "{\"name\": \"a\", \"previous\": true}");
  writeFile(results + "/a/runs/0000000000000001.h5", "previous result");
  auto before = snapshot(results);
  int n = 0;
  for (const auto& b : kBadSpecs) {
    std::string spec = s.path("spec" + std::to_string(n) + ".json");
    writeFile(spec, spliced(b.json, "{SCENE}", badScene));
    std::string expected = spliced(b.expected, "{SCENE}", badScene);
    for (const char* cmd : {"plan", "run", "status", "makefile"}) {
      std::string extra = std::string(cmd) == "run" ? " --jobs 1" : "";
      auto r = sh(riser() + " study " + cmd + " " + q(spec) + " --results " + q(results) + extra);
      EXPECT_EQ(r.rc, 2) << b.name << " (study " << cmd << "): " << r.out;
      EXPECT_NE(r.out.find(spec + ": "), std::string::npos) << b.name << ": the message must name the spec: " << r.out;
      EXPECT_NE(r.out.find(expected), std::string::npos) << b.name << " (study " << cmd << "): message was: " << r.out;
      EXPECT_EQ(linesWith(r.out, "error").size() + linesWith(r.out, "riser study:").size() > 0, true) << r.out;
    }
    // `analyze` refuses it the same way.
    auto a = sh(riser() + " analyze " + q(spec) + " --results " + q(results));
    EXPECT_EQ(a.rc, 2) << b.name << " (analyze): " << a.out;
    EXPECT_EQ(snapshotDiff(before, snapshot(results)), "") << b.name << ": the results root changed";
    ++n;
  }
  gCases += n;
  EXPECT_GE(n, 30);
}

// An empty `grid` object is not an error: it is a study of one point (the base scene), the same
// as leaving `grid` out. Kept here so the choice is deliberate.
TEST(BadInput, EmptyGridObjectMeansOnePoint) {
  Scratch s("hard-grid");
  std::string spec = s.path("g.json");
  writeFile(spec, R"({"name": "g", "scene": "paper", "grid": {}, "seeds": {"count": 2}})");
  auto r = sh(riser() + " study plan " + q(spec) + " --json");
  ASSERT_EQ(r.rc, 0) << r.out;
  auto plan = json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(plan["realizations"].size(), 2u) << r.out;
}

// ---- scenes (cases the core's table does not have) ----------------------------------------

namespace {
struct BadScene {
  const char* name;
  const char* json;      // file contents; nullptr: the built-in paper scene
  const char* sets;      // extra CLI arguments
  const char* expected;  // substring of the message
};

const BadScene kBadScenes[] = {
    {"empty file", "", "", "malformed JSON: parse error at line 1, column 1"},
    {"duplicated key", "{\"gas\": {\"superficial_velocity\": 5, \"superficial_velocity\": 9}}", "",
     "/gas/superficial_velocity: the key is given twice in its object"},
    {"NaN literal", "{\"numerics\": {\"dt\": NaN}}", "", "malformed JSON: parse error at line 1, column 21: syntax error while parsing value - invalid literal"},
    {"Infinity literal", "{\"run\": {\"t_end\": Infinity}}", "", "malformed JSON: parse error at line 1"},
    {"-Infinity via --set", nullptr, "--set run.t_end=-Infinity", "/run/t_end: expected a number, got \"-Infinity\""},
    {"number beyond double range (fuzz regression)", "{\"particles\": {\"diameter\": 1e999}}", "",
     "malformed JSON: number overflow parsing '1e999'; expected a finite number"},
    {"invalid UTF-8 in --set (fuzz regression)", nullptr, "--set 'run.t_end=2\xff'", "/run/t_end: expected a number, got"},
    {"integer array given 1e300 (fuzz regression)", "{\"geometry\": {\"cells\": [1e300, 50]}}", "",
     "/geometry/cells/0: expected an integer, got 1e+300"},
    {"integer given 2^64-1 (fuzz regression)", "{\"gas\": {\"max_iterations\": 18446744073709551615}}", "",
     "/gas/max_iterations: expected an integer, got 18446744073709551615"},
    {"t_end of 1e300 steps (fuzz regression)", nullptr, "--set run.t_end=1e300",
     "/run/t_end: expected at most 1e12 steps of /numerics/dt"},
    {"zero cells", "{\"geometry\": {\"cells\": [0, 100]}}", "", "/geometry/cells/0: expected an integer in [1, 4096], got 0"},
    {"zero height", "{\"geometry\": {\"height\": 0}}", "", "/geometry/height: expected a positive number, got 0"},
    {"negative particle friction", "{\"particles\": {\"friction\": -0.28}}", "", "/particles/friction: expected a number >= 0"},
    {"wall restitution below 0", "{\"walls\": {\"restitution\": -0.1}}", "", "/walls/restitution: expected a number in [0, 1]"},
    {"zero particle density", "{\"particles\": {\"density\": 0.0}}", "", "/particles/density: expected a positive number"},
    {"null value", "{\"gas\": {\"density\": null}}", "", "/gas/density: expected a number, got null"},
    {"section given a value", "{\"inlet\": 25}", "", "/inlet: expected an object, got a number"},
    {"override of a section", nullptr, "--set inlet=25", "/inlet: expected an object"},
    {"override without '='", nullptr, "--set run.t_end", "--set run.t_end: expected key.path=value"},
    {"--out not .h5", nullptr, "", "--out {OUT}.txt: expected a file name ending in .h5"},
};
}  // namespace

TEST(BadInput, RunWithoutASeedIsExit2AndWritesNothing) {
  // The seed is half of what a realization is a function of: no silent default.
  Scratch s("hard-seed");
  const std::string out = s.path("r.h5");
  auto r = sh(riser() + " run paper --quiet --out " + q(out) + " --set run.t_end=0.01");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("--seed N is required"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".part"));
}

TEST(BadInput, ScenesExit2NamingThePathAndLeaveResultsUntouched) {
  Scratch s("hard-scene");
  std::string outDir = s.path("out");
  fs::create_directories(outDir);
  // A previous, complete result at the same --out path must survive every bad run.
  std::string out = outDir + "/r.h5";
  writeFile(out, "previous complete result");
  auto before = snapshot(outDir);
  int n = 0;
  for (const auto& b : kBadScenes) {
    std::string scene = "paper";
    if (b.json) {
      scene = s.path("scene" + std::to_string(n) + ".json");
      writeFile(scene, b.json);
    }
    std::string outArg = std::string(b.name) == "--out not .h5" ? out + ".txt" : out;
    std::string expected = spliced(b.expected, "{OUT}", out);
    auto r = sh(riser() + " run " + q(scene) + " --seed 1 --out " + q(outArg) + " " + b.sets);
    EXPECT_EQ(r.rc, 2) << b.name << ": " << r.out;
    EXPECT_NE(r.out.find(expected), std::string::npos) << b.name << ": message was: " << r.out;
    EXPECT_EQ(snapshotDiff(before, snapshot(outDir)), "") << b.name;
    if (std::string(b.name) != "--out not .h5") {
      auto v = sh(riser() + " validate " + q(scene) + " " + b.sets);
      EXPECT_EQ(v.rc, 2) << b.name << " (validate): " << v.out;
    }
    ++n;
  }
  gCases += n;
  EXPECT_GE(n, 15);
}

// ---- output directories and checkpoints (runtime I/O faults: exit 1) ------------------------

namespace {
const std::vector<std::string> kShortRun = {"--seed", "3", "--set", "run.t_end=0.2", "--set", "geometry.cells=[10,50]",
                                            "--quiet"};

std::vector<std::string> runArgs(const std::string& out, const std::vector<std::string>& more = kShortRun) {
  std::vector<std::string> a = {RISER_BIN, "run", "paper", "--out", out};
  a.insert(a.end(), more.begin(), more.end());
  return a;
}
}  // namespace

TEST(BadInput, OutputUnderAFileExits1NamingIt) {
  // Root ignores permission bits, so "cannot create" is a path under a regular file.
  Scratch s("hard-outfile");
  std::string file = s.path("plainfile");
  writeFile(file, "not a directory");
  std::string log = s.path("log");
  int rc = runWithLimits(runArgs(file + "/x.h5"), log);
  std::string msg = readFile(log);
  EXPECT_EQ(rc, 1) << msg;
  EXPECT_NE(msg.find(file), std::string::npos) << msg;
  EXPECT_NE(msg.find("output directory"), std::string::npos) << msg;
  EXPECT_EQ(readFile(file), "not a directory");
  // The same through /etc/passwd, as a user would type it.
  rc = runWithLimits(runArgs("/etc/passwd/x.h5"), log);
  EXPECT_EQ(rc, 1) << readFile(log);
  EXPECT_NE(readFile(log).find("/etc/passwd"), std::string::npos) << readFile(log);
  ++gCases;
}

TEST(BadInput, ReadOnlyOutputDirectoryExits1) {
  Scratch s("hard-ro");
  std::string dir = s.path("ro");
  std::unique_ptr<TmpfsMount> ro;
  if (::geteuid() == 0) {
    ro = std::make_unique<TmpfsMount>(dir, "ro,size=1m");
    if (!ro->ok()) GTEST_SKIP() << "running as root without CAP_SYS_ADMIN: no read-only mount possible, and root "
                                   "ignores permission bits (documented in docs/HARDENING.md)";
  } else {
    fs::create_directories(dir);
    fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
  }
  std::string log = s.path("log");
  int rc = runWithLimits(runArgs(dir + "/x.h5"), log);
  std::string msg = readFile(log);
  EXPECT_EQ(rc, 1) << msg;
  EXPECT_NE(msg.find(dir + "/x.h5"), std::string::npos) << msg;
  EXPECT_TRUE(fs::is_empty(dir));
  if (::geteuid() != 0) fs::permissions(dir, fs::perms::owner_all);
  ++gCases;
}

namespace {
// A run that fills the output file system: exit 1, never a FILE.h5, and a previous FILE.h5 at
// the same path untouched. `limitBytes` >= 0 uses RLIMIT_FSIZE instead of a mount.
void expectFullDiskFailsCleanly(const std::string& dir, long limitBytes, const std::string& what) {
  std::string out = dir + "/x.h5", log = dir + "/../log-" + what;
  int rc = runWithLimits(runArgs(out), log, limitBytes);
  std::string msg = readFile(log);
  EXPECT_EQ(rc, 1) << what << ": " << msg;
  EXPECT_FALSE(fs::exists(out)) << what << ": a full disk must never leave a FILE.h5";
  EXPECT_NE(msg.find(out), std::string::npos) << what << ": the message must name the file: " << msg;
  if (fs::exists(out + ".failed")) {
    EXPECT_EQ(h5Status(out + ".failed"), "failed") << what;
  }
}
}  // namespace

TEST(BadInput, FullFileSystemExits1WithoutAFinishedFile) {
  Scratch s("hard-full");
  // 1. RLIMIT_FSIZE: writes past 64 KiB fail with EFBIG, as on a full disk (works unprivileged).
  std::string d1 = s.path("fsize");
  fs::create_directories(d1);
  expectFullDiskFailsCleanly(d1, 64 * 1024, "RLIMIT_FSIZE 64k");
  // 2. A real full file system: a 64 KiB tmpfs (root with CAP_SYS_ADMIN only).
  TmpfsMount full(s.path("tmpfs"), "size=64k");
  if (full.ok()) {
    expectFullDiskFailsCleanly(full.dir, -1, "tmpfs 64k");
  } else {
    std::fprintf(stderr, "note: no tmpfs mount possible here; the full-disk case ran with RLIMIT_FSIZE only\n");
  }
  ++gCases;
}

TEST(BadInput, PreviousResultSurvivesAFailedRerun) {
  // A complete FILE.h5, then a second run to the same path that fails (full disk): the first
  // result is still there, byte for byte.
  Scratch s("hard-keep");
  std::string out = s.path("x.h5");
  ASSERT_EQ(runWithLimits(runArgs(out), s.path("log1")), 0) << readFile(s.path("log1"));
  std::string first = readFile(out);
  ASSERT_EQ(h5Status(out), "complete");
  int rc = runWithLimits(runArgs(out, {"--seed", "4", "--set", "run.t_end=0.2", "--set", "geometry.cells=[10,50]", "--quiet"}),
                         s.path("log2"), static_cast<long>(first.size() / 4));
  EXPECT_EQ(rc, 1) << readFile(s.path("log2"));
  EXPECT_EQ(readFile(out), first);
  ++gCases;
}

TEST(BadInput, ResumeFromAForeignOrCorruptFileExits1NamingIt) {
  Scratch s("hard-resume");
  std::string notH5 = s.path("scene.json"), garbage = s.path("garbage.ckpt"), result = s.path("result.h5");
  writeFile(notH5, "{}");
  std::string bytes(4096, '\0');
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>((i * 2654435761u) >> 13);
  writeFile(garbage, bytes);
  // A complete result is not a checkpoint either (bad input: exit 2).
  ASSERT_EQ(runWithLimits(runArgs(result), s.path("log0")), 0);
  struct C {
    std::string file;
    int rc;
    std::string expected;
  } cases[] = {{notH5, 1, notH5 + ": not a readable HDF5 file"},
               {garbage, 1, garbage + ": not a readable HDF5 file"},
               {result, 2, result + ": not a riser checkpoint"},
               {s.path("missing.ckpt"), 1, s.path("missing.ckpt")}};
  for (auto& c : cases) {
    std::string out = s.path("resumed.h5");
    auto r = sh(riser() + " run --resume " + q(c.file) + " --out " + q(out));
    EXPECT_EQ(r.rc, c.rc) << c.file << ": " << r.out;
    EXPECT_NE(r.out.find(c.expected), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_FALSE(fs::exists(out + ".part"));
    ++gCases;
  }
}

// ---- results directories with foreign or corrupt HDF5 files --------------------------------

namespace {
json tinyStudy(const std::string& name, double restitution) {
  json spec = tinySpec(name, 0.1, {5.0}, 3, 7);
  spec["set"]["particles.restitution"] = restitution;
  return spec;
}

json statusJson(const std::string& spec, const std::string& results) {
  auto r = sh(riser() + " study status " + q(spec) + " --results " + q(results) + " --json 2>/dev/null");
  EXPECT_EQ(r.rc, 0) << r.out;
  try {
    return json::parse(r.out);
  } catch (...) {
    ADD_FAILURE() << "status --json is not JSON: " << r.out;
    return json::object();
  }
}

std::string statusOf(const json& st, const std::string& id) {
  for (auto& r : st["realizations"])
    if (r["id"] == id) return r["status"];
  return "?";
}

// analyze: exit 0, the realization `id` is not included, and the report lists it naming the file.
void expectAnalysisLists(const std::string& spec, const std::string& results, const std::string& study,
                         const std::string& id, const std::string& reason, int included) {
  auto a = sh(riser() + " analyze " + q(spec) + " --results " + q(results));
  ASSERT_EQ(a.rc, 0) << a.out;
  json rep = readJson(results + "/" + study + "/report/report.json");
  ASSERT_TRUE(rep.is_object()) << a.out;
  EXPECT_EQ(rep["counts"]["included"], included) << rep["counts"].dump();
  bool listed = false;
  for (const char* list : {"excluded", "not_done", "failed"})
    for (auto& e : rep[list])
      if (e.value("id", "") == id) {
        listed = true;
        if (std::string(list) == "excluded") {
          EXPECT_NE(e["reason"].get<std::string>().find("runs/" + id + ".h5"), std::string::npos) << e.dump();
          EXPECT_NE(e["reason"].get<std::string>().find(reason), std::string::npos) << e.dump();
        }
      }
  EXPECT_TRUE(listed) << id << " is neither excluded nor listed as not done: " << rep["counts"].dump();
  std::string md = readFile(results + "/" + study + "/report/report.md");
  EXPECT_NE(md.find(id), std::string::npos) << "report.md does not list " << id;
}
}  // namespace

TEST(BadInput, ResultsWithForeignOrCorruptFilesAreReportedNotCounted) {
  Scratch s("hard-results");
  std::string spec = writeSpec(s, "t.json", tinyStudy("t", 0.94));
  std::string other = writeSpec(s, "o.json", tinyStudy("o", 0.5));
  std::string clean = s.path("clean");
  ASSERT_EQ(sh(riser() + " study run " + q(spec) + " --results " + q(clean) + " --jobs 1").rc, 0);
  ASSERT_EQ(sh(riser() + " study run " + q(other) + " --results " + q(s.path("other")) + " --jobs 1").rc, 0);
  json idx = readJson(clean + "/t/index.json");
  ASSERT_EQ(idx["realizations"].size(), 3u);
  std::vector<std::string> ids;
  for (auto& r : idx["realizations"]) ids.push_back(r["id"]);
  json oidx = readJson(s.path("other") + "/o/index.json");
  std::string foreignFile = s.path("other") + "/o/" + oidx["realizations"][0]["path"].get<std::string>();

  auto copyOf = [&](const std::string& name) {
    std::string dir = s.path(name);
    fs::copy(clean, dir, fs::copy_options::recursive);
    return dir;
  };
  auto h5 = [&](const std::string& dir, const std::string& id) { return dir + "/t/runs/" + id + ".h5"; };

  {  // 1. A truncated result: not done for status, listed by analysis, rerun restores it exactly.
    std::string dir = copyOf("truncated");
    std::string full = readFile(h5(dir, ids[0]));
    writeFile(h5(dir, ids[0]), full.substr(0, full.size() / 3));
    json st = statusJson(spec, dir);
    EXPECT_EQ(statusOf(st, ids[0]), "missing");
    EXPECT_EQ(st["counts"]["done"], 2);
    expectAnalysisLists(spec, dir, "t", ids[0], "", 2);
    std::string keep1 = readFile(h5(dir, ids[1])), keep2 = readFile(h5(dir, ids[2]));
    auto rr = sh(riser() + " study run " + q(spec) + " --results " + q(dir) + " --jobs 1");
    EXPECT_EQ(rr.rc, 0) << rr.out;
    EXPECT_NE(rr.out.find("running 1 of 3"), std::string::npos) << rr.out;
    EXPECT_EQ(compareDatasets(h5(dir, ids[0]), h5(clean, ids[0])), "");
    EXPECT_EQ(readFile(h5(dir, ids[1])), keep1);  // the good results were not touched
    EXPECT_EQ(readFile(h5(dir, ids[2])), keep2);
    ++gCases;
  }
  {  // 2. Another study's realization copied in its place.
    std::string dir = copyOf("foreign");
    fs::copy_file(foreignFile, h5(dir, ids[1]), fs::copy_options::overwrite_existing);
    json st = statusJson(spec, dir);
    EXPECT_NE(statusOf(st, ids[1]), "done") << st.dump();
    expectAnalysisLists(spec, dir, "t", ids[1], "differs from the index", 2);
    ++gCases;
  }
  {  // 3. The same, with its record edited to the foreign file's size (so no size check can see it).
    std::string dir = copyOf("foreign-record");
    fs::copy_file(foreignFile, h5(dir, ids[1]), fs::copy_options::overwrite_existing);
    json rec = readJson(dir + "/t/runs/" + ids[1] + ".json");
    rec["h5_size"] = static_cast<std::int64_t>(fs::file_size(h5(dir, ids[1])));
    writeFile(dir + "/t/runs/" + ids[1] + ".json", rec.dump());
    // status opens the file: another study's scene_hash, so not done, and the reason names it.
    json st = statusJson(spec, dir);
    EXPECT_EQ(statusOf(st, ids[1]), "missing") << st.dump();
    EXPECT_EQ(st["counts"]["done"], 2) << st.dump();
    for (auto& r : st["realizations"])
      if (r["id"] == ids[1]) {
        EXPECT_NE(r.value("rejected", "").find(h5(dir, ids[1]) + ": scene_hash "), std::string::npos) << r.dump();
        EXPECT_NE(r.value("rejected", "").find("differs from the planned"), std::string::npos) << r.dump();
      }
    expectAnalysisLists(spec, dir, "t", ids[1], "scene_hash", 2);
    ++gCases;
  }
  {  // 4. Garbage of exactly the file's size (bit rot, a bad copy): analysis excludes it by name.
    std::string dir = copyOf("garbage");
    auto size = fs::file_size(h5(dir, ids[2]));
    std::string bytes(size, '\0');
    for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>((i * 2654435761u) >> 11);
    writeFile(h5(dir, ids[2]), bytes);
    expectAnalysisLists(spec, dir, "t", ids[2], "not a readable HDF5 file", 2);
    ++gCases;
  }
  {  // 5. A stray foreign HDF5 file in runs/ that is no realization of the plan: ignored, kept.
    std::string dir = copyOf("stray");
    std::string stray = dir + "/t/runs/ffffffffffffffff.h5";
    fs::copy_file(foreignFile, stray);
    json st = statusJson(spec, dir);
    EXPECT_EQ(st["counts"]["done"], 3);
    EXPECT_EQ(st["realizations"].size(), 3u);
    auto a = sh(riser() + " analyze " + q(spec) + " --results " + q(dir));
    EXPECT_EQ(a.rc, 0) << a.out;
    EXPECT_EQ(readJson(dir + "/t/report/report.json")["counts"]["included"], 3);
    EXPECT_EQ(sh(riser() + " study run " + q(spec) + " --results " + q(dir) + " --jobs 1").rc, 0);
    EXPECT_EQ(readFile(stray), readFile(foreignFile));
    ++gCases;
  }
  {  // 6. An index.json that is not JSON: status rebuilds it from the records, analysis works.
    std::string dir = copyOf("index");
    writeFile(dir + "/t/index.json", "{\"name\": \"t\", \"realizations\": [");
    json st = statusJson(spec, dir);
    EXPECT_EQ(st["counts"]["done"], 3) << st.dump();
    auto a = sh(riser() + " analyze " + q(spec) + " --results " + q(dir));
    EXPECT_TRUE(a.rc == 0 || a.rc == 1 || a.rc == 2) << a.out;  // never a crash
    if (a.rc != 0) {
      EXPECT_NE(a.out.find("index.json"), std::string::npos) << a.out;
    }
    ++gCases;
  }
}

// `study status` opens every file its record calls done (ensemble/Results.cpp, scanOne ->
// checkResultFile): garbage of exactly the verified size, a checkpoint, or a complete result of
// another seed of the same scene (same size class, right scene_hash) is not done; the status
// output names the file and why; a rerun says what it does with it (moves it aside to
// runs/<id>.h5.rejected, kept byte for byte) and reruns exactly that realization.
TEST(BadInput, StatusDoesNotCountSameSizeGarbage) {
  Scratch s("hard-status");
  std::string spec = writeSpec(s, "t.json", tinyStudy("t", 0.94));
  std::string clean = s.path("clean");
  ASSERT_EQ(sh(riser() + " study run " + q(spec) + " --results " + q(clean) + " --jobs 1").rc, 0);
  json idx = readJson(clean + "/t/index.json");
  ASSERT_EQ(idx["realizations"].size(), 3u);
  std::vector<std::string> ids;
  for (auto& r : idx["realizations"]) ids.push_back(r["id"]);
  auto h5 = [&](const std::string& dir, const std::string& id) { return dir + "/t/runs/" + id + ".h5"; };
  auto recordOf = [&](const std::string& dir, const std::string& id) { return dir + "/t/runs/" + id + ".json"; };

  struct Damage {
    const char* name;
    const char* reason;  // in the status line and the rerun's message, after the file name
    std::function<void(const std::string& dir)> apply;
  };
  const Damage damages[] = {
      {"garbage of the same size", "not a readable HDF5 file",
       [&](const std::string& dir) { writeFile(h5(dir, ids[0]), std::string(fs::file_size(h5(dir, ids[0])), 'x')); }},
      {"another seed's complete result, record size edited", "seed ",
       [&](const std::string& dir) {
         fs::copy_file(h5(dir, ids[1]), h5(dir, ids[0]), fs::copy_options::overwrite_existing);
         json rec = readJson(recordOf(dir, ids[0]));
         rec["h5_size"] = static_cast<std::int64_t>(fs::file_size(h5(dir, ids[0])));
         writeFile(recordOf(dir, ids[0]), rec.dump());
       }},
      {"a result still marked running (a .part renamed by hand), record size edited", "status = 'running'",
       [&](const std::string& dir) {
         // Rewrite the status attribute in place with the HDF5 API (the file stays HDF5).
         H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
         hid_t f = H5Fopen(h5(dir, ids[0]).c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
         ASSERT_GE(f, 0);
         H5Adelete(f, "status");
         hid_t t = H5Tcopy(H5T_C_S1);
         H5Tset_size(t, 8);  // "running" and its terminator
         hid_t sp = H5Screate(H5S_SCALAR);
         hid_t a = H5Acreate2(f, "status", t, sp, H5P_DEFAULT, H5P_DEFAULT);
         H5Awrite(a, t, "running");
         H5Aclose(a), H5Sclose(sp), H5Tclose(t), H5Fclose(f);
         json rec = readJson(recordOf(dir, ids[0]));
         rec["h5_size"] = static_cast<std::int64_t>(fs::file_size(h5(dir, ids[0])));
         writeFile(recordOf(dir, ids[0]), rec.dump());
       }},
  };
  int k = 0;
  for (const auto& d : damages) {
    std::string dir = s.path("damaged" + std::to_string(k++));
    fs::copy(clean, dir, fs::copy_options::recursive);
    d.apply(dir);
    std::string bad = readFile(h5(dir, ids[0]));
    std::string keep1 = readFile(h5(dir, ids[1])), keep2 = readFile(h5(dir, ids[2]));

    json st = statusJson(spec, dir);
    EXPECT_EQ(statusOf(st, ids[0]), "missing") << d.name << ": " << st.dump();
    EXPECT_EQ(st["counts"]["done"], 2) << d.name;
    // The text output names the file and the reason.
    auto text = sh(riser() + " study status " + q(spec) + " --results " + q(dir));
    EXPECT_EQ(text.rc, 0) << text.out;
    auto lines = linesWith(text.out, "rejected " + ids[0]);
    ASSERT_EQ(lines.size(), 1u) << d.name << ": " << text.out;
    EXPECT_NE(lines[0].find(h5(dir, ids[0]) + ": "), std::string::npos) << lines[0];
    EXPECT_NE(lines[0].find(d.reason), std::string::npos) << d.name << ": " << lines[0];
    EXPECT_NE(text.out.find("missing 1 (1 with a rejected file"), std::string::npos) << text.out;

    // A rerun says what it does with the file, keeps it aside, and runs exactly that one.
    auto rr = sh(riser() + " study run " + q(spec) + " --results " + q(dir) + " --jobs 1");
    EXPECT_EQ(rr.rc, 0) << rr.out;
    EXPECT_NE(rr.out.find("running 1 of 3"), std::string::npos) << rr.out;
    auto said = linesWith(rr.out, "moved to " + h5(dir, ids[0]) + ".rejected");
    ASSERT_EQ(said.size(), 1u) << d.name << ": " << rr.out;
    EXPECT_NE(said[0].find(d.reason), std::string::npos) << said[0];
    EXPECT_EQ(readFile(h5(dir, ids[0]) + ".rejected"), bad) << d.name;
    EXPECT_EQ(compareDatasets(h5(dir, ids[0]), h5(clean, ids[0])), "") << d.name;
    EXPECT_EQ(readFile(h5(dir, ids[1])), keep1) << d.name;
    EXPECT_EQ(readFile(h5(dir, ids[2])), keep2) << d.name;
    json after = statusJson(spec, dir);
    EXPECT_EQ(after["counts"]["done"], 3) << d.name << ": " << after.dump();
    ++gCases;
  }
}

// ---- files that are not regular files, or too large (core/util/TextFile.cpp) ----------------

TEST(BadInput, DeviceFifoOrHugeFileAsSceneOrSpecExit2NamingIt) {
  Scratch s("hard-textfile");
  std::string fifo = s.path("fifo.json"), huge = s.path("huge.json");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  {  // 17 MiB: a sparse file over the 16 MiB bound (a valid JSON prefix, then NULs).
    writeFile(huge, "{\"run\": {\"t_end\": 1.0}}");
    fs::resize_file(huge, std::uintmax_t{17} << 20);
  }
  std::string results = s.path("results"), outDir = s.path("out");
  fs::create_directories(results + "/z/runs");
  writeFile(results + "/z/index.json", "{\"name\": \"z\", \"previous\": true}");
  fs::create_directories(outDir);
  writeFile(outDir + "/r.h5", "previous complete result");
  auto beforeResults = snapshot(results), beforeOut = snapshot(outDir);
  // `timeout`: without the check, /dev/zero is read until memory runs out and a FIFO blocks.
  const std::string t = "timeout 60 ";
  struct File {
    std::string path, got;
  } files[] = {{"/dev/zero", "got a character device"}, {fifo, "got a FIFO"}, {huge, "got 17825792 bytes"}};
  for (auto& f : files) {
    const std::string expected = f.path + ": expected a regular file";
    // As a scene: run and validate.
    auto r = sh(t + riser() + " run " + q(f.path) + " --seed 1 --out " + q(outDir + "/r.h5"));
    EXPECT_EQ(r.rc, 2) << f.path << " (run): " << r.out;
    EXPECT_NE(r.out.find(expected + " (scene) of at most 16 MiB, " + f.got), std::string::npos) << r.out;
    auto v = sh(t + riser() + " validate " + q(f.path));
    EXPECT_EQ(v.rc, 2) << f.path << " (validate): " << v.out;
    EXPECT_NE(v.out.find(expected), std::string::npos) << v.out;
    // As a study spec: every study command, and analyze.
    for (const char* cmd : {"plan", "run", "status", "makefile"}) {
      auto c = sh(t + riser() + " study " + cmd + " " + q(f.path) + " --results " + q(results));
      EXPECT_EQ(c.rc, 2) << f.path << " (study " << cmd << "): " << c.out;
      EXPECT_NE(c.out.find(expected + " (study spec) of at most 16 MiB, " + f.got), std::string::npos) << c.out;
    }
    auto a = sh(t + riser() + " analyze " + q(f.path) + " --results " + q(results));
    EXPECT_EQ(a.rc, 2) << f.path << " (analyze): " << a.out;
    EXPECT_NE(a.out.find(expected), std::string::npos) << a.out;
    // As the scene of a spec: the message names the spec, /scene and the file.
    std::string spec = s.path("spec-scene.json");
    writeFile(spec, json{{"name", "z"}, {"scene", f.path}}.dump());
    auto p = sh(t + riser() + " study plan " + q(spec) + " --results " + q(results));
    EXPECT_EQ(p.rc, 2) << f.path << " (spec scene): " << p.out;
    EXPECT_NE(p.out.find(spec + ": /scene: " + expected + " (scene)"), std::string::npos) << p.out;
    EXPECT_EQ(snapshotDiff(beforeResults, snapshot(results)), "") << f.path;
    EXPECT_EQ(snapshotDiff(beforeOut, snapshot(outDir)), "") << f.path;
    ++gCases;
  }
}

// ---- plans too large to expand (ensemble/Spec.cpp, kMaxPoints / kMaxRealizations) -----------

TEST(BadInput, AbsurdPlanSizeIsRefusedAtPlanTime) {
  Scratch s("hard-plansize");
  auto values = [](int n, double from, double step) {
    json a = json::array();
    for (int i = 0; i < n; ++i) a.push_back(from + i * step);
    return a;
  };
  json grid = {{"name", "big"}, {"scene", "paper"}};
  grid["grid"]["gas.superficial_velocity"] = values(1000, 4.0, 0.001);
  grid["grid"]["particles.restitution"] = values(1000, 0.0, 0.001);
  grid["grid"]["particles.friction"] = values(1000, 0.0, 0.001);  // 10^9 points
  json seeds = {{"name", "big"}, {"scene", "paper"}, {"seeds", {{"count", 1000000}}}};
  seeds["grid"]["gas.superficial_velocity"] = values(2, 4.0, 1.0);  // 2 x 10^6 realizations
  json points = {{"name", "big"}, {"scene", "paper"}};
  points["grid"]["gas.superficial_velocity"] = values(200, 4.0, 0.01);
  for (int i = 0; i < 200; ++i) points["points"].push_back({{"particles.restitution", i * 0.001}});  // 40000 points
  json list = {{"name", "big"}, {"scene", "paper"}};
  list["grid"]["gas.superficial_velocity"] = values(30000, 4.0, 0.0001);  // one list longer than the bound
  struct C {
    json spec;
    std::string expected;
  } cases[] = {
      {grid, ": /grid: expected at most 20000 points and 1000000 realizations in one study (docs/ENSEMBLE.md; split it "
             "into several studies), got 1000 x 1000 x 1000 grid values = 1000000000 points"},
      {seeds, ": /seeds/count: expected at most 20000 points and 1000000 realizations in one study (docs/ENSEMBLE.md; "
              "split it into several studies), got 2 points x 1000000 seeds = 2000000 realizations"},
      {points, ": /points: expected at most 20000 points and 1000000 realizations in one study (docs/ENSEMBLE.md; "
               "split it into several studies), got 200 grid values x 200 explicit points = 40000 points"},
      {list, ": /grid/gas.superficial_velocity: expected at most 20000 values (points in one study), got 30000"},
  };
  std::string results = s.path("results");
  int n = 0;
  for (auto& c : cases) {
    std::string spec = writeSpec(s, "big" + std::to_string(n++) + ".json", c.spec);
    for (const char* cmd : {"plan", "run", "status", "makefile"}) {
      // `timeout`: without the bound, 10^9 points are expanded (~11 KB each) until memory runs out.
      auto r = sh("timeout 60 " + riser() + " study " + cmd + " " + q(spec) + " --results " + q(results));
      EXPECT_EQ(r.rc, 2) << cmd << ": " << r.out.substr(0, 2000);
      EXPECT_NE(r.out.find(spec + c.expected), std::string::npos) << cmd << ": " << r.out.substr(0, 2000);
    }
    EXPECT_FALSE(fs::exists(results)) << spec;
    ++gCases;
  }
  // At the bound itself the plan is made: 20000 points x 1 seed (a few seconds, ~250 MB).
  json edge = {{"name", "edge"}, {"scene", "paper"}};
  edge["grid"]["gas.superficial_velocity"] = values(100, 4.0, 0.01);
  edge["grid"]["particles.restitution"] = values(200, 0.0, 0.001);
  std::string spec = writeSpec(s, "edge.json", edge);
  // Generous limit: a few seconds in a release build, over two minutes under ASan.
  auto r = sh("timeout 900 " + riser() + " study plan " + q(spec) + " | head -1");
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("study edge: 20000 points x 1 seed = 20000 realizations"), std::string::npos) << r.out;
}

TEST(BadInput, ZzTotalCaseCount) {
  // This file's cases plus the core's 25-case scene table (tests/core/test_scene_validation.cpp).
  // Meaningful only when the whole file ran (ctest runs each test alone: then it is skipped).
  if (gCases == 0) GTEST_SKIP() << "run the whole executable to count";
  EXPECT_GE(gCases + 25, 40) << gCases;
  std::printf("hardening bad-input cases in this file: %d (+25 in the core's table)\n", gCases);
}
