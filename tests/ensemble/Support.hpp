#pragma once
// Helpers for the ensemble tests that drive the real `riser` executable (RISER_BIN) on tiny scenes.
#include "tests/common/Datasets.hpp"
#include "tests/common/Shell.hpp"
#include "tests/common/Spawn.hpp"
#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace ens_test {

namespace fs = std::filesystem;
using nlohmann::json;

//! A scratch directory removed at the end (kept when RISER_KEEP_SCRATCH is set).
struct Scratch {
  fs::path dir;
  explicit Scratch(const std::string& name) {
    dir = fs::temp_directory_path() / ("riser-ens-" + name + "-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Scratch() {
    if (!std::getenv("RISER_KEEP_SCRATCH")) fs::remove_all(dir);
  }
  std::string path(const std::string& rel) const { return (dir / rel).string(); }
};

using test_support::Result;
using test_support::sh;
using test_support::q;
inline std::string riser() { return q(RISER_BIN); }

//! A tiny study: the paper's riser on a 4 x 20 grid with a uniform gas, `t_end` seconds.
inline json tinySpec(const std::string& name, double t_end, std::vector<double> u, int seeds, int root = 11) {
  return {{"name", name},
          {"scene", "paper"},
          {"set",
           {{"geometry.cells", {4, 20}},
            {"gas.model", "uniform"},
            {"gas.uniform_velocity", {0.0, 5.0}},
            {"run.t_end", t_end},
            {"output.field_interval", 0.01}}},
          {"grid", {{"gas.superficial_velocity", u}}},
          {"seeds", {{"count", seeds}, {"root", root}}},
          // No continuation (extend_to = t_end): the tiny riser never develops, and continuation.cpp
          // tests continuing on its own specs.
          {"developed", {{"t_discard", 0.0}, {"z_min", 0.0}, {"z_max", 2.0}, {"extend_to", t_end}}}};
}

inline std::string writeSpec(const Scratch& s, const std::string& file, const json& spec) {
  std::string p = s.path(file);
  std::ofstream(p) << spec.dump(1);
  return p;
}

inline json readJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) return nullptr;
  try {
    return json::parse(in);
  } catch (...) {
    return nullptr;
  }
}

//! Lines of `text` containing `needle`.
inline std::vector<std::string> linesWith(const std::string& text, const std::string& needle) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line))
    if (line.find(needle) != std::string::npos) out.push_back(line);
  return out;
}

// ---- bitwise comparison of every dataset of two HDF5 files --------------------------------

using riser_testdata::datasetBytes;

//! "" when both files hold the same datasets with identical bytes; else what differs.
inline std::string compareDatasets(const std::string& a, const std::string& b) {
  auto da = datasetBytes(a), db = datasetBytes(b);
  if (da.empty()) return a + ": no datasets (or unreadable)";
  if (db.empty()) return b + ": no datasets (or unreadable)";
  std::string diff;
  for (auto& [k, v] : da) {
    auto it = db.find(k);
    if (it == db.end()) diff += k + " only in " + a + "; ";
    else if (it->second != v) diff += k + " differs; ";
  }
  for (auto& [k, v] : db)
    if (!da.count(k)) diff += k + " only in " + b + "; ";
  return diff;
}

//! Compares every realization of two result directories of the same study.
inline std::string compareStudies(const std::string& dirA, const std::string& dirB, const json& index) {
  std::string diff;
  for (auto& r : index["realizations"]) {
    std::string rel = r["path"].get<std::string>();
    std::string d = compareDatasets(dirA + "/" + rel, dirB + "/" + rel);
    if (!d.empty()) diff += rel + ": " + d + "\n";
  }
  return diff;
}

//! Starts a command (argv) in the background; returns its pid.
inline pid_t spawn(const std::vector<std::string>& args, const std::string& log) {
  return test_support::spawnLogged(args, log);
}

inline std::size_t countFiles(const std::string& dir, const std::string& suffix) {
  std::size_t n = 0;
  std::error_code ec;
  for (auto& e : fs::directory_iterator(dir, ec)) {
    std::string s = e.path().filename().string();
    if (s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0) ++n;
  }
  return n;
}

//! Waits (at most 60 s) until `runsDir` holds at least `files` .h5 files, then SIGKILLs the runner
//! `pid` outright and reaps it. True when it died of the signal. Its children die with it
//! (PDEATHSIG); the short sleep lets them go.
inline bool killRunnerAfter(pid_t pid, const std::string& runsDir, std::size_t files) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
    if (countFiles(runsDir, ".h5") >= files) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid, SIGKILL);
  int ws = 0;
  ::waitpid(pid, &ws, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  return WIFSIGNALED(ws);
}

}  // namespace ens_test
