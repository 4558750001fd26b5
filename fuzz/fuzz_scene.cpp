// libFuzzer target: the scene loader (docs/HARDENING.md).
//
// The input is split at the first NUL byte (if any): the part before it is a scene document fed to
// parseJsonText + resolveScene + parseScene (what `riser run FILE.json` does); the part after it is
// a `--set` assignment applied with applyOverride and merged onto the resolved document (what
// `riser run ... --set key=value` does). Without a NUL, the override is derived from the document
// text itself (its first line, taken as `key=value`).
//
// Contract checked: every input either loads or throws riser::SceneError (exit 2 in the CLI);
// any other exception, a crash, or a sanitizer report is a finding. A scene that loads must be a
// fixed point of resolution (resolving its resolved document changes nothing, same sceneHash),
// and its derived quantities must be computable without undefined behaviour.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "core/scene/Scene.hpp"
#include "core/util/Errors.hpp"

namespace {

[[noreturn]] void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_scene: %s: %s\n", what, detail.c_str());
  std::abort();
}

void checkScene(const riser::Scene& s) {
  // Fixed point: the resolved document resolves to itself.
  nlohmann::json again = riser::resolveScene(s.resolved, "fuzz-again");
  if (again != s.resolved) finding("resolution is not idempotent", s.resolved.dump());
  if (riser::sceneHash(again) != riser::sceneHash(s.resolved)) finding("sceneHash unstable", s.resolved.dump());
  riser::Scene t = riser::parseScene(again);
  (void)t;
  // Derived quantities (UBSan checks the float->int conversions in stepCount).
  volatile double a = s.alpha();
  volatile double n = s.numberDensityPerSimulated();
  volatile long long k = s.stepCount();
  (void)a, (void)n, (void)k;
}

template <typename F>
void expectSceneErrorOrSuccess(const char* stage, const std::string& input, F&& f) {
  try {
    f();
  } catch (const riser::SceneError&) {
    // bad input, reported as such: fine
  } catch (const std::exception& e) {
    finding(stage, std::string("non-SceneError exception: ") + e.what() + " on input: " + input.substr(0, 200));
  }
}

const std::string& scratchFile() {
  static const std::string f =
      (std::filesystem::temp_directory_path() / ("riser-fuzz-scene-" + std::to_string(::getpid()) + ".json")).string();
  return f;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string all(reinterpret_cast<const char*>(data), size);
  std::string doc = all, assignment;
  if (auto nul = all.find('\0'); nul != std::string::npos) {
    doc = all.substr(0, nul);
    assignment = all.substr(nul + 1);
  } else {
    assignment = all.substr(0, all.find('\n'));
  }

  // 1. The document.
  nlohmann::json resolved;
  bool loaded = false;
  expectSceneErrorOrSuccess("document", doc, [&] {
    nlohmann::json user = riser::parseJsonText(doc, "fuzz.json");
    if (!user.is_object()) return;  // loadScene refuses non-objects itself
    resolved = riser::resolveScene(user, "fuzz.json");
    riser::Scene s = riser::parseScene(resolved);
    checkScene(s);
    loaded = true;
  });

  // 2. The override, through loadScene itself (the code path of `riser run SCENE --set A`): onto
  // the document when it loaded (written to a scratch file), else onto the built-in paper scene.
  expectSceneErrorOrSuccess("override", assignment, [&] {
    std::string base = "paper";
    if (loaded) {
      base = scratchFile();
      std::ofstream(base, std::ios::binary | std::ios::trunc) << doc;
    }
    riser::Scene s = riser::loadScene(base, {assignment});
    checkScene(s);
  });
  return 0;
}
