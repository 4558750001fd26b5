#pragma once
// Helpers of the hardening tests (tests/hardening/): snapshots of directory trees, processes run
// with limits, waiting for files. Builds on the ensemble tests' helpers (sh, Scratch, spawn,
// bitwise dataset comparison).
#include "tests/common/Spawn.hpp"
#include <sys/mount.h>
#include <sys/resource.h>

#include <chrono>
#include <thread>

#include "../ensemble/Support.hpp"

namespace hard_test {

using namespace ens_test;

//! Every regular file under `dir` (relative path -> contents); directories as "path/" -> "".
inline std::map<std::string, std::string> snapshot(const std::string& dir) {
  std::map<std::string, std::string> out;
  std::error_code ec;
  if (!fs::exists(dir, ec)) return out;
  for (auto it = fs::recursive_directory_iterator(dir, ec); it != fs::recursive_directory_iterator(); it.increment(ec)) {
    std::string rel = fs::relative(it->path(), dir, ec).string();
    if (it->is_directory(ec)) {
      out[rel + "/"] = "";
    } else {
      std::ifstream in(it->path(), std::ios::binary);
      std::stringstream ss;
      ss << in.rdbuf();
      out[rel] = ss.str();
    }
  }
  return out;
}

//! What differs between two snapshots ("" when equal).
inline std::string snapshotDiff(const std::map<std::string, std::string>& a, const std::map<std::string, std::string>& b) {
  std::string d;
  for (auto& [k, v] : a) {
    auto it = b.find(k);
    if (it == b.end()) d += "removed " + k + "; ";
    else if (it->second != v) d += "changed " + k + "; ";
  }
  for (auto& [k, v] : b)
    if (!a.count(k)) d += "created " + k + "; ";
  return d;
}

inline std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void writeFile(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

//! Runs argv with stdout+stderr to `log`, optional file-size limit (bytes; SIGXFSZ ignored so a
//! write past it fails with EFBIG like on a full disk). Returns the exit status (128+sig if killed).
inline int runWithLimits(const std::vector<std::string>& args, const std::string& log, long fileSizeLimit = -1) {
  pid_t pid = test_support::spawnLogged(args, log, fileSizeLimit);
  int ws = 0;
  waitpid(pid, &ws, 0);
  return WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + WTERMSIG(ws);
}

//! Waits until `pred` holds (true) or `seconds` pass (false).
template <typename P>
bool waitFor(P&& pred, double seconds, int pollMs = 5) {
  auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(pollMs));
  }
  return pred();
}

//! A small tmpfs mounted at `dir` for the scope (root with CAP_SYS_ADMIN only); ok() tells.
struct TmpfsMount {
  std::string dir;
  bool mounted = false;
  TmpfsMount(const std::string& d, const std::string& options) : dir(d) {
    fs::create_directories(dir);
    mounted = ::mount("tmpfs", dir.c_str(), "tmpfs", options.find("ro") == 0 ? MS_RDONLY : 0,
                      options.substr(options.find("ro") == 0 ? 3 : 0).c_str()) == 0;
  }
  ~TmpfsMount() {
    if (mounted) ::umount2(dir.c_str(), MNT_DETACH);
  }
  bool ok() const { return mounted; }
};

//! Root attribute `status` of an HDF5 file ("" when unreadable or absent).
inline std::string h5Status(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return "";
  std::string out;
  if (H5Aexists(f, "status") > 0) {
    hid_t a = H5Aopen(f, "status", H5P_DEFAULT);
    hid_t t = H5Aget_type(a);
    if (H5Tis_variable_str(t) > 0) {
      char* s = nullptr;
      hid_t mt = H5Tcopy(H5T_C_S1);
      H5Tset_size(mt, H5T_VARIABLE);
      if (H5Aread(a, mt, &s) >= 0 && s) out = s;
      if (s) H5free_memory(s);
      H5Tclose(mt);
    } else {
      std::string buf(H5Tget_size(t), '\0');
      if (H5Aread(a, t, buf.data()) >= 0) out = buf.c_str();
    }
    H5Tclose(t);
    H5Aclose(a);
  }
  H5Fclose(f);
  return out;
}

}  // namespace hard_test
