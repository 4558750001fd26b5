#pragma once
//! A study's index.json (docs/STUDY_LAYOUT.md) as one type, with its one writer and its one reader.
//! The ensemble fills it from its plan and the files' states and writes it; the analysis and the
//! adaptive driver read it (from the file, or handed over in memory, the same struct). Nothing else
//! spells a key of the index.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/util/SampleDesign.hpp"

namespace riser::layout {

//! A realization's state as the files say it (ensemble/Results.hpp scanOne).
enum class RunStatus { Missing, Running, Done, Failed };
const char* statusName(RunStatus s);
std::optional<RunStatus> statusFromName(std::string_view name);

//! An uncertain-input point's place in its design (docs/ENSEMBLE.md, "Uncertain inputs"): the
//! input sample it runs, and for a Saltelli design its row and block (core/util/SampleDesign.hpp).
struct DesignSample {
  std::size_t run = 0;
  std::optional<sampling::SaltelliRole> saltelli;
  bool operator==(const DesignSample&) const = default;
};

struct IndexPoint {
  std::string point_id, scene_hash;
  nlohmann::json values = nlohmann::json::object();   //!< grid key -> value, as resolved
  nlohmann::json derived = nlohmann::json::object();  //!< keys set by derived rules; empty when none
  std::optional<DesignSample> sample;                 //!< uncertain-input points only
};

struct IndexRealization {
  std::string id, point_id, scene_hash, path;
  int seed_index = 0;
  std::uint64_t seed = 0;  //!< < 2^63
  nlohmann::json values = nlohmann::json::object();  //!< its point's grid values
  RunStatus status = RunStatus::Missing;
  std::string error;     //!< failed only; "" otherwise
  std::string rejected;  //!< why a file the record calls done was not believed; "" otherwise
  std::optional<double> wall_time;  //!< [s] done or failed
  std::optional<double> t_end;      //!< [s] done: the simulated end of the result
  //! A continued realization (docs/STUDY_LAYOUT.md): the start of its developed window, which
  //! keeps the study's length ending at the run's end, and the scene hash its file carries.
  std::optional<double> t_discard;
  std::string result_hash;  //!< "" = scene_hash
  const std::string& fileHash() const { return result_hash.empty() ? scene_hash : result_hash; }
};

struct StudyIndex {
  std::optional<std::string> name;  //!< none: the analysis names the study after its directory
  std::string program_version;      //!< "" when absent
  std::string updated;              //!< UTC time of writing; "" when absent
  //! The spec's `analysis` block as given, and the developed window (`t_discard`, `z_min`,
  //! `z_max`): their owners parse them (analysis/Analyze.hpp studySettings). Null when absent.
  nlohmann::json analysis, developed;
  std::vector<std::string> warnings;  //!< the spec's (a truncation it did not state), for the report
  std::vector<std::string> grid_keys;
  std::optional<int> seed_count;
  std::optional<std::uint64_t> seed_root;
  //! The uncertain inputs' scene keys in design order (A_B^(i) replaces input i); empty when the
  //! study samples none.
  std::vector<std::string> uncertain_inputs;
  std::vector<IndexPoint> points;              //!< in index order
  std::vector<IndexRealization> realizations;  //!< in index order
  //! The developed window's start the ensemble resolved (`developed.t_discard`), from which a
  //! continued realization's own start is shifted; none when the index does not say.
  std::optional<double> developedStart() const;
};

//! The index as written to index.json, with `counts` (the realizations by status).
nlohmann::json toJson(const StudyIndex& index);
//! Parses index.json content; throws SceneError naming `origin` and the JSON path. An index that
//! places points in a design without listing `uncertain_inputs` (written before the list existed)
//! gets them from its Saltelli blocks' `input` keys, else from the sampled points' keys that are not
//! grid keys, in the sorted order the ensemble has always sampled them in.
StudyIndex parseStudyIndex(const nlohmann::json& index, const std::string& origin);
//! Reads (a regular file of at most kMaxIndexBytes) and parses `path`; throws SceneError naming it.
StudyIndex readStudyIndex(const std::string& path);
//! 1 GiB, not the 16 MiB of a spec or scene: the ensemble plans up to 10^6 realizations and the
//! index takes about 0.6 to 0.9 kB for each (16 MiB held only about 28000).
inline constexpr std::size_t kMaxIndexBytes = std::size_t{1} << 30;

//! The realizations' ids in a JSON document (`riser study plan --json`): the index without its
//! time stamp, counts and statuses, which a plan does not have.
nlohmann::json planJson(const StudyIndex& index);

}  // namespace riser::layout
