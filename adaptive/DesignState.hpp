#pragma once
//! An adaptive design's state, RESULTS/<name>/design.json (docs/ADAPTIVE.md), as a struct with one
//! reader and one writer: the settings it ran with, every batch decided (why, what it adds, the
//! estimator's range after it) and why it stopped. The driver keeps it; `riser analyze` reads it
//! here and hands it to the report (adaptive/DesignReport.hpp): nothing else parses the file.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "adaptive/Design.hpp"
#include "analysis/CriticalVelocity.hpp"
#include "ensemble/Spec.hpp"

namespace riser::adaptive {

inline constexpr const char* kDesignFormat = "riser.design.v1";

//! What the history keeps of the estimator's answer (analysis::CriticalVelocity::brief()).
struct RangeRecord {
  layout::Estimator method = layout::Estimator::Level;
  bool supported = false;
  std::optional<double> estimate, breakpoint;
  bool located = false;             //!< a range exists; its open sides are nullopt
  std::optional<double> lo, hi;
  analysis::RangeKind kind = analysis::RangeKind::None;
  static RangeRecord of(const analysis::CriticalVelocity& c);
  //! "U_L 5.24 set [5.2, 5.4] m/s", "nothing located yet", ...
  std::string text() const;
  bool operator==(const RangeRecord&) const = default;
};

//! The design's settings as the spec had them when the state was last written.
struct DesignSettings {
  ensemble::AdaptiveDesign design;
  int seeds_per_velocity = 1;
};

//! The estimator on every result after a batch ran.
struct BatchResult {
  double core_hours = 0;  //!< spent by the whole design so far
  int developed = 0, undeveloped = 0, failed = 0;
  std::optional<RangeRecord> uc;
  std::optional<std::string> decision;  //!< the estimator's one-sentence decision
  std::optional<double> width;          //!< of the range; none when open or not located
  bool operator==(const BatchResult&) const = default;
};

struct Batch {
  int index = 0;
  Phase phase = Phase::Initial;
  std::string why;
  std::vector<ensemble::DesignPoint> add;  //!< velocities and how many more seeds each gets
  double predicted_core_hours = 0;
  std::vector<std::string> realizations;   //!< ids the batch adds, in plan order
  std::optional<BatchResult> after;        //!< set once the batch ran (its state is "done")
};

struct Stopped {
  StopReason reason = StopReason::IntervalWidth;
  std::string why;
  double core_hours = 0;
  std::size_t batches = 0;
  std::optional<RangeRecord> uc;
  bool operator==(const Stopped&) const = default;
};

struct DesignState {
  std::string study, design_hash;
  std::optional<DesignSettings> settings;  //!< none before the state was first written
  std::vector<Batch> batches;
  std::optional<Stopped> stopped;
  //! Velocities with how many seeds they have after every batch decided.
  std::vector<ensemble::DesignPoint> points() const;
};

//! Reads design.json; throws riser::SceneError naming the file and the JSON path when it is not a
//! design state of this program.
DesignState readDesignState(const std::string& path);
//! Writes it atomically (a temporary file, then a rename).
void writeDesignState(const std::string& path, const DesignState& state);
//! The file's JSON (what `riser study status --json` prints).
nlohmann::json designStateJson(const DesignState& state);

}  // namespace riser::adaptive
