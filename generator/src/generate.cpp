#include "holdfast/gen/generate.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstring>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "holdfast/gen/limits.hpp"
#include "holdfast/gen/sha256.hpp"
#include "holdfast/runtime/mpc_step.hpp"

namespace holdfast::gen {
namespace {

/// Appends the exact bit patterns of a matrix (a model fingerprint for the digest).
void AppendBits(std::string& out, const Eigen::MatrixXd& m) {
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      char bytes[sizeof(double)];
      const double value = m(i, j);
      std::memcpy(bytes, &value, sizeof value);
      out.append(bytes, sizeof bytes);
    }
  }
}

}  // namespace

GeneratedController Generate(const ControllerSpec& spec) {
  GeneratedController g;
  g.spec = spec;
  g.model = FindModel(spec.model_name, spec.thruster_time_constant, spec.vehicle_file);
  const int nu = g.model.num_inputs;

  g.input_lower = spec.input_lower;
  g.input_upper = spec.input_upper;
  for (int i : spec.disabled_inputs) g.input_lower(i) = g.input_upper(i) = 0.0;

  {
    const Eigen::VectorXd f0 = g.model.derivative(spec.operating_state, Eigen::VectorXd::Zero(nu),
                                                  Eigen::VectorXd::Zero(g.model.num_disturbances));
    if (!f0.allFinite()) {
      int row = 0;
      while (std::isfinite(f0(row))) ++row;
      throw std::invalid_argument(fmt::format(
          "Generate(): model {} is not finite at the operating point of {}: d{}/dt = {} at [operating_point].state = [{}] "
          "with zero input. Fix: move [operating_point].state away from the model's singularities and overflow "
          "(velocities of a few m/s, |theta| < pi/2)",
          g.model.name, spec.source_path, g.model.states[static_cast<size_t>(row)].name, f0(row),
          fmt::join(spec.operating_state.data(), spec.operating_state.data() + spec.operating_state.size(), ", ")));
    }
  }
  if (spec.thruster_time_constant > 0.0) {
    // Trim the vehicle alone; at the equilibrium the thrusters deliver what they are commanded.
    const ModelAdapter vehicle = FindModel(spec.model_name, 0.0, spec.vehicle_file);
    g.trim = FindTrim(vehicle, spec.operating_state.head(vehicle.num_states), g.input_lower, g.input_upper);
    g.spec.operating_state.tail(nu) = g.trim.input;
  } else {
    g.trim = FindTrim(g.model, spec.operating_state, g.input_lower, g.input_upper);
  }
  g.continuous = g.model.linearize(g.spec.operating_state, g.trim.input, Eigen::VectorXd::Zero(g.model.num_disturbances));
  g.discrete = DiscretizeZeroOrderHold(g.continuous, spec.sample_time);
  for (int i : spec.disabled_inputs) g.discrete.input.col(i).setZero();

  switch (spec.terminal) {
    case TerminalWeight::kStageWeight:
      g.terminal_weight = spec.state_weight;
      break;
    case TerminalWeight::kMatrix:
      g.terminal_weight = spec.terminal_weight;
      break;
    case TerminalWeight::kDare: {
      std::complex<double> lambda;
      int state = -1;
      if (FindUnstabilisableMode(g.discrete.state, g.discrete.input, &lambda, &state) >= 0) {
        throw std::invalid_argument(fmt::format(
            "{}: [weights].terminal = \"dare\": (A, B) is not stabilisable: the mode with eigenvalue {:.6g}{:+.6g}i, "
            "mostly state {} ({}), cannot be influenced by the inputs, so no infinite-horizon cost exists. Fix: use "
            "terminal = \"Q\" or a terminal matrix, or enable an actuator that reaches that mode",
            spec.source_path, lambda.real(), lambda.imag(), g.model.states[static_cast<size_t>(state)].name,
            g.model.states[static_cast<size_t>(state)].description));
      }
      try {
        g.riccati = SolveDiscreteRiccati(g.discrete.state, g.discrete.input, spec.state_weight, spec.input_weight);
      } catch (const std::exception& e) {
        throw std::invalid_argument(fmt::format("{}: [weights].terminal = \"dare\": {}", spec.source_path, e.what()));
      }
      g.terminal_weight = g.riccati->cost;
      break;
    }
  }
  g.qp = Condense(g.discrete, spec.previewed_channels, spec.state_weight, spec.input_weight, g.terminal_weight, spec.horizon,
                  spec.block_lengths);
  if (spec.offset_free) {
    Eigen::MatrixXd input_matrix = g.continuous.input;
    for (int i : spec.disabled_inputs) input_matrix.col(i).setZero();
    g.offset_free = DesignOffsetFree(g.spec, g.model, g.continuous, input_matrix, g.discrete);
    AddOffsetFreeTerms(*g.offset_free, spec, g.discrete, g.qp);
  }
  if (spec.estimator) {
    const int vehicle_states = spec.thruster_time_constant > 0.0 ? g.model.num_states - g.model.num_inputs : g.model.num_states;
    g.estimator = DesignEstimator(g.spec, g.discrete, vehicle_states, g.model.states, g.offset_free ? &*g.offset_free : nullptr);
  }

  if (!spec.constraints.empty()) {
    const Eigen::MatrixXd lambda_d = g.offset_free ? DisturbancePrediction(g.discrete, g.offset_free->disturbance_input, spec.horizon)
                                                   : Eigen::MatrixXd();
    g.constraints = BuildConstraintRows(g.spec, g.qp, g.trim.input, lambda_d);
  }

  // Iteration caps the spec left out, and the float accuracy check (docs/spec.md, [solver]).
  const int nz = g.qp.num_decision_variables();
  const double condition = g.qp.eigenvalue_max / g.qp.eigenvalue_min;
  if (g.spec.max_newton_iterations == kDerivedCap) {
    g.spec.max_newton_iterations = DerivedNewtonCap(nz);
    g.newton_cap_derived = true;
  }
  if (g.spec.max_gradient_iterations == kDerivedCap) {
    g.spec.max_gradient_iterations = DerivedGradientCap(condition);
    g.gradient_cap_derived = true;
  }
  if (g.constraints && g.spec.max_row_iterations == kDerivedCap) {
    g.spec.max_row_iterations = DerivedRowBudget(nz, g.constraints->num_rows);
    g.row_budget_derived = true;
  }
  g.worst_case_matvecs = 2.0 * g.spec.max_newton_iterations + g.spec.max_gradient_iterations + 10.0;
  {
    const Eigen::VectorXd row_sums = g.qp.state_map.cwiseAbs().rowwise().sum() + g.qp.reference_map.cwiseAbs().rowwise().sum() +
                                     (g.qp.preview_map.size() > 0 ? Eigen::VectorXd(g.qp.preview_map.cwiseAbs().rowwise().sum())
                                                                  : Eigen::VectorXd::Zero(nz));
    const double limit = static_cast<double>(runtime::BoxQpSettings<double>{}.input_limit);
    const double constant = g.qp.constant_term.size() > 0 ? g.qp.constant_term.cwiseAbs().maxCoeff() : 0.0;
    const double largest = row_sums.maxCoeff();
    g.linear_term_signal_limit = largest > 0.0 ? (limit - constant) / largest : std::numeric_limits<double>::infinity();
    g.step_signal_limit = runtime::kSignalLimit;
  }
  if (spec.scalar == ScalarType::kFloat) {
    g.float_rounding_floor = FloatRoundingFloor(condition, g.input_lower, g.input_upper);
    if (g.float_rounding_floor > spec.tolerance && !spec.accept_float_rounding) {
      throw std::invalid_argument(fmt::format(
          "{}: [controller].scalar = \"float\": cond(H) = {:.3g} makes float rounding alone worth about {:.3g} input units in "
          "the certified bound of a first move of the inputs' half-range (u cond(H) |range/2|, u = 2^-24), above the tolerance "
          "{:.3g}: steps would end at the iteration caps or as solved-inaccurate. Fix: use scalar = \"double\", a shorter horizon "
          "({}), a larger input weight R or fewer inputs to lower cond(H) below {:.3g}; or a tolerance >= {:.3g}; or set "
          "[solver].accept_float_rounding = true to generate it anyway (docs/spec.md)",
          spec.source_path, condition, g.float_rounding_floor, spec.tolerance,
          spec.block_lengths.empty() ? fmt::format("steps = {}", std::max(1, spec.horizon / 2))
                                     : std::string("fewer steps, or shorter blocks: long ones raise cond(H)"),
          condition * spec.tolerance / g.float_rounding_floor, g.float_rounding_floor));
    }
  }

  std::string digest_input = fmt::format("holdfast-generate {}\nmodel {}\nspec {} bytes\n", kGeneratorVersion,
                                         g.model.name, spec.source_text.size());
  digest_input += spec.source_text;
  AppendBits(digest_input, g.continuous.state);
  AppendBits(digest_input, g.continuous.input);
  AppendBits(digest_input, g.continuous.disturbance);
  g.digest = Sha256Hex(digest_input);
  return g;
}

