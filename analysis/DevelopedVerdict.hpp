#pragma once
//! The developed-state check of one realization (docs/ANALYSIS.md, "Developed-state check"): the
//! tests it failed, each with its kind (so a caller asks `has(Choking)` instead of searching the
//! text) and its message with the numbers.
#include <string>
#include <vector>

#include "analysis/Metrics.hpp"
#include "analysis/Settings.hpp"

namespace riser::analysis {

enum class DevelopedFailure { TooFewParticles, Choking, Accumulating, NotStationary };

struct DevelopedVerdict {
  struct Failure {
    DevelopedFailure kind;
    std::string message;  //!< one sentence with its numbers ("choking: 62 % of the solids ...")
  };
  std::vector<Failure> failures;  //!< in the order the tests run; empty: developed

  bool passed() const { return failures.empty(); }
  //! `inc.developed` reads as the verdict's outcome.
  explicit operator bool() const { return passed(); }
  bool has(DevelopedFailure kind) const;
  //! The messages "; "-joined, "" when developed: report.json's `developed_reason`.
  std::string text() const;
};

DevelopedVerdict developedVerdict(const RealizationMetrics& m, const DevelopedCheck& check);

}  // namespace riser::analysis
