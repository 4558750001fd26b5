#pragma once
//! The adaptive design's driver (docs/ADAPTIVE.md): decide a batch, write the decision, run its
//! realizations through the ensemble's pool, analyse the files, repeat until the stopping rule.
//! Its state is RESULTS/<name>/design.json, rewritten atomically after every decision and every
//! finished batch, so a killed driver resumes where it stopped: a decided batch is run (only its
//! missing realizations), never decided again, and a finished design reruns nothing.
#include <string>

#include <nlohmann/json.hpp>

#include "ensemble/Runner.hpp"
#include "ensemble/Spec.hpp"

namespace riser::adaptive {

//! `riser study run` of an adaptive spec. 0: the design stopped (width, budget, cap, exhausted);
//! 1: a batch could not be completed (a realization still missing, a runtime fault).
int runDesign(const ensemble::StudySpec& spec, const std::string& results, const ensemble::PoolOptions& pool,
              bool mpi);
//! `riser study status`: batches, core-hours spent, the current U_c range, the stop.
int designStatus(const ensemble::StudySpec& spec, const std::string& results, bool as_json);
//! `riser study plan`: the realizations decided so far (the next ones depend on their results).
int designPlan(const ensemble::StudySpec& spec, const std::string& results, bool as_json);

//! The hash of what a design's past decisions depend on: the spec without its stopping settings
//! (interval_width, budget_core_hours, max_batches) and descriptions, so a larger budget or a
//! narrower target continues a design and any other change is refused.
std::string designHash(const ensemble::StudySpec& spec);

}  // namespace riser::adaptive
