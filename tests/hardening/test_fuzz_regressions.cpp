// Replays the fuzzers' committed inputs (fuzz/regressions: every finding so far; fuzz/corpus: the
// seed corpus) through the same harnesses, without libFuzzer, in the default suite. A finding
// aborts (the test crashes); in the asan preset UBSan checks them too. docs/HARDENING.md.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#define LLVMFuzzerTestOneInput fuzzSceneOneInput
#include "../../fuzz/fuzz_scene.cpp"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzzSpecOneInput
#include "../../fuzz/fuzz_spec.cpp"
#undef LLVMFuzzerTestOneInput

namespace {

std::vector<std::string> inputs(const std::string& dir, const std::string& prefix) {
  std::vector<std::string> out;
  for (auto& e : std::filesystem::directory_iterator(std::string(RISER_SOURCE_DIR) + "/" + dir))
    if (e.path().filename().string().rfind(prefix, 0) == 0) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

template <typename F>
int replay(const std::vector<std::string>& files, F&& one) {
  for (auto& f : files) {
    std::string b = bytes(f);
    SCOPED_TRACE(f);
    EXPECT_EQ(one(reinterpret_cast<const std::uint8_t*>(b.data()), b.size()), 0);
  }
  return static_cast<int>(files.size());
}

}  // namespace

TEST(FuzzRegressions, SceneFindingsAndCorpusLoadOrFailAsBadInput) {
  EXPECT_GE(replay(inputs("fuzz/regressions", "scene-"), fuzzSceneOneInput), 4);
  EXPECT_GE(replay(inputs("fuzz/corpus/scene", ""), fuzzSceneOneInput), 5);
  std::filesystem::remove(scratchFile());
}

TEST(FuzzRegressions, SpecFindingsAndCorpusLoadOrFailAsBadInput) {
  EXPECT_GE(replay(inputs("fuzz/regressions", "spec-"), fuzzSpecOneInput), 3);
  EXPECT_GE(replay(inputs("fuzz/corpus/spec", ""), fuzzSpecOneInput), 5);
  std::filesystem::remove_all(scratch());
}

// The harness itself is not vacuous: a loader that threw anything but SceneError would abort.
TEST(FuzzRegressions, HarnessAbortsOnANonSceneError) {
  EXPECT_DEATH(
      {
        expectSceneErrorOrSuccess("probe", "x", [] { throw std::runtime_error("not a SceneError"); });
      },
      "non-SceneError exception: not a SceneError");
}
