#pragma once
/// @file
/// Outputs of holdfast-validate: one CSV per run, summary.csv, and the comparison with the
/// figures the thesis reports (section 4.3).

#include <string>
#include <vector>

#include "closed_loop.hpp"

namespace holdfast::validation {

/// time, 12 states, 6 thrusts, 6 disturbances; for MPC also status, iterations, bound, solve time.
void WriteRunCsv(const std::string& path, const RunResult& run);

/// One row per run (columns: docs/validation.md).
void WriteSummaryCsv(const std::string& path, const std::vector<RunResult>& runs);

/// The summary next to the thesis's figures, as text.
std::string ComparisonTable(const std::vector<RunResult>& runs);

}  // namespace holdfast::validation
