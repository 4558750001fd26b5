// libFuzzer target: the study-spec loader (ensemble/Spec.hpp; docs/HARDENING.md).
//
// The input is the text of a spec file. It is written to a scratch file once per input and given
// to riser::ensemble::loadSpec (what `riser study plan SPEC.json` does: read, parse, check), then
// expanded with expand() (every grid point's scene resolved and validated, ids and seeds
// derived) when the plan is small enough to expand quickly.
//
// Contract checked: every input either loads or throws riser::SceneError (exit 2 in the CLI).
// Any other exception, a crash, or a sanitizer report is a finding. A plan that expands must have
// unique realization ids and exactly points x seeds realizations.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "core/util/Errors.hpp"
#include "ensemble/Spec.hpp"

namespace {

[[noreturn]] void finding(const std::string& detail) {
  std::fprintf(stderr, "fuzz_spec: %s\n", detail.c_str());
  std::abort();
}

const std::string& scratch() {
  // Relative scene paths in a spec are looked up next to it: an empty private directory, so the
  // fuzzer cannot reach files other than through absolute paths.
  static const std::string dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("riser-fuzz-spec-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d.string();
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  // A scene path naming a device or a huge file would only measure the disk; not interesting.
  if (text.find("/dev/") != std::string::npos || text.find("/proc/") != std::string::npos ||
      text.find("/sys/") != std::string::npos)
    return 0;
  const std::string path = scratch() + "/spec.json";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
  }
  try {
    riser::ensemble::StudySpec spec = riser::ensemble::loadSpec(path);
    // Plan size before expanding (expand() resolves every point's scene).
    double points = spec.points.empty() ? 1.0 : static_cast<double>(spec.points.size());
    for (auto& [k, v] : spec.grid) points *= static_cast<double>(v.size());
    if (points * spec.seed_count > 4096 || points > 256) return 0;
    riser::ensemble::Plan plan = riser::ensemble::expand(spec);
    if (plan.realizations.size() != plan.points.size() * static_cast<std::size_t>(spec.seed_count))
      finding("realizations != points x seeds for: " + text.substr(0, 300));
    std::set<std::string> ids;
    for (auto& r : plan.realizations)
      if (!ids.insert(r.id).second) finding("duplicate realization id " + r.id + " for: " + text.substr(0, 300));
    for (auto& r : plan.realizations)
      if (plan.find(r.id) != &r) finding("Plan::find does not return the realization " + r.id);
  } catch (const riser::SceneError&) {
    // bad input, reported as such
  } catch (const std::exception& e) {
    finding(std::string("non-SceneError exception: ") + e.what() + " on input: " + text.substr(0, 300));
  }
  return 0;
}
