#include "core/util/UserCache.hpp"

#include <pwd.h>
#include <unistd.h>

#include <cstdlib>
#include <system_error>

#include "core/util/Errors.hpp"

namespace riser {

namespace fs = std::filesystem;

namespace {
bool usable(const char* dir) { return dir != nullptr && dir[0] != '\0' && fs::path(dir).is_absolute(); }
}  // namespace

fs::path userCacheDir(const char* xdgCacheHome, const char* home) {
  if (usable(xdgCacheHome)) return fs::path(xdgCacheHome) / "riser";
  if (usable(home)) return fs::path(home) / ".cache" / "riser";
  throw SceneError("no per-user cache directory: neither XDG_CACHE_HOME nor HOME is set to an absolute path");
}

fs::path ensureUserCacheDir() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  const char* home = std::getenv("HOME");
  if (!usable(home)) {
    if (const passwd* pw = getpwuid(getuid()); pw != nullptr) home = pw->pw_dir;
  }
  fs::path dir = userCacheDir(xdg, home);
  const char* from = usable(xdg) ? "from XDG_CACHE_HOME" : "from HOME";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw SceneError(dir.string() + " (the per-user cache directory, " + from + "): cannot create it" +
                     (ec ? ": " + ec.message() : std::string(": not a directory")));
  return dir;
}

}  // namespace riser
