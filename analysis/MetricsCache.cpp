//! The metrics' JSON form (RealizationMetrics::toJson / fromJson) and the per-file cache that
//! holds it (cachedMetrics): a cached runs/<id>.metrics.json is used only while its key (size,
//! mtime, settings hash, kMetricsVersion) matches the file.
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "analysis/Filter.hpp"
#include "analysis/Metrics.hpp"

namespace riser::analysis {

using nlohmann::json;

namespace {

// The two walks of visitMetricFields (Metrics.hpp): one writes each field at its pointer, the other
// reads it back (json::at throws for a missing one: a damaged cache is recomputed).
struct FieldWriter {
  json doc = json::object();
  template <class T>
  void field(const char* ptr, const T& x) {
    doc[json::json_pointer(ptr)] = x;
  }
  void dynamics(const char* ptr, const ClusterDynamics& d) { doc[json::json_pointer(ptr)] = analysis::toJson(d); }
};

struct FieldReader {
  const json& doc;
  template <class T>
  void field(const char* ptr, T& x) {
    x = doc.at(json::json_pointer(ptr)).get<T>();
  }
  void dynamics(const char* ptr, ClusterDynamics& d) { d = dynamicsFromJson(doc.at(json::json_pointer(ptr))); }
};

}  // namespace

json RealizationMetrics::toJson() const {
  FieldWriter w;
  visitMetricFields(*this, w);
  return std::move(w.doc);
}

RealizationMetrics RealizationMetrics::fromJson(const json& j) {
  RealizationMetrics m;
  FieldReader r{j};
  visitMetricFields(m, r);
  if (m.clusters.size_hist.size() != kSizeBins || m.clusters.position_hist.size() != kPositionBins)
    throw std::runtime_error("histogram size mismatch");
  return m;
}

namespace {
json fileKey(const std::string& path, const AnalysisSettings& settings) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) throw IoError(path + ": no such file");
  long long mtimeNs = static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
  return {{"size", static_cast<long long>(st.st_size)}, {"mtime_ns", mtimeNs}, {"settings_hash", settings.hash()},
          {"metrics_version", kMetricsVersion}};
}
}  // namespace

RealizationMetrics cachedMetrics(const std::string& path, const std::string& cachePath,
                                 const AnalysisSettings& settings, bool* fromCache) {
  json key = fileKey(path, settings);
  if (fromCache) *fromCache = false;
  {
    std::ifstream in(cachePath);
    if (in) {
      try {
        json j = json::parse(in);
        if (j.at("key") == key) {
          auto m = RealizationMetrics::fromJson(j.at("metrics"));
          // The filter box the metrics were taken on (a cache without it: the solver cell); the
          // settings hash names only a given filter, so the default box is checked here.
          const BoxCells want = analysisBox(settings.filter, m.ny, m.nz, m.width, m.height, path);
          const json had = j.value("box", json::array({1, 1}));
          if (had == json::array({want.y, want.z})) {
            if (fromCache) *fromCache = true;
            return m;
          }
        }
      } catch (const std::exception&) {
        // A damaged cache is recomputed, never trusted.
      }
    }
  }
  RealizationMetrics m = computeMetrics(path, settings);
  const BoxCells box = analysisBox(settings.filter, m.ny, m.nz, m.width, m.height, path);
  json j = {{"key", key}, {"file", path}, {"metrics", m.toJson()}, {"box", json::array({box.y, box.z})}};
  std::string tmp = cachePath + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw IoError(cachePath + ": cannot write the metrics cache");
    out << j.dump(1) << "\n";
    if (!out) throw IoError(cachePath + ": cannot write the metrics cache");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, cachePath, ec);
  if (ec) throw IoError(cachePath + ": cannot rename the metrics cache: " + ec.message());
  return m;
}

}  // namespace riser::analysis
