#pragma once
/// @file
/// The generator pipeline, spec → everything the emitter writes:
///   trim (NLopt) → AD linearisation → exact ZOH → terminal cost (Q | DARE | matrix) →
///   condensing → solver constants.

#include <optional>
#include <string>

#include "holdfast/gen/condense.hpp"
#include "holdfast/gen/constraints.hpp"
#include "holdfast/gen/discretize.hpp"
#include "holdfast/gen/model_adapter.hpp"
#include "holdfast/gen/estimator_design.hpp"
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
  std::optional<EstimatorDesign> estimator;     ///< when the spec has [estimator]
  std::optional<ConstraintRows> constraints;    ///< when the spec has [[constraints]]
  std::string digest;                        ///< SHA-256 of the inputs (spec bytes, model, version)
  bool newton_cap_derived = false, gradient_cap_derived = false;  ///< caps derived from the problem (spec left them out)
  bool row_budget_derived = false;  ///< spec.max_row_iterations derived (DerivedRowBudget)
  double float_rounding_floor = 0.0;         ///< float: estimate of the bound the certificate cannot go below [input units]
  /// Worst step at the caps, in Nz × Nz mat-vecs: 2 per active-set iteration (a column of H⁻¹
  /// and the factor update), 1 per gradient iteration, plus the step's fixed work.
  double worst_case_matvecs = 0.0;
  /// The largest |state|, |reference| and |preview| entry (deviations from the operating point)
  /// for which every entry of the linear term f stays within the box solver's input limit
  /// (BoxQpSettings::input_limit): (limit − max|c|) / max_i Σ_j |[Fx Fr Fw]_ij|. Below the step's
  /// signal limit (runtime::kSignalLimit), a step on larger but valid signals may form an f the
  /// solver rejects: kInvalidInput with the safe thrust (the contract's "the solver rejects the
  /// data"). Long move-blocked horizons have large maps (bluerov2_heavy_long: 1.55e4).
  double linear_term_signal_limit = 0.0;
  double step_signal_limit = 0.0;  ///< runtime::kSignalLimit: larger signals are invalid input
};

/// The iteration caps Generate() derives when the spec leaves them out (docs/spec.md, [solver]):
/// active-set 2·Nz (each iteration adds or drops one bound, at most Nz are active; at least
/// 80), gradient 3·√cond(H) (the accelerated method's iterations per error decade grow as
/// √cond; at least 300): the runtime's defaults for the 60-variable thesis controller.
int DerivedNewtonCap(int num_variables);
/// The rows iterations of one constrained step in all when the spec leaves them out: Nu·N + Nc,
/// room for a full working set and one drop per row (docs/spec.md, [solver]).
int DerivedRowBudget(int num_variables, int num_rows);
int DerivedGradientCap(double condition_number);

/// The float rounding floor estimate of a float controller: u·cond(H)·‖Δ‖₂ with u = 2⁻²⁴ and Δ
/// the half-range of one step's inputs: what rounding the gradient alone adds to the certified
/// bound for a first move of that size (docs/solver.md §6).
double FloatRoundingFloor(double condition_number, const Eigen::VectorXd& input_lower, const Eigen::VectorXd& input_upper);

/// sizeof the generated controller's Workspace (runtime::MpcWorkspaceBytes for its sizes, rows and
/// slacks included): the RAM one controller instance needs.
std::size_t ControllerWorkspaceBytes(const GeneratedController& controller);

/// Runs the whole pipeline. Throws std::invalid_argument / std::runtime_error with a message
/// that names the stage, the bad value and the fix.
GeneratedController Generate(const ControllerSpec& spec);

}  // namespace holdfast::gen
