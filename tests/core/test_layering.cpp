// The core's layering (core/Layering.cmake, run by the build before riser_core compiles): this
// tree passes it, and a copy with an include against the direction fails it, naming the file and
// the include. So the check that guards the build is itself checked.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>

#include "tests/core/support_run.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kCore = fs::path(RISER_SOURCE_DIR) / "core";

//! Runs the layering check on `core`; returns its exit status and output.
std::pair<int, std::string> check(const fs::path& core, const riser::test::TempDir& dir) {
  const std::string log = dir.file("layering.log");
  const std::string cmd = std::string("'") + RISER_CMAKE + "' -DCORE_DIR='" + core.string() + "' -P '" +
                          (kCore / "Layering.cmake").string() + "' >'" + log + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(log);
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, std::string(std::istreambuf_iterator<char>(in), {})};
}

//! A copy of core/ in dir with `line` added to the top of the file `rel` (relative to core/).
fs::path copyWith(const riser::test::TempDir& dir, const std::string& name, const std::string& rel,
                  const std::string& line) {
  const fs::path copy = fs::path(dir.file(name));
  fs::copy(kCore, copy, fs::copy_options::recursive);
  std::ifstream in(copy / rel);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  in.close();
  std::ofstream(copy / rel) << line << "\n" << text;
  return copy;
}

}  // namespace

TEST(Layering, TheCoreFollowsItsDirection) {
  riser::test::TempDir dir;
  const auto [rc, out] = check(kCore, dir);
  EXPECT_EQ(rc, 0) << out;
}

TEST(Layering, AnIncludeAgainstTheDirectionFailsNamingIt) {
  riser::test::TempDir dir;
  struct Wrong {
    const char* file;
    const char* include;
  };
  for (const Wrong& w : {Wrong{"dsmc/Ntc.cpp", "#include \"core/run/Simulation.hpp\""},
                         Wrong{"io/Output.hpp", "#include \"core/run/Runner.hpp\""},
                         Wrong{"scene/Scene.hpp", "#include \"core/gas/Simple.hpp\""},
                         Wrong{"particles/CellIndex.hpp", "#include \"core/dsmc/Collide.hpp\""},
                         Wrong{"physics/Drag.hpp", "#include \"core/scene/Scene.hpp\""}}) {
    SCOPED_TRACE(w.file);
    const fs::path copy = copyWith(dir, std::string("core-") + std::to_string(std::hash<std::string>{}(w.file)), w.file,
                                   w.include);
    const auto [rc, out] = check(copy, dir);
    EXPECT_NE(rc, 0) << out;
    EXPECT_NE(out.find(std::string("core/") + w.file + ": " + w.include), std::string::npos) << out;
  }
  // A new folder must get its line in the table before anything in it builds.
  const fs::path copy = copyWith(dir, "core-new-folder", "run/Simulation.hpp", "");
  fs::create_directories(copy / "extra");
  std::ofstream(copy / "extra" / "X.hpp") << "#pragma once\n";
  const auto [rc, out] = check(copy, dir);
  EXPECT_NE(rc, 0) << out;
  EXPECT_NE(out.find("core/extra/ has no line in core/Layering.cmake"), std::string::npos) << out;
}
