#pragma once
#include <string>

namespace riser::app {
//! File name of the default developed-flow checkpoint in the per-user cache (userCacheDir):
//! keyed by the program version, the checkpoint format (kCheckpointFormat: a cached checkpoint of
//! an older format is never offered to a riser that refuses it) and the hash of the developing
//! run's resolved scene.
inline std::string benchCheckpointName(const std::string& version, int checkpointFormat, const std::string& sceneHash) {
  return "bench-reference-" + version + "-ck" + std::to_string(checkpointFormat) + "-" + sceneHash + ".ckpt";
}
}  // namespace riser::app
