#pragma once
// The checked-in scenarios (scenarios/*.toml) and one run of a controller of theirs, by label.
#include <string>

#include "closed_loop.hpp"

namespace holdfast::validation {

inline Scenario LoadScenario(const std::string& name) {
  return ParseScenarioFile(std::string(HOLDFAST_SOURCE_DIR) + "/scenarios/" + name + ".toml");
}

/// The scenario's run of `label` (mpc, mpc_offset_free, pilim, open_loop or a controller name) at `certainty`.
inline RunSpec LabelSpec(const Scenario& s, const std::string& label, double certainty, int log_every = 100) {
  RunSpec spec = ScenarioRuns(s, {label}, log_every).front();
  spec.certainty = spec.Generated() ? certainty : 0.0;
  return spec;
}

inline RunResult RunLabel(const Scenario& s, const std::string& label, double certainty, int log_every = 100) {
  return RunClosedLoop(LabelSpec(s, label, certainty, log_every));
}

}  // namespace holdfast::validation
