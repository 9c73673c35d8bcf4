#include "holdfast/gen/emit.hpp"

#include "holdfast/gen/solver_constants.hpp"
#include "holdfast/gen/unconstrained.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace holdfast::gen {
namespace {

/// Put before a source's first #include (the pragma must precede the intrinsics headers that Eigen
/// pulls in). GCC 12's AVX-512 intrinsics fill the unused lanes from _mm512_undefined_pd(), a
/// self-initialised variable, and GCC 12.1 and 12.2 (Debian 12's) report it as -Wmaybe-uninitialized /
/// -Wuninitialized wherever Eigen's packet min/max or extracts of a fixed-size vector inline (GCC
/// bug 105593): about 150 false warnings for the BlueROV2 controller under -march=native on an
/// AVX-512 machine, which a consumer's -Werror turns into a failed build. Silenced for that
/// compiler and instruction set only, for the generated file only.
constexpr const char* kAvx512WarningGuard =
    "\n// GCC 12.1/12.2 with AVX-512: false -Wmaybe-uninitialized from its own intrinsics headers (GCC bug 105593).\n"
    "#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12 && __GNUC_MINOR__ < 3 && defined(__AVX512F__)\n"
    "#pragma GCC diagnostic ignored \"-Wmaybe-uninitialized\"\n"
    "#pragma GCC diagnostic ignored \"-Wuninitialized\"\n"
    "#endif\n\n";

std::string AsFloatingLiteral(std::string text) {
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text;
}

class Emitter {
 public:
  explicit Emitter(const GeneratedController& g)
      : g_(g),
        is_float_(g.spec.scalar == ScalarType::kFloat),
        c_(ComputeSolverConstants(g.qp, g.spec.scalar, g.offset_free ? static_cast<int>(g.offset_free->channels.size()) : 0)) {
    c_.workspace_bytes = ControllerWorkspaceBytes(g);
  }

  /// A row vector whose entries may be ±infinity (absent row bounds), printed as ±kInfinity.
  void BoundArray(std::string& out, const std::string& name, const Eigen::VectorXd& v, const std::string& comment) const {
    out += fmt::format("// {}\n// Shape 1 x {}.\n", comment, v.size());
    out += fmt::format("constexpr Scalar {}[] = {{\n    ", name);
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      out += std::isinf(v(i)) ? (v(i) > 0 ? "kInfinity" : "-kInfinity") : Number(v(i));
      out += (i + 1 < v.size()) ? ", " : ",\n";
    }
    out += "};\n";
    out += fmt::format("static_assert(std::size({}) == {});\n\n", name, v.size());
  }

  /// The constraint rows' data (spec [[constraints]]), in the controller's scalar.
  void ConstraintArrays(std::string& out) const {
    const ConstraintRows& rows = *g_.constraints;
    const CondensedQp& qp = c_.stored;
    const int nz = qp.num_decision_variables(), ns = rows.num_slacks, nzs = nz + ns;
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(nzs, nzs), m = Eigen::MatrixXd::Zero(nzs, nzs);
    h.topLeftCorner(nz, nz) = qp.hessian;
    m.topLeftCorner(nz, nz) = qp.hessian_inverse;
    for (int k = 0; k < ns; ++k) {
      h(nz + k, nz + k) = rows.slack_quadratic(k);
      m(nz + k, nz + k) = 1.0 / rows.slack_quadratic(k);
    }
    out += "constexpr Scalar kInfinity = std::numeric_limits<Scalar>::infinity();\n\n";
    const Eigen::MatrixXd g = rows.matrix.leftCols(nz);
    Array(out, "kRowMatrix", g, "Constraint rows G: row_lower <= G U + o(z) <= row_upper, every row hard (constraints.hpp).");
    Array(out, "kRowInverseHessian", (qp.hessian_inverse * g.transpose()).transpose(),
          "H⁻¹ Gᵀ, column-major (one row of this array per row of G).");
    const Eigen::MatrixXd gram = g * qp.hessian_inverse * g.transpose();
    Array(out, "kRowGram", (0.5 * (gram + gram.transpose())).eval(), "G H⁻¹ Gᵀ (symmetric): the rows' Gram matrix in the metric of H⁻¹.");
    Array(out, "kRowParameterMap", rows.parameter_map, "o(z) = row_offset + this z, z = [x − x_p; x_ref − x_p; vec(preview); d̂].");
    Array(out, "kRowOffset", rows.offset.transpose(), "row_offset: c_x'(x_p + D_k) + c_u' F_trim.");
    BoundArray(out, "kRowLower", rows.lower, "Row lower bounds (-kInfinity: none) [row units].");
    BoundArray(out, "kRowUpper", rows.upper, "Row upper bounds (kInfinity: none) [row units].");
    Array(out, "kRowNorm1", g.cwiseAbs().rowwise().sum().transpose(),
          "Σ_k |G_rk|: the interior test's margin per unit of the minimiser's error.");
    if (ns > 0) {
      Eigen::VectorXd row_price = Eigen::VectorXd::Constant(rows.num_rows, std::numeric_limits<double>::infinity());
      for (int r = 0; r < rows.num_rows; ++r) {
        for (int k = 0; k < rows.num_soft_slacks; ++k) row_price(r) = rows.matrix(r, nz + k) != 0.0 ? rows.slack_price(k) : row_price(r);
      }
      BoundArray(out, "kRowPrice", row_price, "ρ of each row's slack (kInfinity: hard row).");
      // Past its limit, in the QP with every row hard, a row gives way: a soft row at ρ (the soft
      // QP over [U; s] follows), a hard row at its least-violation price (so a hard solve whose
      // rows cannot be met stops there instead of spending the step's rows budget on diverging
      // multipliers; the least-violation plan follows).
      Eigen::VectorXd row_limit = row_price;
      for (int r = 0; r < rows.num_rows; ++r) {
        for (int k = rows.num_soft_slacks; k < ns; ++k) row_limit(r) = rows.matrix(r, nz + k) != 0.0 ? rows.slack_price(k) : row_limit(r);
      }
      BoundArray(out, "kRowMultiplierLimit", row_limit,
                 "Largest multiplier of each row in the QP with every row hard: ρ for a soft row, the least-violation price for a hard one.");
      Array(out, "kSlackPrice", rows.slack_price.transpose(), "ρ: the slacks' l1 price, QP units (half the spec's weight).");
      Array(out, "kSlackUpper", rows.slack_upper.transpose(), "Largest slack [row units].");
      Array(out, "kSoftRowMatrix", rows.matrix, "G_s = [G, ±E] over [U; s]: +1 on a soft row's lower side, −1 on its upper side.");
      Array(out, "kSoftRowInverseHessian", (m * rows.matrix.transpose()).transpose(),
            "M_s G_sᵀ, column-major (one row of this array per row), M_s = blkdiag(H⁻¹, 1/q).");
      const Eigen::MatrixXd soft_gram = rows.matrix * m * rows.matrix.transpose();
      Array(out, "kSoftRowGram", (0.5 * (soft_gram + soft_gram.transpose())).eval(), "G_s M_s G_sᵀ (symmetric).");
      Array(out, "kSoftHessian", h, "H_s = blkdiag(H, q): the soft QP's Hessian over [U; s] (q: the slacks' quadratic price).");
      Array(out, "kSoftHessianInverse", m, "M_s = H_s⁻¹ = blkdiag(H⁻¹, 1/q).");
    }
  }

