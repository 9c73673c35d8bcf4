#pragma once
/// @file
/// The generated controllers a validation tool knows. CMake's holdfast_add_validation_tool
/// (cmake/holdfastFunctions.cmake) writes one registration source per controller, which
/// instantiates MakeRegisteredController<Descriptor> (closed_loop_impl.hpp), and the list
/// RegisteredControllers() returns: no per-controller code is written by hand.

#include <string>
#include <vector>

#include "closed_loop.hpp"

namespace holdfast::validation {

/// The timing of one controller's Step on recorded samples (holdfast-validate --bench).
struct BenchFigures {
  int steps = 0;              ///< recorded samples timed
  int repetitions = 0;        ///< timings per sample (the median is kept)
  double matvec_us = 0.0;     ///< one Nz × Nz mat-vec in double, median, same run (the "mv" unit)
  double cold_median_us = 0.0, cold_max_us = 0.0;          ///< Reset before every step
  double sequence_median_us = 0.0, sequence_max_us = 0.0;  ///< in recorded order, with the warm start
  int capped_steps = 0;       ///< steps ending at an iteration cap (in sequence)
  double capped_max_us = 0.0; ///< the slowest of them [µs], 0 if none
  /// Every solve forced to both caps (a tolerance no certificate reaches), in sequence: the worst case.
  double forced_caps_median_us = 0.0, forced_caps_max_us = 0.0;
};

struct RegisteredController {
  std::string name;
  std::string spec_path;      ///< the spec it was generated from (absolute): the plant's vehicle
  std::string scalar;         ///< "double" or "float"
  int num_states = 0, num_inputs = 0, num_previewed = 0, horizon = 0, num_decision_variables = 0;
  double sample_time = 0.0;
  std::vector<std::string> input_names;
  RunResult (*run)(const RunSpec& spec, const RegisteredController& self) = nullptr;
  /// Times Step on the recorded samples of a run of this controller (RunResult::samples).
  BenchFigures (*bench)(const RunResult& run, int repetitions) = nullptr;
  /// SingleFailureCapacity() on this controller's vehicle.
  std::vector<FailureCapacity> (*capacity)(const RunSpec& spec, const RegisteredController& self) = nullptr;
};

/// Defined by the registration sources CMake writes for the tool (holdfast_add_validation_tool).
const std::vector<RegisteredController>& RegisteredControllers();

/// The registered controller `name`; throws std::invalid_argument listing the registered ones.
const RegisteredController& FindController(const std::string& name);

}  // namespace holdfast::validation
