#pragma once
#include <string>

namespace riser::app {
//! `riser bench ...`; argv[0] is "bench".
int benchMain(int argc, char** argv);

//! File name of the default developed-flow checkpoint in the per-user cache (userCacheDir):
//! keyed by the program version and the hash of the developing run's resolved scene.
inline std::string benchCheckpointName(const std::string& version, const std::string& sceneHash) {
  return "bench-reference-" + version + "-" + sceneHash + ".ckpt";
}
}  // namespace riser::app
