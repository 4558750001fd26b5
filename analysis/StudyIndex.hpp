#pragma once
//! A study's index.json (docs/STUDY_LAYOUT.md) parsed once into what the analysis reads: the
//! name, the grid keys, the points and the realizations with their status, and the index's own
//! `analysis` and `developed` blocks (the settings read them, Analyze.hpp's studySettings).
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace riser::analysis {

struct IndexEntry {
  std::string id, point_id, scene_hash, path, status, error;
  int seed_index = 0;
  long long seed = 0;
  nlohmann::json values;
  //! A continued realization (docs/STUDY_LAYOUT.md): the start of its developed window, which
  //! keeps the study's length ending at the run's end, and the scene hash its file carries.
  std::optional<double> t_discard;
  std::string result_hash;  //!< "" = scene_hash
  const std::string& fileHash() const { return result_hash.empty() ? scene_hash : result_hash; }
  //! The entry as report.json lists it (`error` only when set).
  nlohmann::json toJson() const;
};

struct IndexPoint {
  std::string point_id, scene_hash;
  nlohmann::json values;  //!< the point's grid values (an object unless the index says otherwise)
  nlohmann::json sample;  //!< an uncertain-input point's place in its design (docs/ENSEMBLE.md); null otherwise
};

struct StudyIndex {
  std::optional<std::string> name;  //!< none: the analysis names the study after its directory
  std::string program_version;      //!< "" when absent or not a string
  std::vector<std::string> grid_keys;
  std::vector<IndexPoint> points;         //!< in index order
  std::vector<IndexEntry> realizations;   //!< in index order
  nlohmann::json analysis, developed;     //!< the index's blocks as they are; null when absent
  std::vector<std::string> warnings;      //!< the spec's (a truncation it did not state), for the report
};

//! Parses index.json content; throws SceneError naming `origin` and the JSON path.
StudyIndex parseStudyIndex(const nlohmann::json& index, const std::string& origin);
//! Reads (a regular file of at most 1 GiB) and parses `path`; throws SceneError naming it.
StudyIndex readStudyIndex(const std::string& path);

}  // namespace riser::analysis
