#pragma once
/// @file
/// A closed-loop scenario: what happens to the vehicle (initial state, disturbance wrench, plant
/// mismatch, faults), for how long, with which controllers, and how the run is scored. Read from
/// a scenario file (TOML, docs/scenarios.md; the thesis experiments and the arm task are
/// scenarios/*.toml), the same format for single runs and for the cases of a campaign.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "holdfast/models/koch2017.hpp"
#include "holdfast/models/reach_alpha5.hpp"

namespace holdfast::validation {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using State = Eigen::Matrix<double, 12, 1>;  ///< the vehicle state [ν; η] every model shares

/// One term of the disturbance wrench w(t) (body frame, the model's w1 … w6), on the channels
/// of `channels` (1 on a channel it acts on, 0 elsewhere).
struct DisturbancePiece {
  enum class Kind { kConstant, kStep, kRamp, kSine, kSeries, kArm };
  Kind kind = Kind::kConstant;
  Vector6 channels = Vector6::Zero();
  double value = 0.0;      ///< constant, step: the level; ramp: the final level; sine: the amplitude [N, N m]
  double start = 0.0;      ///< step: switch time; ramp: start; sine: start; arm: task start [s]
  double end = 0.0;        ///< ramp: the time the level is reached [s]
  double period = 1.0;     ///< sine [s]
  double phase = 0.0;      ///< sine [rad]
  /// series: sample times (increasing) and values per channel (rows: samples, columns: w1 … w6),
  /// linearly interpolated, held before the first and after the last sample.
  std::vector<double> times;
  std::vector<Vector6> values;
  std::shared_ptr<const models::ArmTask> arm;  ///< arm: the task whose base wrench this is

  /// The piece at time t; `gravity_body` is the gravity direction in the body frame (the arm's
  /// wrench depends on the vehicle's attitude).
  Vector6 At(double t, const Eigen::Vector3d& gravity_body) const;
};

/// One simulated navigation sensor (docs/scenarios.md, "Sensors"): every 1/rate_hz seconds it
/// reads `states` (indices into the vehicle state [u v w p q r x y z φ θ ψ]) with Gaussian noise
/// of σ `sigma` per state; each reading arrives latency_s later, or is lost with probability
/// `dropout` (all its states at once, e.g. a DVL losing bottom lock).
struct SensorSpec {
  std::string name;          ///< imu, depth, dvl or fix
  std::vector<int> states;
  std::vector<double> sigma; ///< per state, model units (m, rad, m/s, rad/s)
  double rate_hz = 1.0;
  double latency_s = 0.0;
  double dropout = 0.0;
};

/// The sensor with its defaults (research/domain.md §3.3, a BlueROV2-class vehicle): imu
/// (φ θ ψ 0.5°, p q r 0.002 rad/s, 100 Hz), depth (z 0.02 m, 10 Hz), dvl (u v w 0.02 m/s, 5 Hz,
/// 10 % dropouts), fix (x y 0.02 m, 1 Hz, 0.4 s late: a visual or short-range acoustic fix).
SensorSpec DefaultSensor(const std::string& name);
/// The four default sensors, in that order.
std::vector<SensorSpec> DefaultSensors();

/// Faults and draws (docs/reliability.md §3): the keys of a campaign case, also in a scenario.
struct FaultSpec {
  std::string name;               ///< campaign case name ("" in a scenario)
  double parameter_spread = 0.0;  ///< each parameter group factor uniform in [1 − s, 1 + s]
  State noise_sigma = State::Zero();
  double noise_period = 0.2;      ///< [s]
  bool fail_thruster = false;     ///< one thruster stuck at 0 N
  std::string failed_thruster_name;  ///< its input name (e.g. "F3"); "" with fail_thruster: drawn per run
  int failed_thruster = -1;       ///< its index, set when the run knows the vehicle; −1: none (or drawn)
  bool failure_known = false;     ///< the controller is told which thruster failed (run-time bounds)
  /// Every generated controller's thrust is applied one sample after it is computed (as the
  /// ones whose spec has [estimator].computation_delay always are).
  bool computation_delay = false;
  double measurement_delay = 0.0; ///< [s]; with sensors: added to every sensor's latency
  /// Simulated navigation sensors; empty: the controllers measure the state (with noise_sigma,
  /// noise_period and measurement_delay).
  std::vector<SensorSpec> sensors;
  std::uint64_t seed = 1;         ///< of the draws of a single run (a campaign derives its own)

