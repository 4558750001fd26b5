#include "analysis/Gnuplot.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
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

std::string logTics(char axis, double lo, double hi, bool base2) {
  std::vector<double> at;
  if (lo > 0 && hi > lo) {
    if (base2) {
      for (double v = std::exp2(std::floor(std::log2(lo))); v <= hi * 1.0000001; v *= 2)
        if (v >= lo * 0.9999999) at.push_back(v);
    } else {
      const double decades = std::log10(hi / lo);
      const std::vector<double> mant = decades > 4 ? std::vector<double>{1} : decades > 2 ? std::vector<double>{1, 3}
                                                                                          : std::vector<double>{1, 2, 3, 5};
      for (int k = static_cast<int>(std::floor(std::log10(lo))); k <= static_cast<int>(std::ceil(std::log10(hi))); ++k)
        for (double m : mant) {
          const double v = m * std::pow(10.0, k);
          if (v >= lo * 0.9999999 && v <= hi * 1.0000001) at.push_back(v);
        }
    }
  }
  if (at.size() < 3 && lo > 0 && hi > lo && !base2) {
    // A narrow range: its ends and middle (geometric), at two significant digits.
    auto two = [](double v) { return std::stod(([&] { char b[32]; std::snprintf(b, sizeof b, "%.2g", v); return std::string(b); })()); };
    for (double v : {lo * std::pow(hi / lo, 0.1), std::sqrt(lo * hi), hi * std::pow(lo / hi, 0.1)}) at.push_back(two(v));
    std::sort(at.begin(), at.end());
    at.erase(std::unique(at.begin(), at.end()), at.end());
  }
  std::ostringstream o;
  o << "set " << axis << "tics (";
  for (std::size_t i = 0; i < at.size(); ++i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", at[i]);
    o << (i ? ", " : "") << "\"" << buf << "\" " << buf;
  }
  o << ")\n";
  return o.str();
}

}  // namespace riser::analysis
