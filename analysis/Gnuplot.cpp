#include "analysis/Gnuplot.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

extern char** environ;

namespace riser::analysis {

namespace {

std::string findOnPath(const std::string& name) {
  const char* p = std::getenv("PATH");
  std::stringstream ss(p ? p : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    std::string c = (dir.empty() ? "." : dir) + "/" + name;
    if (access(c.c_str(), X_OK) == 0) return c;
  }
  return "";
}

int spawnWait(const std::string& exe, const std::vector<std::string>& args, const std::string& logPath) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(exe.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, logPath.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, logPath.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  pid_t pid = 0;
  int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

Gnuplot Gnuplot::locate() {
  Gnuplot g;
  const char* env = std::getenv("RISER_GNUPLOT");
  std::string exe;
  if (env) {
    exe = env;
    if (exe.empty() || access(exe.c_str(), X_OK) != 0) {
      g.why_ = "gnuplot not found (RISER_GNUPLOT='" + exe + "' is not executable)";
      return g;
    }
  } else {
    exe = findOnPath("gnuplot");
    if (exe.empty()) {
      g.why_ = "gnuplot not found on PATH (install gnuplot-nox)";
      return g;
    }
  }
  // Probe the terminals with a throw-away plot.
  auto dir = std::filesystem::temp_directory_path() / ("riser-gnuplot-probe-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  for (const std::string term : {"pngcairo", "png"}) {
    std::string script = (dir / "probe.gp").string(), out = (dir / "probe.png").string();
    {
      std::ofstream s(script);
      s << "set terminal " << term << " size 64,64\nset output '" << out << "'\nplot x\n";
    }
    std::filesystem::remove(out);
    if (spawnWait(exe, {script}, (dir / "probe.log").string()) == 0 && std::filesystem::exists(out) &&
        std::filesystem::file_size(out) > 0) {
      g.exe_ = exe;
      g.terminal_ = term;
      break;
    }
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  if (g.exe_.empty()) g.why_ = exe + " could not produce a PNG with the pngcairo or png terminal";
  return g;
}

bool Gnuplot::run(const std::string& scriptPath, const std::string& logPath, std::string* err) const {
  if (!available()) {
    if (err) *err = why_;
    return false;
  }
  int rc = spawnWait(exe_, {scriptPath}, logPath);
  if (rc != 0) {
    if (err) *err = "gnuplot exited with status " + std::to_string(rc) + " on " + scriptPath + " (see " + logPath + ")";
    return false;
  }
  return true;
}

}  // namespace riser::analysis
