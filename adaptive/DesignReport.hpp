#pragma once
//! An adaptive design's section of the study report: what each batch added and why, the range after
//! it, why the design stopped, and the range against the core-hours spent (docs/ADAPTIVE.md).
#include "adaptive/DesignState.hpp"
#include "analysis/Report.hpp"

namespace riser::adaptive {

//! The section, its chart and its report.json entry ("design").
analysis::ReportExtra designReport(const DesignState& state);

}  // namespace riser::adaptive