std::size_t ControllerWorkspaceBytes(const GeneratedController& g) {
  const CondensedQp& qp = g.qp;
  return runtime::MpcWorkspaceBytes(qp.num_states, qp.num_inputs, qp.num_previewed, qp.horizon,
                                    g.offset_free ? static_cast<int>(g.offset_free->channels.size()) : 0,
                                    g.spec.scalar == ScalarType::kFloat ? sizeof(float) : sizeof(double),
                                    g.constraints ? g.constraints->num_rows : 0, g.constraints ? g.constraints->num_slacks : 0,
                                    qp.num_blocks);
}

int DerivedNewtonCap(int num_variables) {
  return static_cast<int>(std::clamp<long>(2L * num_variables, 80L, kMaxSolverIterations));
}

int DerivedRowBudget(int num_variables, int num_rows) {
  return static_cast<int>(std::clamp<long>(static_cast<long>(num_variables) + num_rows, 1L, kMaxSolverIterations));
}

int DerivedGradientCap(double condition_number) {
  const double cap = std::ceil(3.0 * std::sqrt(std::max(condition_number, 1.0)));
  return static_cast<int>(std::clamp(cap, 300.0, static_cast<double>(kMaxSolverIterations)));
}

double FloatRoundingFloor(double condition_number, const Eigen::VectorXd& input_lower, const Eigen::VectorXd& input_upper) {
  constexpr double kFloatUnitRoundoff = 5.9604644775390625e-8;  // 2⁻²⁴
  return kFloatUnitRoundoff * condition_number * (0.5 * (input_upper - input_lower)).norm();
}

}  // namespace holdfast::gen