  bool Any() const {
    return parameter_spread > 0.0 || noise_sigma.cwiseAbs().maxCoeff() > 0.0 || fail_thruster || measurement_delay > 0.0 ||
           !sensors.empty() || computation_delay;
  }
};

/// PILIM's gains (Koch 2017 §3.2); absent from a scenario: derived from the vehicle's inertia
/// (docs/vehicles.md §5).
struct PilimGains {
  Vector6 pose_p;        ///< outer P on the body-frame pose error [1/s]
  Vector6 velocity_p;    ///< inner P on the velocity error [N s/m, N m s/rad]
  Vector6 velocity_i;    ///< inner I [N/m, N m/rad]
  Vector6 speed_limit;   ///< saturation of the velocity reference [m/s, rad/s]
  double thrust_limit;   ///< per thruster [N]
};

/// A scaling of the plant's parameters against the controller's model (model mismatch).
struct PlantScaling {
  double mass = 1.0;        ///< rigid-body mass and inertia
  double added_mass = 1.0;
  double damping = 1.0;     ///< linear and quadratic damping
  double buoyancy = 1.0;    ///< buoyancy (koch2017: net buoyancy)
  bool Any() const { return mass != 1.0 || added_mass != 1.0 || damping != 1.0 || buoyancy != 1.0; }
};

/// A controller of a scenario: `name` is open_loop, pilim or a generated controller's name;
/// `label` names its runs (run ids, summary.csv).
struct ScenarioController {
  std::string name, label;
};

struct Scenario {
  std::string path;            ///< the file, for messages ("" when built in code)
  std::string name;            ///< run ids and the summary: e.g. "pitch"
  std::string description;
  double duration = 40.0;      ///< recorded time [s]
  double plant_step = 1e-3;    ///< RK4 step [s]
  double pre_roll = 0.0;       ///< unrecorded run-in before t = 0 [s], a whole number of 0.2 s
  /// Before the pre-roll: the estimator controllers' filters run on the readings of the vehicle
  /// held at its initial state, the thrust at the initial thrust, before the controller is
  /// switched on (a navigation filter converges before station keeping engages) [s], a whole
  /// number of 0.2 s. The other controllers are off meanwhile.
  double estimator_warmup = 0.0;
  bool balance_initial_thrust = false;  ///< start with the thrust that balances w(0), not the trim
  State initial_state = State::Zero();
  std::vector<DisturbancePiece> disturbance;
  std::vector<double> certainties{1.0};  ///< preview certainty factors c of the generated controllers
  std::vector<ScenarioController> controllers;

  // Plant.
  std::string plant_vehicle;   ///< another vehicle file for the plant (model mismatch), "" = the controller's
  PlantScaling plant_scaling;
  double thruster_lag = 0.0;   ///< first-order thruster time constant in the plant [s], 0: none
  /// Thruster rate limit of the runs [N per 0.2 s], 0: none. PILIM slews at it; it names the
  /// runs and fills summary.csv's rate_limit_N (generated controllers carry their own limit).
  double rate_limit = 0.0;
  std::optional<PilimGains> pilim;

  FaultSpec faults;
  double settle_position = 0.01;     ///< settle band: |x|, |y|, |z| [m]
  double settle_angle_deg = 0.5;     ///< and |φ|, |θ|, |ψ| [deg]

  /// Gravity in the body frame of a vehicle at rest, level or at the given attitude: R(Θ)ᵀ (0, 0, g)
  /// = g (−sin θ, cos θ sin φ, cos θ cos φ) [m/s²] (the arm's wrench depends on it).
  Eigen::Vector3d LevelGravity() const;
  Eigen::Vector3d GravityBody(double roll, double pitch) const;
  /// w(t) with the given gravity direction (the plant: the vehicle's attitude) or level (the
  /// preview, which assumes the reference attitude).
  Vector6 Disturbance(double t, const Eigen::Vector3d& gravity_body) const;
  Vector6 Disturbance(double t) const { return Disturbance(t, LevelGravity()); }
  /// Whether w depends on the attitude (an arm piece).
  bool AttitudeDependent() const;
};

/// Reads and validates a scenario file; throws std::invalid_argument naming the file, the
/// field, the bad value and the fix. Relative paths in it (CSV series, vehicle files) are
/// resolved against the file's folder.
Scenario ParseScenarioFile(const std::string& path);
Scenario ParseScenarioText(const std::string& text, const std::string& path);

/// A scenario argument: a path to a .toml file, or the name of one in `scenarios_dir`.
std::string ResolveScenarioPath(const std::string& argument, const std::string& scenarios_dir);

}  // namespace holdfast::validation
