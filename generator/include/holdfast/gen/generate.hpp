#pragma once
/// @file
/// The generator pipeline, spec → everything the emitter writes:
///   trim (NLopt) → AD linearisation → exact ZOH → terminal cost (Q | DARE | matrix) →
///   condensing → solver constants.

#include <optional>
#include <string>

#include "holdfast/gen/condense.hpp"
#include "holdfast/gen/discretize.hpp"
#include "holdfast/gen/model_adapter.hpp"
#include "holdfast/gen/offset_free.hpp"
#include "holdfast/gen/riccati.hpp"
#include "holdfast/gen/spec.hpp"
#include "holdfast/gen/trim.hpp"

namespace holdfast::gen {

inline constexpr const char* kGeneratorVersion = "0.1.0";

struct GeneratedController {
  ControllerSpec spec;
  ModelAdapter model;
  Eigen::VectorXd input_lower, input_upper;  ///< absolute bounds used (disabled inputs fixed at 0)
  Trim trim;
  Linearization continuous;
  DiscreteModel discrete;                    ///< with disabled inputs' columns zeroed
  Eigen::MatrixXd terminal_weight;           ///< Qt actually used
  std::optional<RiccatiSolution> riccati;    ///< when terminal = "dare"
  CondensedQp qp;
  std::optional<OffsetFreeDesign> offset_free;  ///< when the spec has [offset_free]
  std::string digest;                        ///< SHA-256 of the inputs (spec bytes, model, version)
};

/// Runs the whole pipeline. Throws std::invalid_argument / std::runtime_error with a message
/// that names the stage, the bad value and the fix.
GeneratedController Generate(const ControllerSpec& spec);

}  // namespace holdfast::gen
