#pragma once
// Test support: run scenes through the real run driver (the code path of `riser run`) into a
// temporary HDF5 file and read results back.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/io/H5.hpp"
#include "core/run/Runner.hpp"
#include "core/scene/Scene.hpp"

namespace riser::test {

//! A fresh temporary directory, removed at destruction.
struct TempDir {
  std::filesystem::path path;
  TempDir();
  ~TempDir();
  std::string file(const std::string& name) const { return (path / name).string(); }
};

//! Scene from a built-in name plus overrides.
Scene scene(const std::string& name, const std::vector<std::string>& sets);

//! Run through riser::runScene into dir/name and return the output path (asserts completion).
std::string runToFile(const TempDir& dir, const std::string& name, const Scene& s, std::uint64_t seed,
                      RunOptions opt = {});

//! Run `riser` (the built executable) with arguments; returns the exit status, captures stderr.
int runCli(const std::string& args, std::string* stderrText = nullptr);

}  // namespace riser::test
