#pragma once
/// @file
/// Outputs of holdfast-validate: one CSV per run, summary.csv, metrics.csv, and the comparison
/// with the figures the thesis reports (section 4.3).

#include <string>
#include <vector>

#include "closed_loop.hpp"

namespace holdfast::validation {

/// time, 12 states, the thrusts, 6 disturbances; for a generated controller also status,
/// iterations, bound, solve time, face solves, active bounds and the step's path per sample.
void WriteRunCsv(const std::string& path, const RunResult& run);

/// One row per run (columns: docs/validation.md).
void WriteSummaryCsv(const std::string& path, const std::vector<RunResult>& runs);

/// One row per run with the figures beyond summary.csv: peaks on all six axes, settle time
/// (the scenario's band), time at the thrust bounds, most active bounds per sample.
void WriteMetricsCsv(const std::string& path, const std::vector<RunResult>& runs);

/// The [[constraints]] of each generated controller's run that has them (read from its spec), one
/// line per constraint: run, name, the states' coefficients ("phi:1;theta:-1", the 12 vehicle
/// states), whether inputs enter, lower, upper, soft, steps; for the plots' bounds
/// (scripts/plot_validation.py). Nothing is written when no run has constraints.
void WriteConstraintsCsv(const std::string& path, const std::vector<RunResult>& runs);

/// The summary next to the thesis's figures, as text.
std::string ComparisonTable(const std::vector<RunResult>& runs);

}  // namespace holdfast::validation