  /// The eigenvalue bound of the rows QP's Hessian, rounded down.
  double RowEigenvalueMin() const {
    double value = c_.eigenvalue_min;
    const ConstraintRows& rows = *g_.constraints;
    for (int k = 0; k < rows.num_slacks; ++k) value = std::min(value, rows.slack_quadratic(k) * (1.0 - 1e-9));
    return is_float_ ? static_cast<double>(std::nextafter(static_cast<float>(value), 0.0f)) : value;
  }

  std::string Number(double value) const {
    return is_float_ ? FormatFloat(static_cast<float>(value)) : FormatDouble(value);
  }

  /// constexpr array of a matrix, row-major, one matrix row per line, with its shape comment.
  void Array(std::string& out, const std::string& name, const Eigen::MatrixXd& m, const std::string& comment) const {
    out += fmt::format("// {}\n// Shape {} x {}, row-major.\n", comment, m.rows(), m.cols());
    out += fmt::format("constexpr Scalar {}[] = {{\n", name);
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      out += "    ";
      for (Eigen::Index j = 0; j < m.cols(); ++j) {
        if (!std::isfinite(m(i, j))) {
          throw std::runtime_error(fmt::format("EmitController(): {}({}, {}) is not finite. Fix: check the spec and the model",
                                               name, i, j));
        }
        out += Number(m(i, j));
        out += (j + 1 < m.cols()) ? ", " : ",\n";
      }
    }
    out += "};\n";
    out += fmt::format("static_assert(std::size({}) == {} * {});\n\n", name, m.rows(), m.cols());
  }

  /// The spec's file name without its folder (no host path in emitted files).
  std::string SpecFileName() const { return FileName(g_.spec.source_path); }

  std::string Banner() const {
    return fmt::format(
        "// Generated by holdfast-generate {} from spec {} (model {}). DO NOT EDIT.\n"
        "// Inputs digest (SHA-256 of generator version, model Jacobians and spec bytes): {}\n"
        "// Regenerate: holdfast-generate --spec specs/{} --out generated/{}\n",
        kGeneratorVersion, SpecFileName(), g_.model.name, g_.digest, SpecFileName(), g_.spec.name);
  }

  std::string Names(const std::vector<Signal>& signals, const std::vector<int>* subset = nullptr) const {
    std::string out;
    const size_t count = subset ? subset->size() : signals.size();
    for (size_t k = 0; k < count; ++k) {
      const size_t i = subset ? static_cast<size_t>((*subset)[k]) : k;
      out += fmt::format("\"{}\"{}", signals[i].name, k + 1 < count ? ", " : "");
    }
    return out;
  }

  std::string Header() const {
    const auto& qp = g_.qp;
    std::string out = Banner();
    out += "#pragma once\n";
    out += fmt::format(
        "/// @file\n"
        "/// MPC controller \"{}\" for model {} ({}).\n"
        "///\n"
        "///   min ½ UᵀHU + fᵀU  s.t.  lb ≤ U ≤ ub,   U = {} (thrust deviation from trim)\n"
        "///   f = Fx (x − x_p) + Fr (x_ref − x_p) + Fw vec(preview) + f0\n"
        "///\n"
        "/// Horizon N = {}, sample time Ts = {} s, {} decision variables{}, terminal weight {}.\n"
        "/// Step() runs one controller sample; see holdfast/runtime/mpc_step.hpp for its contract\n"
        "/// (always within the input bounds, never NaN, no heap, no exceptions).\n",
        g_.spec.name, g_.model.name, g_.model.summary, qp.blocked() ? "[v_0; …; v_{B−1}], one input per move block" : "[δu_0; …; δu_{N−1}]",
        qp.horizon, FormatDouble(g_.spec.sample_time), qp.num_decision_variables(),
        qp.blocked() ? fmt::format(" (move blocking: the input held over {} blocks of [{}] steps, δu_j = v_b for the steps j of "
                                   "block b, U = [v_0; …; v_{}])",
                                   qp.num_blocks, fmt::join(g_.spec.block_lengths, ", "), qp.num_blocks - 1)
                     : std::string(),
        g_.spec.terminal == TerminalWeight::kDare ? "DARE" : (g_.spec.terminal == TerminalWeight::kMatrix ? "from the spec" : "Q"));
    out += "\n#include <cstddef>\n\n";
    if (g_.estimator) out += "#include \"holdfast/runtime/estimated_step.hpp\"\n";
    out += "#include \"holdfast/runtime/mpc_step.hpp\"\n\n";
    out += fmt::format("namespace {} {{\n\n", g_.spec.cpp_namespace);
    out += fmt::format("using Scalar = {};\n\n", is_float_ ? "float" : "double");
    out += fmt::format("inline constexpr int kNumStates = {};\n", qp.num_states);
    out += fmt::format("inline constexpr int kNumInputs = {};\n", qp.num_inputs);
    out += fmt::format("inline constexpr int kNumPreviewed = {};     // previewed disturbance channels\n", qp.num_previewed);
    out += fmt::format("inline constexpr int kHorizon = {};\n", qp.horizon);
    if (qp.blocked()) {
      out += fmt::format("inline constexpr int kNumBlocks = {};     // move blocks: the input is held over each\n", qp.num_blocks);
      out += "inline constexpr int kNumDecisionVariables = kNumInputs * kNumBlocks;\n";
    } else {
      out += "inline constexpr int kNumDecisionVariables = kNumInputs * kHorizon;\n";
    }
    out += fmt::format("inline constexpr double kSampleTime = {};  // [s]\n", FormatDouble(g_.spec.sample_time));
    out += fmt::format("inline constexpr const char* kInputsDigest = \"{}\";\n\n", g_.digest);
    out += fmt::format("/// State order [{}]; units [{}].\n", Names(g_.model.states), Units(g_.model.states));
    out += fmt::format("inline constexpr const char* kStateNames[kNumStates] = {{{}}};\n", Names(g_.model.states));
    out += fmt::format("/// Input order; units [{}].\n", Units(g_.model.inputs));
    out += fmt::format("inline constexpr const char* kInputNames[kNumInputs] = {{{}}};\n", Names(g_.model.inputs));
    if (qp.num_previewed > 0) {
      out += "/// Disturbance channels of the preview, in the row order of PreviewMatrix.\n";
      out += fmt::format("inline constexpr const char* kPreviewedChannels[kNumPreviewed] = {{{}}};\n\n",
                         Names(g_.model.disturbances, &g_.spec.previewed_channels));
    }
    if (g_.offset_free) {
      out += fmt::format("inline constexpr int kNumEstimated = {};     // offset-free disturbance states\n",
                         g_.offset_free->channels.size());
      out += "/// Disturbance channels the offset-free observer estimates (the residual the preview misses).\n";
      out += fmt::format("inline constexpr const char* kEstimatedChannels[kNumEstimated] = {{{}}};\n\n",
                         Names(g_.model.disturbances, &g_.offset_free->channels));
    }
    if (g_.constraints) {
      const ConstraintRows& rows = *g_.constraints;
      out += fmt::format("inline constexpr int kNumRows = {};    // constraint rows ([[constraints]])\n", rows.num_rows);
      out += fmt::format("inline constexpr int kNumSlacks = {};  // one per constraint and step (the soft ones' first)\n", rows.num_slacks);
      out += "/// Constraint rows, in the order of the QP's rows: name[k=step] (.lower/.upper: a soft row's side).\n";
      out += "inline constexpr const char* kRowNames[kNumRows] = {";
      for (size_t i = 0; i < rows.row_names.size(); ++i) out += fmt::format("\"{}\"{}", rows.row_names[i], i + 1 < rows.row_names.size() ? ", " : "");
      out += "};\n";
      for (const std::string& line : rows.report) out += "// " + line + "\n";
    }
    {
      // MpcProblem's trailing parameters Nd, Nc, Ns, Nb, written up to the last one not at its default.
      std::vector<std::string> trailing{g_.offset_free ? "kNumEstimated" : "0", g_.constraints ? "kNumRows" : "0",
                                        g_.constraints ? "kNumSlacks" : "0", qp.blocked() ? "kNumBlocks" : ""};
      const auto is_default = [](const std::string& a) { return a == "0" || a.empty(); };
      while (!trailing.empty() && is_default(trailing.back())) trailing.pop_back();
      std::string args;
      for (const std::string& a : trailing) args += ", " + a;
      out += "using Problem = runtime::MpcProblem<Scalar, kNumStates, kNumInputs, kNumPreviewed, kHorizon" + args + ">;\n";
    }
    out += "using StateVector = Problem::StateVector;      ///< measured state or reference, model units\n";
    out += "using InputVector = Problem::InputVector;      ///< absolute thrust [input units]\n";
    out += "using PreviewMatrix = Problem::PreviewMatrix;  ///< column j = previewed disturbance at step j\n";
    out += "using Workspace = Problem::Workspace;          ///< caller-owned, one per controller instance\n\n";
    out += fmt::format(
        "/// Bytes of one Workspace: place it in static memory (.bss) on a microcontroller, not on the stack.\n"
        "/// Its layout does not depend on Eigen's vectorisation flags; this check catches a build\n"
        "/// whose runtime headers differ from the ones the controller was generated for.\n"
        "inline constexpr std::size_t kWorkspaceBytes = {};\n"
        "static_assert(sizeof(Workspace) == kWorkspaceBytes, \"{}: Workspace layout differs from the generated one: "
        "regenerate the controller with this holdfast runtime\");\n\n",
        c_.workspace_bytes, g_.spec.name);
    out += "/// The constant problem data (maps, Hessian, bounds, solver settings).\n";
    out += "const Problem& problem() noexcept;\n\n";
    out += "/// One controller sample: thrust for the measured state, the reference (x_p for station keeping\n"
           "/// at the operating point) and the previewed disturbance sequence (already scaled by the caller).\n"
           "[[nodiscard]] runtime::StepInfo Step(const StateVector& x_measured, const StateVector& x_reference,\n"
           "                                     const PreviewMatrix& preview, Workspace& workspace,\n"
           "                                     InputVector& thrust) noexcept;\n\n";
    out += "/// Forgets the warm start (after a pause or a mode switch).\n";
    out += "void Reset(Workspace& workspace) noexcept;\n\n";
    if (g_.estimator) out += EstimatorDeclarations();
    out += Descriptor();
    out += fmt::format("}}  // namespace {}\n", g_.spec.cpp_namespace);
    out += "\n// runtime::MpcStep for this Problem is compiled once, in the controller's source (explicit\n"
           "// instantiation): code that calls it on a copy of problem() does not compile the solver again.\n";
    out += "extern " + StepInstantiation();
    return out;
  }

  /// The explicit instantiation of runtime::MpcStep for this controller's Problem (global scope).
  std::string StepInstantiation() const {
    const std::string& n = g_.spec.cpp_namespace;
    return fmt::format(
        "template holdfast::runtime::StepInfo holdfast::runtime::MpcStep(const {0}::Problem&, const {0}::StateVector&,\n"
        "                                                              const {0}::StateVector&, const {0}::PreviewMatrix&,\n"
        "                                                              {0}::Workspace&, {0}::InputVector&) noexcept;\n",
        n);
  }

  /// The estimator's types and data accessor in the header (spec [estimator]).
  std::string EstimatorDeclarations() const {
    const EstimatorDesign& e = *g_.estimator;
    std::string std_list;
    const int states = static_cast<int>(g_.model.states.size());
    for (int i = 0; i < states; ++i) {
      std_list += fmt::format("{} {:.3g}{}", g_.model.states[static_cast<size_t>(i)].name, e.reference_posterior_std(i), i + 1 < states ? ", " : "");
    }
    if (g_.offset_free) {
      for (size_t k = 0; k < g_.offset_free->channels.size(); ++k) {
        std_list += fmt::format(", d_{} {:.3g}", g_.model.disturbances[static_cast<size_t>(g_.offset_free->channels[k])].name,
                                e.reference_posterior_std(states + static_cast<int>(k)));
      }
    }
    std::string out;
    out += "/// The multi-rate state estimator of the spec's [estimator] (holdfast/runtime/estimator.hpp): a\n"
           "/// Kalman filter on this controller's discrete model. Readings are state entries relative to the\n"
           "/// operating point x_p (problem().operating_state) with their noise variance and age in samples;\n"
           "/// the input of EstimatorPredict() is the applied thrust minus the trim (problem().trim_input) and\n"
           "/// its disturbance the mean over the coming sample, (w[k] + w[k+1]) / 2 of the preview's first two\n"
           "/// columns (the preview holds point samples). Step() takes x_p + the estimate.\n";
    out += fmt::format("/// Steady-state posterior std with every vehicle state read each sample (position 0.02 m, attitude\n"
                       "/// 0.5 deg, velocity 0.02 m/s, rate 0.002 rad/s): {}.\n",
                       std_list);
    out += fmt::format("inline constexpr int kEstimatorMaxDelay = {};  // oldest reading fused [samples]\n", g_.spec.estimator_max_delay);
    out += fmt::format("/// {}\n", g_.spec.estimator_computation_delay
                                         ? "The thrust StepWithReadings() returns is applied at the next sample (computation delay): it plans\n"
                                           "/// from the estimate predicted one sample ahead through the thrust applied meanwhile."
                                         : "The thrust StepWithReadings() returns is applied at this sample (no computation delay).");
    out += fmt::format("inline constexpr bool kComputationDelay = {};\n", g_.spec.estimator_computation_delay ? "true" : "false");
    if (g_.offset_free) {
      out += "/// The estimator's state is [x - x_p; d]: the controller's states and its kNumEstimated disturbance\n"
             "/// states (StepWithReadings() steps on both; the built-in observer does not run).\n";
      out += "inline constexpr int kEstimatorStates = kNumStates + kNumEstimated;\n";
    } else {
      out += "inline constexpr int kEstimatorStates = kNumStates;\n";
    }
    out += "using EstimatorModel = runtime::EstimatorModel<Scalar, kEstimatorStates, kNumInputs, kNumPreviewed>;\n";
    out += "using EstimatorWorkspace = runtime::EstimatorWorkspace<Scalar, kEstimatorStates, kNumInputs, kNumPreviewed, kEstimatorMaxDelay>;\n";
    out += "using Reading = runtime::Reading<Scalar>;\n";
    out += "/// The estimator's constant data (A, B, W_p, e, Q, P0, gate).\n";
    out += "const EstimatorModel& estimator_model() noexcept;\n\n";
    out += "/// One controller sample on sensor readings (holdfast/runtime/estimated_step.hpp): fuses the\n"
           "/// readings that arrived since the last call, steps on x_p + the estimate and predicts the\n"
           "/// estimator to the next sample with the thrust returned. EstimatorReset() the estimator and\n"
           "/// Reset() the controller before the first call; `estimator_info` may be null.\n"
           "[[nodiscard]] runtime::StepInfo StepWithReadings(const Reading* readings, int count, const StateVector& x_reference,\n"
           "                                                 const PreviewMatrix& preview, EstimatorWorkspace& estimator,\n"
           "                                                 Workspace& workspace, InputVector& thrust,\n"
           "                                                 runtime::EstimatorInfo* estimator_info) noexcept;\n\n";
    return out;
  }

  /// The traits struct generic code takes as a template parameter (holdfast-validate, the
  /// benchmarks, the fuzz driver, the target images): everything about this controller in one type.
  std::string Descriptor() const {
    const auto& qp = g_.qp;
    const int vehicle_states = g_.spec.thruster_time_constant > 0.0 ? qp.num_states - qp.num_inputs : qp.num_states;
    std::string preview_indices;
    for (size_t k = 0; k < g_.spec.previewed_channels.size(); ++k) {
      preview_indices += fmt::format("{}{}", g_.spec.previewed_channels[k], k + 1 < g_.spec.previewed_channels.size() ? ", " : "");
    }
    std::string out;
    out += fmt::format("/// Units of the states and inputs, in the order of kStateNames / kInputNames.\n");
    out += fmt::format("inline constexpr const char* kStateUnits[kNumStates] = {{{}}};\n", QuotedUnits(g_.model.states));
    out += fmt::format("inline constexpr const char* kInputUnits[kNumInputs] = {{{}}};\n", QuotedUnits(g_.model.inputs));
    if (qp.num_previewed > 0) {
      out += "/// Model disturbance channel (0-based, w1 = 0) of each PreviewMatrix row.\n";
      out += fmt::format("inline constexpr int kPreviewedChannelIndices[kNumPreviewed] = {{{}}};\n", preview_indices);
    }
    out += "\n/// This controller as one type, for generic code (holdfast-validate, benchmarks, fuzzing, target\n"
           "/// images): template <typename Controller> … Controller::Step(…).\n";
    out += "struct Descriptor {\n";
    out += fmt::format("  static constexpr const char* kName = \"{}\";\n", g_.spec.name);
    out += fmt::format("  static constexpr const char* kSpecFile = \"{}\";      ///< the spec's file name\n", SpecFileName());
    out += fmt::format("  static constexpr const char* kModelName = \"{}\";     ///< [model].name of the spec\n", g_.spec.model_name);
    out += fmt::format("  static constexpr const char* kVehicleFile = \"{}\";   ///< the vehicle file's name, \"\" for a compiled model\n",
                       FileName(g_.spec.vehicle_file));
    out += "  static constexpr const char* kInputsDigest = " + g_.spec.cpp_namespace + "::kInputsDigest;\n";
    out += "  using Scalar = " + g_.spec.cpp_namespace + "::Scalar;\n";
    out += "  using Problem = " + g_.spec.cpp_namespace + "::Problem;\n";
    out += "  using StateVector = " + g_.spec.cpp_namespace + "::StateVector;\n";
    out += "  using InputVector = " + g_.spec.cpp_namespace + "::InputVector;\n";
    out += "  using PreviewMatrix = " + g_.spec.cpp_namespace + "::PreviewMatrix;\n";
    out += "  using Workspace = " + g_.spec.cpp_namespace + "::Workspace;\n";
    out += "  static constexpr int kNumStates = " + g_.spec.cpp_namespace + "::kNumStates;\n";
    out += fmt::format("  static constexpr int kNumVehicleStates = {};  ///< leading states of the vehicle; the rest: delivered thrust\n",
                       vehicle_states);
    out += "  static constexpr int kNumInputs = " + g_.spec.cpp_namespace + "::kNumInputs;\n";
    out += "  static constexpr int kNumPreviewed = " + g_.spec.cpp_namespace + "::kNumPreviewed;\n";
    out += fmt::format("  static constexpr int kNumEstimated = {};  ///< offset-free disturbance states\n",
                       g_.offset_free ? g_.offset_free->channels.size() : 0);
    out += "  static constexpr int kHorizon = " + g_.spec.cpp_namespace + "::kHorizon;\n";
    out += fmt::format("  static constexpr int kNumRows = {};  ///< constraint rows ([[constraints]]), 0: box only\n",
                       g_.constraints ? g_.constraints->num_rows : 0);
    out += fmt::format("  static constexpr int kNumSlacks = {};  ///< slacks: one per constraint and step\n",
                       g_.constraints ? g_.constraints->num_slacks : 0);
    out += "  static constexpr int kNumDecisionVariables = " + g_.spec.cpp_namespace + "::kNumDecisionVariables;\n";
    out += "  static constexpr double kSampleTime = " + g_.spec.cpp_namespace + "::kSampleTime;  ///< [s]\n";
    out += fmt::format("  static constexpr double kThrusterTimeConstant = {};  ///< predicted thruster lag [s], 0: none\n",
                       FormatDouble(g_.spec.thruster_time_constant));
    out += fmt::format("  static constexpr bool kRateLimited = {};\n", g_.spec.rate_limit.size() > 0 ? "true" : "false");
    out += "  static constexpr std::size_t kWorkspaceBytes = " + g_.spec.cpp_namespace + "::kWorkspaceBytes;\n";
    out += "  static constexpr const char* const* kStateNames = " + g_.spec.cpp_namespace + "::kStateNames;\n";
    out += "  static constexpr const char* const* kStateUnits = " + g_.spec.cpp_namespace + "::kStateUnits;\n";
    out += "  static constexpr const char* const* kInputNames = " + g_.spec.cpp_namespace + "::kInputNames;\n";
    out += "  static constexpr const char* const* kInputUnits = " + g_.spec.cpp_namespace + "::kInputUnits;\n";
    out += std::string("  static constexpr const int* kPreviewedChannelIndices = ") +
           (qp.num_previewed > 0 ? g_.spec.cpp_namespace + "::kPreviewedChannelIndices" : std::string("nullptr")) + ";\n";
    out += "  static const Problem& problem() noexcept { return " + g_.spec.cpp_namespace + "::problem(); }\n";
    out += "  [[nodiscard]] static runtime::StepInfo Step(const StateVector& x_measured, const StateVector& x_reference,\n"
           "                                            const PreviewMatrix& preview, Workspace& workspace,\n"
           "                                            InputVector& thrust) noexcept {\n";
    out += "    return " + g_.spec.cpp_namespace + "::Step(x_measured, x_reference, preview, workspace, thrust);\n  }\n";
    out += "  static void Reset(Workspace& workspace) noexcept { " + g_.spec.cpp_namespace + "::Reset(workspace); }\n";
    if (g_.estimator) {
      const std::string& n = g_.spec.cpp_namespace;
      out += "  // The multi-rate estimator of [estimator] (holdfast/runtime/estimator.hpp).\n";
      out += "  static constexpr bool kHasEstimator = true;\n";
      out += "  static constexpr int kEstimatorMaxDelay = " + n + "::kEstimatorMaxDelay;\n";
      out += "  static constexpr int kEstimatorStates = " + n + "::kEstimatorStates;  ///< kNumStates + kNumEstimated\n";
      out += "  static constexpr bool kComputationDelay = " + n + "::kComputationDelay;  ///< thrust applied at the next sample\n";
      out += "  using EstimatorModel = " + n + "::EstimatorModel;\n";
      out += "  using EstimatorWorkspace = " + n + "::EstimatorWorkspace;\n";
      out += "  static const EstimatorModel& estimator_model() noexcept { return " + n + "::estimator_model(); }\n";
      out += "  using Reading = " + n + "::Reading;\n";
      out += "  [[nodiscard]] static runtime::StepInfo StepWithReadings(const Reading* readings, int count, const StateVector& x_reference,\n"
             "                                                        const PreviewMatrix& preview, EstimatorWorkspace& estimator,\n"
             "                                                        Workspace& workspace, InputVector& thrust,\n"
             "                                                        runtime::EstimatorInfo* estimator_info) noexcept {\n";
      out += "    return " + n + "::StepWithReadings(readings, count, x_reference, preview, estimator, workspace, thrust, estimator_info);\n  }\n";
    }
    out += "};\n\n";
    return out;
  }

  static std::string FileName(const std::string& path) {
    const size_t slash = path.find_last_of("/\\");
    return slash == std::string::npos ? path : path.substr(slash + 1);
  }

  std::string QuotedUnits(const std::vector<Signal>& signals) const {
    std::string out;
    for (size_t i = 0; i < signals.size(); ++i) out += fmt::format("\"{}\"{}", signals[i].unit, i + 1 < signals.size() ? ", " : "");
    return out;
  }

  std::string Units(const std::vector<Signal>& signals) const {
    std::string out;
    for (size_t i = 0; i < signals.size(); ++i) out += fmt::format("{}{}", signals[i].unit, i + 1 < signals.size() ? ", " : "");
    return out;
  }

  std::string Source() const {
    const auto& qp = c_.stored;  // the data as stored in the controller's scalar
    const int nz = qp.num_decision_variables();
    std::string out = Banner();
    out += kAvx512WarningGuard;
    out += fmt::format("#include \"{0}/{0}.hpp\"\n\n#include <iterator>\n{1}\n", g_.spec.name, g_.constraints ? "#include <limits>\n" : "");
    out += fmt::format("namespace {} {{\nnamespace {{\n\n", g_.spec.cpp_namespace);
    Array(out, "kOperatingState", g_.spec.operating_state.transpose(), "Linearisation point x_p [state units].");
    Array(out, "kTrimInput", g_.trim.input.transpose(),
          fmt::format("Trim input F_trim at x_p [input units]; equilibrium residual {:.3g}.", g_.trim.residual));
    Array(out, "kInputLower", g_.input_lower.transpose(), "Absolute input lower bounds [input units].");
    Array(out, "kInputUpper", g_.input_upper.transpose(), "Absolute input upper bounds [input units].");
    Eigen::VectorXd lb(nz), ub(nz);
    for (int j = 0; j < qp.num_blocks; ++j) {
      lb.segment(j * qp.num_inputs, qp.num_inputs) = g_.input_lower - g_.trim.input;
      ub.segment(j * qp.num_inputs, qp.num_inputs) = g_.input_upper - g_.trim.input;
    }
    if (g_.spec.rate_limit.size() > 0) {
      Array(out, "kRateLimit", g_.spec.rate_limit.transpose(),
            "Rate limit |F[k] − F[k−1]| per sample [input units] (docs/solver.md, \"Rate limits\").");
    }
    Array(out, "kDeviationLower", lb.transpose(), "lb = tile(lower − F_trim) over the horizon [input units].");
    Array(out, "kDeviationUpper", ub.transpose(), "ub = tile(upper − F_trim) over the horizon [input units].");
    if (qp.blocked()) {
      out += fmt::format("/// First prediction step of each move block (the input is held until the next one starts).\n"
                         "constexpr int kBlockStart[] = {{{}}};\n"
                         "static_assert(std::size(kBlockStart) == kNumBlocks, \"one first step per block\");\n\n",
                         fmt::join(qp.block_start, ", "));
    }
    Array(out, "kHessian", qp.hessian, "Condensed Hessian H = Γᵀ Q̄ Γ + R̄ (eqs. 3.8/3.11), symmetric positive definite.");
    Array(out, "kHessianInverse", qp.hessian_inverse, "H⁻¹, for the unconstrained minimiser and the active-set solves.");
    Array(out, "kStateMap", qp.state_map, "Fx = Γᵀ Q̄ Φ: f += Fx (x − x_p).");
    Array(out, "kReferenceMap", qp.reference_map, "Fr = −Γᵀ Q̄ (1_N ⊗ I): f += Fr (x_ref − x_p).");
    if (qp.num_previewed > 0) {
      Array(out, "kPreviewMap", qp.preview_map, "Fw = Γᵀ Q̄ Λ: f += Fw vec(preview), step-major.");
    }
    Array(out, "kConstantTerm", qp.constant_term.transpose(),
          g_.offset_free ? "f0 = Γᵀ Q̄ D + F_s t0 (affine term of the linearisation and of the input target)."
                         : "f0 = Γᵀ Q̄ D (the affine term of the linearisation).");
    if (g_.offset_free) {
      const OffsetFreeDesign& of = *g_.offset_free;
      Array(out, "kDisturbanceMap", qp.disturbance_map, "Fd = Γᵀ Q̄ Λ_d + F_s Td: f += Fd d̂ (offset-free).");
      Array(out, "kObserverState", g_.discrete.state, "Observer prediction: A (discrete state matrix).");
      Array(out, "kObserverInput", g_.discrete.input, "Observer prediction: B.");
      if (qp.num_previewed > 0) {
        Eigen::MatrixXd Wp(qp.num_states, qp.num_previewed);
        for (int c = 0; c < qp.num_previewed; ++c) Wp.col(c) = g_.discrete.disturbance.col(g_.spec.previewed_channels[static_cast<size_t>(c)]);
        Array(out, "kObserverPreview", Wp, "Observer prediction: W_p (previewed channels).");
      }
      Array(out, "kObserverDisturbance", of.disturbance_input, "Observer prediction: W_d (estimated channels).");
      Array(out, "kObserverAffine", g_.discrete.affine.transpose(), "Observer prediction: e (affine term).");
      Array(out, "kObserverStateGain", of.observer_state_gain,
            fmt::format("Steady-state Kalman gain L_x (filter form); error dynamics spectral radius {:.6g}.", of.observer_spectral_radius));
      Array(out, "kObserverDisturbanceGain", of.observer_disturbance_gain, "Steady-state Kalman gain L_d.");
    }
    const UnconstrainedMap& unc = c_.unconstrained;
    // Column-major (one row of this array per column of K): the step sums z_j K_{:,j} and skips
    // the exact zeros of z (a zero reference, unpreviewed channels), reading only those columns.
    Array(out, "kUnconstrainedMap", unc.map.transpose(),
          "K = −H⁻¹ [Fx Fr Fw Fd], column-major: U_unc = K z + k0, z = [x − x_p; x_ref − x_p; vec(preview); d̂] (common case).");
    Array(out, "kUnconstrainedConstant", unc.constant.transpose(), "k0 = −H⁻¹ f0.");
    Array(out, "kUnconstrainedColumnError", unc.column_error.transpose(),
          "c_j: |fl(K z + k0) − U_unc| ≤ Σ c_j |z_j| + c_0 componentwise (rounding of the map and of its evaluation).");
    Array(out, "kLinearTermColumnError", c_.linear_term_column_error.transpose(),
          "d_j: |fl(f) − f| ≤ Σ d_j |z_j| + d_0 componentwise, f = F z + f0 as the step forms it (the linear-term path).");
    if (g_.estimator) {
      const EstimatorDesign& e = *g_.estimator;
      Array(out, "kEstimatorState", e.state, "Estimator prediction: A (discrete state matrix).");
      Array(out, "kEstimatorInput", e.input, "Estimator prediction: B (input: thrust deviation from trim).");
      if (qp.num_previewed > 0) Array(out, "kEstimatorPreview", e.preview, "Estimator prediction: W_p (previewed channels).");
      Array(out, "kEstimatorAffine", e.affine.transpose(), "Estimator prediction: e (affine term).");
      Array(out, "kEstimatorProcessNoise", e.process_noise,
            g_.offset_free ? "Q = blkdiag(W diag(wrench_noise^2) W^T + diag(state_noise^2), diag(disturbance_noise)) ([estimator], [offset_free])."
                           : "Q = W diag(wrench_noise^2) W^T + diag(state_noise^2) ([estimator]).");
      Array(out, "kEstimatorInitialVariance", e.initial_variance.transpose(),
            g_.offset_free ? "diag P0 = [initial_std^2, 100 disturbance_noise] ([estimator], [offset_free])." : "diag P0 = initial_std^2 ([estimator]).");
      out += fmt::format("constexpr EstimatorModel kEstimatorModel{{kEstimatorState, kEstimatorInput, {}, kEstimatorAffine,\n"
                         "                                       kEstimatorProcessNoise, kEstimatorInitialVariance, {}}};\n\n",
                         qp.num_previewed > 0 ? "kEstimatorPreview" : "nullptr", Number(g_.spec.estimator_gate));
    }
    if (g_.constraints) ConstraintArrays(out);
    out += "constexpr Problem MakeProblem() {\n  Problem p{};\n";
    out += "  p.operating_state = kOperatingState;\n  p.trim_input = kTrimInput;\n";
    out += "  p.input_lower = kInputLower;\n  p.input_upper = kInputUpper;\n";
    out += "  p.deviation_lower = kDeviationLower;\n  p.deviation_upper = kDeviationUpper;\n";
    if (g_.spec.rate_limit.size() > 0) out += "  p.rate_limit = kRateLimit;\n";
    if (qp.blocked()) out += "  p.block_start = kBlockStart;\n";
    out += "  p.hessian = kHessian;\n  p.hessian_inverse = kHessianInverse;\n";
    out += "  p.state_map = kStateMap;\n  p.reference_map = kReferenceMap;\n";
    out += fmt::format("  p.preview_map = {};\n", qp.num_previewed > 0 ? "kPreviewMap" : "nullptr");
    out += "  p.constant_term = kConstantTerm;\n";
    out += "  p.unconstrained_map = kUnconstrainedMap;\n  p.unconstrained_constant = kUnconstrainedConstant;\n";
    out += "  p.unconstrained_column_error = kUnconstrainedColumnError;\n";
    out += fmt::format("  p.unconstrained_constant_error = {};\n", Number(unc.constant_error));
    out += "  p.linear_term_column_error = kLinearTermColumnError;\n";
    out += fmt::format("  p.linear_term_constant_error = {};\n", Number(c_.linear_term_constant_error));
    if (g_.offset_free) {
      out += "  p.disturbance_map = kDisturbanceMap;\n  p.observer_state = kObserverState;\n";
      out += "  p.observer_input = kObserverInput;\n";
      out += fmt::format("  p.observer_preview = {};\n", qp.num_previewed > 0 ? "kObserverPreview" : "nullptr");
      out += "  p.observer_disturbance = kObserverDisturbance;\n  p.observer_affine = kObserverAffine;\n";
      out += "  p.observer_state_gain = kObserverStateGain;\n  p.observer_disturbance_gain = kObserverDisturbanceGain;\n";
    }
    out += fmt::format("  p.eigenvalue_min = {};  // λ_min(H) rounded down by 1e-9 relative{} (a rigorous lower bound)\n",
                       Number(c_.eigenvalue_min), is_float_ ? ", of H as stored in float, then down into float" : "");
    out += fmt::format("  p.eigenvalue_max = {};  // λ_max(H) rounded up by 1e-9 relative{}\n", Number(c_.eigenvalue_max),
                       is_float_ ? ", of H as stored in float, then up into float" : "");
    out += fmt::format("  p.hessian_norm = {};  // ≥ ‖H‖∞ = max_i Σ_j |H_ij| (the certificate's rounding term)\n",
                       Number(c_.hessian_norm));
    out += fmt::format("  p.max_newton_iterations = {};\n", g_.spec.max_newton_iterations);
    out += fmt::format("  p.max_gradient_iterations = {};\n", g_.spec.max_gradient_iterations);
    out += fmt::format("  p.tolerance = {};  // bound on |U − U*|₂ [input units]\n", Number(g_.spec.tolerance));
    if (g_.constraints) {
      out += fmt::format("  p.max_row_iterations = {};  // rows iterations of one step in all (its rows solves together){}\n",
                         g_.spec.max_row_iterations, g_.row_budget_derived ? ", derived: Nu·N + Nc" : "");
      out += "  p.row_matrix = kRowMatrix;\n  p.row_inverse_hessian = kRowInverseHessian;\n  p.row_gram = kRowGram;\n";
      out += "  p.row_parameter_map = kRowParameterMap;\n  p.row_offset = kRowOffset;\n";
      out += "  p.row_lower = kRowLower;\n  p.row_upper = kRowUpper;\n  p.row_norm1 = kRowNorm1;\n";
      if (g_.constraints->num_slacks > 0) {
        out += "  p.row_price = kRowPrice;\n  p.row_multiplier_limit = kRowMultiplierLimit;\n";
        out += "  p.slack_price = kSlackPrice;\n  p.slack_upper = kSlackUpper;\n";
        out += fmt::format("  p.num_soft_slacks = {};  // the rest are hard rows' (least violation when infeasible)\n",
                           g_.constraints->num_soft_slacks);
        out += "  p.soft_row_matrix = kSoftRowMatrix;\n  p.soft_row_inverse_hessian = kSoftRowInverseHessian;\n";
        out += "  p.soft_row_gram = kSoftRowGram;\n";
        out += "  p.soft_hessian = kSoftHessian;\n  p.soft_hessian_inverse = kSoftHessianInverse;\n";
        out += fmt::format("  p.soft_eigenvalue_min = {};  // ≤ λ_min(H_s) (the rows solver's certificate estimate)\n",
                           Number(RowEigenvalueMin()));
      }
    }
    out += "  return p;\n}\n\nconstexpr Problem kProblem = MakeProblem();\n\n}  // namespace\n\n";
    out += "const Problem& problem() noexcept { return kProblem; }\n\n";
    out += "runtime::StepInfo Step(const StateVector& x_measured, const StateVector& x_reference, const PreviewMatrix& preview,\n"
           "                       Workspace& workspace, InputVector& thrust) noexcept {\n"
           "  return runtime::MpcStep(kProblem, x_measured, x_reference, preview, workspace, thrust);\n}\n\n";
    out += "void Reset(Workspace& workspace) noexcept { runtime::MpcReset(workspace); }\n\n";
    if (g_.estimator) {
      out += "const EstimatorModel& estimator_model() noexcept { return kEstimatorModel; }\n\n";
      out += "runtime::StepInfo StepWithReadings(const Reading* readings, int count, const StateVector& x_reference,\n"
             "                                   const PreviewMatrix& preview, EstimatorWorkspace& estimator, Workspace& workspace,\n"
             "                                   InputVector& thrust, runtime::EstimatorInfo* estimator_info) noexcept {\n"
             "  return runtime::EstimatedStep<kComputationDelay>(kProblem, kEstimatorModel, readings, count, x_reference, preview,\n"
             "                                                   estimator, workspace, thrust, estimator_info);\n}\n\n";
    }
    out += fmt::format("}}  // namespace {}\n\n", g_.spec.cpp_namespace);
    out += StepInstantiation();
    return out;
  }

  std::string Cmake() const {
    const std::string& n = g_.spec.name;
    return fmt::format(
        "# Generated by holdfast-generate {0}. DO NOT EDIT.\n"
        "# Controller {1}: depends on the holdfast runtime (and so Eigen) only.\n"
        "add_library(holdfast_generated_{1} STATIC {1}.cpp)\n"
        "add_library(holdfast::{1} ALIAS holdfast_generated_{1})\n"
        "target_include_directories(holdfast_generated_{1} PUBLIC\n"
        "  $<BUILD_INTERFACE:${{CMAKE_CURRENT_SOURCE_DIR}}/..> $<INSTALL_INTERFACE:include>)\n"
        "target_link_libraries(holdfast_generated_{1} PUBLIC holdfast::runtime)\n"
        "target_compile_features(holdfast_generated_{1} PUBLIC cxx_std_17)\n"
        "target_compile_options(holdfast_generated_{1} PRIVATE\n"
        "  \"$<$<CXX_COMPILER_ID:GNU,Clang>:-fno-exceptions;-fno-rtti;-Wall;-Wextra;-Wpedantic;-Wshadow>\")\n"
        "set_target_properties(holdfast_generated_{1} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME {1})\n",
        kGeneratorVersion, n);
  }

 private:
  const GeneratedController& g_;
  bool is_float_;
  SolverConstants c_;
};

}  // namespace

std::string FormatDouble(double value) {
  if (!std::isfinite(value)) throw std::invalid_argument(fmt::format("FormatDouble(): {} is not finite", value));
  return AsFloatingLiteral(fmt::format("{}", value));
}

std::string FormatFloat(float value) {
  if (!std::isfinite(value)) throw std::invalid_argument(fmt::format("FormatFloat(): {} is not finite", value));
  return AsFloatingLiteral(fmt::format("{}", value)) + "f";
}

std::vector<EmittedFile> EmitController(const GeneratedController& controller) {
  const Emitter e(controller);
  const std::string& n = controller.spec.name;
  return {{n + ".hpp", e.Header()}, {n + ".cpp", e.Source()}, {"CMakeLists.txt", e.Cmake()}};
}

}  // namespace holdfast::gen
