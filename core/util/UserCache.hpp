#pragma once
//! The per-user cache directory of riser (XDG Base Directory Specification): files that can be
//! made again at any time, such as the developed-flow checkpoint of `riser bench reference`.
#include <filesystem>
#include <string>

namespace riser {

//! `xdgCacheHome`/riser when it is set, non-empty and absolute (the specification ignores a
//! relative value), else `home`/.cache/riser. Either argument may be null. Throws SceneError when
//! neither gives an absolute directory. Pure: reads no environment, creates nothing.
std::filesystem::path userCacheDir(const char* xdgCacheHome, const char* home);

//! userCacheDir from $XDG_CACHE_HOME and $HOME (the password database when HOME is unset), created
//! with its parents if missing. Throws SceneError naming the directory and the variable it came
//! from when it cannot be created or is not a directory.
std::filesystem::path ensureUserCacheDir();

}  // namespace riser
