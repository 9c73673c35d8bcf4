#pragma once
/// @file
/// The controller spec: what a user writes in a TOML file (docs/spec.md) to generate one MPC
/// controller. ParseSpec() validates everything at the boundary and throws
/// std::invalid_argument naming the file, the field, the bad value and the fix.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace holdfast::gen {

/// How the terminal state x[k+N] is weighted.
enum class TerminalWeight {
  kStageWeight,  ///< Qt = Q ("Q", the thesis choice)
  kDare,         ///< Qt = P of the discrete algebraic Riccati equation (infinite-horizon LQR cost)
  kMatrix,       ///< Qt given in the spec
};

/// Scalar type of the emitted controller.
enum class ScalarType { kDouble, kFloat };

/// One [[constraints]] entry (docs/spec.md): lower ≤ cₓᵀ x_k + c_uᵀ u_k ≤ upper on the
/// predicted states x_k and the absolute inputs u_k, for k = first_step … last_step.
struct ConstraintSpec {
  std::string name;                   ///< for messages and the emitted row names
  Eigen::VectorXd state_coefficients; ///< cₓ (nx) [per state unit]
  Eigen::VectorXd input_coefficients; ///< c_u (nu) [per input unit]
  double lower = 0.0, upper = 0.0;    ///< ±infinity: that side is absent
  int first_step = 0, last_step = 0;  ///< prediction steps (states 1…N, inputs 0…N−1)
  bool soft = false;
  /// Soft only: ℓ1 price per unit of violation and the quadratic one per unit², in the units of
  /// the cost J (Σ xᵀQx + uᵀRu); 0: derived by the generator (docs/spec.md, penalty-weight rule).
  double weight = 0.0;
  double quadratic_weight = 0.0;
  /// Soft only: the largest violation of the unconstrained plan the derived weight is sized to
  /// remove entirely [row units]; 0: the row's range (upper − lower) when finite, else 1.
  double design_violation = 0.0;
};

/// A validated controller spec. Dimensions follow the model named in `model_name`.
struct ControllerSpec {
  std::string source_path;       ///< the spec file, as given (used in messages only)
  std::string source_text;       ///< the spec file's bytes (hashed into the emitted banner)

  std::string name;              ///< controller name: folder generated/<name>, namespace suffix
  std::string cpp_namespace;     ///< full C++ namespace of the emitted code
  ScalarType scalar = ScalarType::kDouble;

  std::string model_name;        ///< a name known to models/registry.hpp, or "fossen"
  std::string vehicle_file;      ///< model "fossen": the vehicle file, resolved against the spec's folder
  double thruster_time_constant = 0.0;  ///< > 0: predict with first-order thruster lag [s]

  Eigen::VectorXd operating_state;   ///< x_p, linearisation state [model state units]
  double sample_time = 0.0;          ///< Ts [s]
  int horizon = 0;                   ///< N, prediction steps
  /// Move blocking ([horizon].blocks): the input is held over each block of this many steps (sum N);
  /// empty: every step is its own block.
  std::vector<int> block_lengths;

  Eigen::MatrixXd state_weight;      ///< Q (nx × nx), symmetric positive semidefinite
  Eigen::MatrixXd input_weight;      ///< R (nu × nu), symmetric positive definite
  TerminalWeight terminal = TerminalWeight::kStageWeight;
  Eigen::MatrixXd terminal_weight;   ///< Qt when terminal == kMatrix

  Eigen::VectorXd input_lower;       ///< absolute actuator bounds [input units]
  Eigen::VectorXd input_upper;
  std::vector<int> disabled_inputs;  ///< inputs fixed at 0 (failed or unused actuators)
  Eigen::VectorXd rate_limit;        ///< |F[k] − F[k−1]| per sample [input units]; empty: none

  std::vector<int> previewed_channels;  ///< disturbance channels the controller is told about

  /// Offset-free MPC (optional [offset_free]): a constant disturbance state d on these channels,
  /// estimated by a steady-state Kalman filter, and a steady-state target (x_s, u_s).
  bool offset_free = false;
  std::vector<int> estimated_channels;      ///< disturbance channels of d
  Eigen::VectorXd state_noise;              ///< process noise variance on x (nx)
  Eigen::VectorXd disturbance_noise;        ///< process noise variance on d (per estimated channel)
  Eigen::VectorXd measurement_noise;        ///< measurement noise variance on x (nx)

  /// Multi-rate state estimator (optional [estimator]; runtime/estimator.hpp): a Kalman filter
  /// on the controller's discrete model for sensors that read states directly.
  bool estimator = false;
  Eigen::VectorXd estimator_wrench_noise;  ///< σ of the unmodelled wrench, held over a sample, per disturbance channel
  Eigen::VectorXd estimator_state_noise;   ///< σ added per sample on each state [state units]
  Eigen::VectorXd estimator_initial_std;   ///< σ of each state after a reset [state units]
  int estimator_max_delay = 0;             ///< age of the oldest reading fused [samples]
  double estimator_gate = 0.0;             ///< innovation gate [σ]; 0: none
  /// The thrust computed at sample k is applied at k + 1 (one sample of computation delay): the
  /// step plans from the estimate predicted one sample ahead through the thrust being applied.
  bool estimator_computation_delay = false;

  std::vector<ConstraintSpec> constraints;  ///< [[constraints]]: state and output rows (empty: box only)

  int max_newton_iterations = 0;     ///< solver cap, active-set (Newton) phase; kDerivedCap: Generate() derives it
  int max_gradient_iterations = 0;   ///< solver cap, accelerated projected-gradient phase; kDerivedCap: derived
  /// With [[constraints]]: the rows iterations of one step in all (every rows solve of the step
  /// together); kDerivedCap: Nu·N + the number of rows.
  int max_row_iterations = 0;
  double tolerance = 0.0;            ///< solver termination: bound on |U − U*|₂ [input units]
  /// float only: generate even when the float rounding floor estimate exceeds the tolerance
  /// (steps near that floor then end at the caps or as kSolvedInaccurate; docs/spec.md).
  bool accept_float_rounding = false;
};

/// A [solver] cap left out of the spec: Generate() derives it from the problem (docs/spec.md).
inline constexpr int kDerivedCap = -1;

/// Reads and validates the spec at `path`. Throws std::invalid_argument on any error.
ControllerSpec ParseSpecFile(const std::string& path);

/// Validates spec text (as if read from `path`). Throws std::invalid_argument on any error.
ControllerSpec ParseSpecText(const std::string& text, const std::string& path);

}  // namespace holdfast::gen
