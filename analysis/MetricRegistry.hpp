#pragma once
//! The per-point metrics in one table: each row names the metric once, with its label, unit, sign,
//! whether it may serve as the order parameter (`unstable.metric`, under its settings spelling) and
//! how to read it from a realization's metrics. The per-point summaries (report.json
//! points[].metrics, in table order), the order parameter, the settings' validation and the
//! report's labels all read it, so a metric added here reaches every one of them.
#include <span>
#include <string>
#include <string_view>

namespace riser::analysis {

struct RealizationMetrics;

struct MetricDef {
  std::string_view name;   //!< per-point name: the key of report.json points[].metrics, points.csv's prefix
  std::string_view label;  //!< words for axes and report text
  std::string_view unit;   //!< SI unit, "-" (dimensionless), "count" or "particles" (docs/TABLES.md)
  bool is_signed = false;  //!< may be negative (the velocities): its intervals are not clipped at 0
  //! 0: not an order parameter; k > 0: `unstable.metric` accepts it, k-th in the list its error
  //! message and docs/ANALYSIS.md give.
  int order_parameter = 0;
  //! Its spelling in `unstable.metric` where that differs from `name` (the settings kept their
  //! original names when the per-point ones were shortened); empty: `name`.
  std::string_view setting;
  double (*value)(const RealizationMetrics&) = nullptr;  //!< the metric of one realization

  //! The spelling `unstable.metric` uses.
  std::string_view settingName() const { return setting.empty() ? name : setting; }
};

//! Every per-point metric, in table order (the order of the per-point summaries: it fixes the
//! order of the bootstrap's draws, so rows are only ever appended).
std::span<const MetricDef> metricTable();

//! The row of a per-point metric by its name; nullptr when there is none.
const MetricDef* findMetric(std::string_view name);
//! The row an `unstable.metric` value names (its settings spelling); nullptr when it names no order parameter.
const MetricDef* findOrderParameter(std::string_view metric);
//! true for the names `unstable.metric` accepts.
bool isOrderParameter(const std::string& metric);
//! findOrderParameter, throwing std::invalid_argument("unknown order parameter ...") when none.
const MetricDef& orderParameterMetric(const std::string& metric);
//! The settings spellings of the order parameters, ", "-separated in their documented order.
std::string orderParameterNames();

//! The value of a named per-point metric for one realization; throws std::invalid_argument on an unknown name.
double metricValue(const RealizationMetrics& m, const std::string& name);
//! The order parameter named by `unstable.metric` (isOrderParameter) of one realization.
double orderParameter(const RealizationMetrics& m, const std::string& metric);
//! The label of a metric named by its settings spelling (an order parameter) or its per-point
//! name; an unknown name is returned as it is.
std::string metricLabel(const std::string& name);

}  // namespace riser::analysis
