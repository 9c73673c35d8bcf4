// The plant side of a closed-loop run (vehicle_run.hpp), included by closed_loop_plant_6.cpp and
// closed_loop_plant_8.cpp, which compile it for 6 and 8 thrusters (two files: two compile jobs):
//   - plant: the controller's vehicle (its spec's [model]: koch2017, a registered vehicle or a
//     vehicle file), or the scenario's [plant].vehicle, scaled by [plant].scale and the faults'
//     parameter factors; with the scenario's thruster lag; RK4 at the plant step;
//   - start: the scenario's initial state at the trim thrust (or the thrust balancing w(0));
//     an unrecorded pre-roll of the scenario's length first;
//   - controllers: the generated one (made by its registration), PILIM (gains from the scenario
//     or derived from the vehicle's inertia), or open loop (the initial thrust, held).
#pragma once
#include "vehicle_run.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <optional>
#include <stdexcept>
#include <type_traits>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <fmt/format.h>

#include "holdfast/gen/spec.hpp"
#include "holdfast/gen/vehicle_file.hpp"
#include "holdfast/models/fossen.hpp"
#include "holdfast/models/koch2017.hpp"
#include "holdfast/models/registry.hpp"
#include "holdfast/models/simulator.hpp"
#include "holdfast/models/thruster_lag.hpp"
#include "sensor.hpp"

namespace holdfast::validation::detail {


/// The figures of a finished run that need only its samples and final state (closed_loop.cpp).
void FinishMetrics(RunResult& result, const State& final_state);

namespace plant {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegree = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;

template <int Nu>
class HeldThrust final : public LoopController<Nu> {
 public:
  using Thrust = typename LoopController<Nu>::Thrust;
  explicit HeldThrust(const Thrust& thrust) : thrust_(thrust) {}
  Thrust Compute(long, double, const State&, const Thrust&, Sensor&) override { return thrust_; }

 private:
  Thrust thrust_;
};

/// PILIM (Koch 2017 §3.2, Fig. 3.3): per DoF, an outer P loop on the pose error in the body
/// frame, e_b = J(η)⁻¹ (η_ref − η), gives a velocity reference saturated at the speed limit; an
/// inner PI loop on the body velocity gives the generalised force τ; the thrusts are T⁺ τ
/// saturated at ±thrust_limit. Anti-windup by conditional integration: a DoF's integrator stops
/// while some thruster saturates and the DoF's error pushes its force further the same way.
/// Continuous time: evaluated at every plant step, the integrators advanced by Euler at that step.
template <int Nu>
class Pilim final : public LoopController<Nu> {
 public:
  using Thrust = typename LoopController<Nu>::Thrust;
  /// `slew_limit` [N per plant step], 0 for none: the continuous counterpart of a per-sample rate limit.
  Pilim(const Eigen::Matrix<double, 6, Nu>& allocation, const PilimGains& gains, const Thrust& initial, double step,
        double slew_limit)
      : gains_(gains), step_(step), slew_limit_(slew_limit), previous_(initial) {
    allocation_inverse_ = allocation.completeOrthogonalDecomposition().pseudoInverse();
    // Every integrator with a gain starts at the force that holds the initial equilibrium.
    const Vector6 force = allocation * initial;
    for (int i = 0; i < 6; ++i) integral_(i) = gains_.velocity_i(i) > 0.0 ? force(i) / gains_.velocity_i(i) : 0.0;
  }

  Thrust Compute(long, double, const State& x, const Thrust&, Sensor&) override {
    using std::cos;
    using std::sin;
    const double phi = x(9), theta = x(10), psi = x(11);
    const double cf = cos(phi), sf = sin(phi), ct = cos(theta), st = sin(theta), cp = cos(psi), sp = sin(psi);
    const Eigen::Vector3d position_error = -x.segment<3>(6);  // η_ref = 0
    const Eigen::Vector3d angle_error = -x.segment<3>(9);
    Eigen::Matrix3d R;  // body → NED, eq. (2.5) upper block
    R << cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st,  //
        sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf,   //
        -st, ct * sf, ct * cf;
    Eigen::Matrix3d T_inverse;  // inverse of the Euler-rate matrix of eq. (2.5)
    T_inverse << 1.0, 0.0, -st,  //
        0.0, cf, ct * sf,        //
        0.0, -sf, ct * cf;
    Vector6 pose_error_body;
    pose_error_body << R.transpose() * position_error, T_inverse * angle_error;
    Vector6 velocity_reference = gains_.pose_p.cwiseProduct(pose_error_body);
    velocity_reference = velocity_reference.cwiseMax(-gains_.speed_limit).cwiseMin(gains_.speed_limit);
    const Vector6 velocity_error = velocity_reference - x.head<6>();
    const Vector6 force = gains_.velocity_p.cwiseProduct(velocity_error) + gains_.velocity_i.cwiseProduct(integral_);
    const Thrust demanded = allocation_inverse_ * force;
    Thrust thrust = demanded.cwiseMax(-gains_.thrust_limit).cwiseMin(gains_.thrust_limit);
    if (slew_limit_ > 0.0) {
      thrust = thrust.cwiseMax(previous_ - Thrust::Constant(slew_limit_)).cwiseMin(previous_ + Thrust::Constant(slew_limit_));
    }
    previous_ = thrust;
    const bool saturated = (demanded - thrust).cwiseAbs().maxCoeff() > 0.0;
    for (int i = 0; i < 6; ++i) {
      const bool winding_up = saturated && velocity_error(i) * force(i) > 0.0;
      if (!winding_up) integral_(i) += velocity_error(i) * step_;
    }
    return thrust;
  }

 private:
  PilimGains gains_;
  double step_;
  double slew_limit_;
  Thrust previous_;
  Eigen::Matrix<double, Nu, 6> allocation_inverse_;
  Vector6 integral_ = Vector6::Zero();
};

/// PILIM gains from the vehicle's inertia (docs/vehicles.md §5). Per DoF with inertia m = M_ii:
/// the inner PI on the velocity has a double pole at −ω (K_νP = 2ωm, K_νI = ω²m), the outer P
/// is ω/4, so the pose loop has a dominant real pole and a pair damped at ζ = 0.85: no
/// overshoot; ω = 10 rad/s. The thrust limit is the smallest magnitude of the input bounds.
inline PilimGains DerivedPilimGains(const Vector6& inertia, double thrust_limit) {
  constexpr double kInnerBandwidth = 10.0;  // ω [rad/s]
  PilimGains g;
  g.pose_p = Vector6::Constant(kInnerBandwidth / 4.0);
  g.velocity_p = 2.0 * kInnerBandwidth * inertia;
  g.velocity_i = kInnerBandwidth * kInnerBandwidth * inertia;
  g.speed_limit << 0.5, 0.5, 0.5, 30.0 * kDegree, 30.0 * kDegree, 30.0 * kDegree;
  g.thrust_limit = thrust_limit;
  return g;
}

/// The plant without or with thruster lag: its state, and the vehicle state the controller sees.
template <typename Model>
struct DirectPlant {
  using Plant = Model;
  using Thrust = typename Model::template Input<double>;
  static Plant Make(const Model& m, double) { return m; }
  static typename Plant::template State<double> Initial(const State& x0, const Thrust&) { return x0; }
  static State Vehicle(const typename Plant::template State<double>& x) { return x; }
  static Thrust Delivered(const typename Plant::template State<double>&, const Thrust& last_command) { return last_command; }
};
template <typename Model>
struct LaggedPlant {
  using Plant = models::LaggedThrusters<Model>;
  using Thrust = typename Model::template Input<double>;
  static Plant Make(const Model& m, double lag) { return Plant(m, lag); }
  static typename Plant::template State<double> Initial(const State& x0, const Thrust& thrust) {
    typename Plant::template State<double> x;
    x.template head<12>() = x0;
    x.template tail<Model::kNumInputs>() = thrust;  // the thrusters already deliver the initial thrust
    return x;
  }
  static State Vehicle(const typename Plant::template State<double>& x) { return x.template head<12>(); }
  static Thrust Delivered(const typename Plant::template State<double>& x, const Thrust&) {
    return x.template tail<Model::kNumInputs>();
  }
};

template <typename PlantKind, int Nu>
void Simulate(const RunSpec& spec, const typename PlantKind::Plant& plant_model, LoopController<Nu>& controller,
              const Eigen::Matrix<double, Nu, 1>& initial_thrust, const Eigen::Matrix<double, Nu, 1>& lower,
              const Eigen::Matrix<double, Nu, 1>& upper, RunResult& result, State& final_state) {
  using Thrust = Eigen::Matrix<double, Nu, 1>;
  const Scenario& s = spec.scenario;
  RunMetrics& m = result.metrics;
  const models::Simulator<typename PlantKind::Plant> plant(plant_model, s.plant_step);
  // The plant's wrench sees the vehicle's attitude (gravity in the body frame, held over the
  // plant step) when the scenario has an arm; the preview assumes the reference attitude.
  Eigen::Vector3d gravity_body = s.LevelGravity();
  const bool tilted = s.AttitudeDependent();
  const auto disturbance = [&s, &gravity_body, tilted](double t) {
    using W = typename PlantKind::Plant::template Disturbance<double>;
    return W(tilted ? s.Disturbance(t, gravity_body) : s.Disturbance(t));
  };
  const auto tilt = [&](const State& state) {
    if (tilted) gravity_body = s.GravityBody(state(9), state(10));
  };
  const long steps = std::lround(s.duration / s.plant_step);
  const long steps_per_rate = std::lround(0.2 / s.plant_step);
  const long pre_roll = std::lround(s.pre_roll / s.plant_step);
  const double settle_angle = s.settle_angle_deg * kDegree;
  auto x = PlantKind::Initial(s.initial_state, initial_thrust);
  std::vector<Thrust> history;  // commanded thrust per plant step from t = 0
  history.reserve(static_cast<size_t>(steps));
  struct Pending {
    double time;
    State state;
    Thrust thrust;
    Vector6 w;
    size_t samples;
  };
  std::vector<Pending> pending;
  const auto account = [&](double t, const State& state, const Thrust* thrust) {
    m.peak_abs_theta_deg = std::max(m.peak_abs_theta_deg, std::abs(state(10)) * kRadToDeg);
    m.peak_abs_phi_deg = std::max(m.peak_abs_phi_deg, std::abs(state(9)) * kRadToDeg);
    m.peak_abs_psi_deg = std::max(m.peak_abs_psi_deg, std::abs(state(11)) * kRadToDeg);
    m.peak_abs_x_m = std::max(m.peak_abs_x_m, std::abs(state(6)));
    m.peak_abs_y_m = std::max(m.peak_abs_y_m, std::abs(state(7)));
    m.peak_abs_z_m = std::max(m.peak_abs_z_m, std::abs(state(8)));
    if (state.segment<3>(6).cwiseAbs().maxCoeff() > s.settle_position || state.tail<3>().cwiseAbs().maxCoeff() > settle_angle) {
      m.settle_time_s = t;
    }
    if (thrust) m.max_abs_thrust_n = std::max(m.max_abs_thrust_n, thrust->cwiseAbs().maxCoeff());
  };
  Sensor sensor(spec.faults, s.plant_step);
  sensor.KeepReadings(controller.TakesReadings());
  // The estimator warm-up: the vehicle held at its initial state (the plant does not move), the
  // sensors reading it, the controller off; plant steps are counted from its start.
  const long warmup = std::lround(s.estimator_warmup / s.plant_step);
  for (long i = 0; i < warmup; ++i) {
    sensor.Measure(i, PlantKind::Vehicle(x));
    controller.Observe(i, sensor);
  }
  Thrust at_zero = initial_thrust;  // the command at t = 0 − (the end of the pre-roll)
  for (long i = -pre_roll; i <= steps; ++i) {
    const double t = static_cast<double>(i) * s.plant_step;
    const State vehicle = PlantKind::Vehicle(x);
    if (i == steps) {
      account(t, vehicle, nullptr);
      tilt(vehicle);
      pending.push_back({t, vehicle, history.empty() ? at_zero : history.back(), disturbance(t), controller.samples().size()});
      final_state = vehicle;
      break;
    }
    const Thrust last = history.empty() ? at_zero : history.back();
    const State measured = sensor.Measure(i + pre_roll + warmup, vehicle);
    const Thrust thrust = controller.Compute(i + pre_roll + warmup, t, measured, PlantKind::Delivered(x, last), sensor);
    tilt(vehicle);
    Thrust applied = thrust;
    if (spec.faults.failed_thruster >= 0) applied(spec.faults.failed_thruster) = 0.0;  // stuck at 0 N
    if (i < 0) {  // pre-roll: nothing recorded
      at_zero = thrust;
      x = plant.Step(x, applied, disturbance, t, s.plant_step);
      continue;
    }
    account(t, vehicle, &thrust);
    if ((thrust.array() <= lower.array()).any() || (thrust.array() >= upper.array()).any()) m.time_at_bounds_s += s.plant_step;
    const Thrust& before = i >= steps_per_rate ? history[static_cast<size_t>(i - steps_per_rate)] : at_zero;
    m.max_rate_n = std::max(m.max_rate_n, (thrust - before).cwiseAbs().maxCoeff());
    history.push_back(thrust);
    if (i % spec.log_every == 0) pending.push_back({t, vehicle, thrust, disturbance(t), controller.samples().size()});
    x = plant.Step(x, applied, disturbance, t, s.plant_step);
  }
  result.samples = controller.samples();
  for (const Pending& row : pending) {
    result.rows.push_back(
        {row.time, row.state, Eigen::VectorXd(row.thrust), row.w, row.samples > 0 ? &result.samples[row.samples - 1] : nullptr});
  }
}

/// The plant's vehicle model for controller D: its spec's model, or the scenario's other vehicle
/// file, with the scenario's scaling and the faults' parameter factors.
template <int Nu>
models::FossenParameters<Nu> Perturbed(models::FossenParameters<Nu> p, const RunSpec& spec) {
  const PlantScaling& k = spec.scenario.plant_scaling;
  const Faults& f = spec.faults;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      const double added = std::sqrt((f.perturbed ? f.added_mass[i] * f.added_mass[j] : 1.0)) * k.added_mass;
      const double damping = std::sqrt((f.perturbed ? f.damping[i] * f.damping[j] : 1.0)) * k.damping;
      p.added_mass(i, j) *= added;
      p.linear_damping(i, j) *= damping;
    }
    p.quadratic_damping(i) *= (f.perturbed ? f.damping[i] : 1.0) * k.damping;
  }
  const double mass = (f.perturbed ? f.mass : 1.0) * k.mass;
  p.rigid_body_mass *= mass;
  p.weight *= mass;
  p.buoyancy *= (f.perturbed ? f.buoyancy : 1.0) * k.buoyancy;
  if (f.perturbed) p.center_of_buoyancy = p.center_of_gravity + f.righting * (p.center_of_buoyancy - p.center_of_gravity);
  return p;
}

/// Runs `spec` on the plant `model` with the problem data of controller `c`.
template <int Nu, typename Model>
RunResult RunOnModel(const RunSpec& spec, const Model& model, const VehicleController<Nu>& c) {
  using Thrust = Eigen::Matrix<double, Nu, 1>;
  const Scenario& s = spec.scenario;
  const Thrust& trim = c.trim;
  const Thrust& lower = c.lower;
  const Thrust& upper = c.upper;
  const Eigen::Matrix<double, 6, Nu> T = model.Allocation();
  Thrust initial = trim;
  if (s.balance_initial_thrust) {
    if constexpr (std::is_same_v<Model, models::FossenModel<Nu>>) {
      // τ for a level vehicle at rest under w(0): T u = g(0) − w(0), minimum-norm u.
      initial = T.completeOrthogonalDecomposition().solve(Vector6(model.template Restoring<double>(0.0, 0.0) - s.Disturbance(0.0)));
    } else {
      initial = trim - T.completeOrthogonalDecomposition().solve(s.Disturbance(0.0));
    }
  }
  const double steps_per_sample = c.sample_time / s.plant_step;
  if (std::abs(steps_per_sample - std::round(steps_per_sample)) > 1e-9 * steps_per_sample) {
    throw std::invalid_argument(fmt::format("RunClosedLoop(): {}: the sample time {} s of {} is not a whole number of plant steps of "
                                            "{} s. Fix: set plant_step in the scenario to a divisor of {} s",
                                            s.path, c.sample_time, c.name, s.plant_step, c.sample_time));
  }
  // A run-in before t = 0 is a whole number of this controller's samples.
  const auto whole_samples = [&](const char* key, double seconds) {
    const double samples = seconds / c.sample_time;
    if (std::abs(samples - std::round(samples)) > 1e-9) {
      throw std::invalid_argument(fmt::format("RunClosedLoop(): {}: {} = {} s is not a whole number of {}'s samples ({} s). Fix: round {}",
                                              s.path, key, seconds, c.name, c.sample_time, key));
    }
    return std::lround(samples);
  };
  const long pre_roll_samples = whole_samples("pre_roll", s.pre_roll);
  const long warmup_samples = whole_samples("estimator_warmup", s.estimator_warmup);
  if (s.estimator_warmup > 0.0) {
    // The vehicle is held during the warm-up: a start that moves (a velocity) or that the initial
    // thrust does not balance (w(0) with the trim thrust) would feed the filters readings of a
    // held vehicle that their model predicts to move.
    if (s.initial_state.head<6>().cwiseAbs().maxCoeff() > 0.0) {
      throw std::invalid_argument(fmt::format("RunClosedLoop(): {}: estimator_warmup = {} s holds the vehicle, but its initial "
                                              "state has a velocity. Fix: start at rest or set estimator_warmup = 0",
                                              s.path, s.estimator_warmup));
    }
    if (!s.balance_initial_thrust && s.Disturbance(0.0).cwiseAbs().maxCoeff() > 0.0) {
      throw std::invalid_argument(fmt::format("RunClosedLoop(): {}: estimator_warmup = {} s holds the vehicle under the trim "
                                              "thrust, but w(0) is not zero. Fix: initial_thrust = \"balance\" or set "
                                              "estimator_warmup = 0",
                                              s.path, s.estimator_warmup));
    }
  }
  std::unique_ptr<LoopController<Nu>> controller;
  if (spec.controller.name == "open_loop") {
    controller = std::make_unique<HeldThrust<Nu>>(initial);
  } else if (spec.controller.name == "pilim") {
    PilimGains gains;
    if (s.pilim) {
      gains = *s.pilim;
    } else {
      Vector6 inertia;
      if constexpr (std::is_same_v<Model, models::Koch2017>) {
        for (int i = 0; i < 6; ++i) inertia(i) = models::Koch2017Perturbation::kInertia[static_cast<size_t>(i)];
      } else {
        inertia = model.MassMatrix().diagonal();
      }
      gains = DerivedPilimGains(inertia, std::min((-lower).minCoeff(), upper.minCoeff()));
    }
    controller = std::make_unique<Pilim<Nu>>(T, gains, initial, s.plant_step, s.rate_limit * s.plant_step / 0.2);
  } else {
    controller = c.make(spec, initial, pre_roll_samples + warmup_samples);
  }
  RunResult result;
  result.spec = spec;
  result.thrust_names = c.input_names;
  State final_state = State::Zero();
  if (s.thruster_lag > 0.0) {
    Simulate<LaggedPlant<Model>, Nu>(spec, LaggedPlant<Model>::Make(model, s.thruster_lag), *controller, initial, lower, upper,
                                     result, final_state);
  } else {
    Simulate<DirectPlant<Model>, Nu>(spec, model, *controller, initial, lower, upper, result, final_state);
  }
  FinishMetrics(result, final_state);
  return result;
}

/// Bounded least squares min ½‖T F − τ‖² over lower ≤ F ≤ upper by accelerated projected
/// gradient (FISTA, step 1/λ_max(TᵀT)), from `start`; stops when an iteration moves F by less
/// than 1e-12 of the box or after 20 000 iterations.
template <int Nu>
Eigen::Matrix<double, Nu, 1> BoundedLeastSquares(const Eigen::Matrix<double, 6, Nu>& T, const Vector6& tau,
                                                 const Eigen::Matrix<double, Nu, 1>& lower, const Eigen::Matrix<double, Nu, 1>& upper,
                                                 Eigen::Matrix<double, Nu, 1> start) {
  using Thrust = Eigen::Matrix<double, Nu, 1>;
  const Eigen::Matrix<double, Nu, Nu> gram = T.transpose() * T;
  const double lipschitz = std::max(1e-12, Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, Nu, Nu>>(gram).eigenvalues().maxCoeff());
  const Thrust linear = T.transpose() * tau;
  const double scale = std::max(1.0, (upper - lower).cwiseAbs().maxCoeff());
  Thrust x = start.cwiseMax(lower).cwiseMin(upper), y = x;
  double momentum = 1.0;
  for (int k = 0; k < 20000; ++k) {
    const Thrust next = (y - (gram * y - linear) / lipschitz).cwiseMax(lower).cwiseMin(upper);
    const double next_momentum = 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * momentum * momentum));
    y = next + ((momentum - 1.0) / next_momentum) * (next - x);
    const double step = (next - x).cwiseAbs().maxCoeff();
    x = next;
    momentum = next_momentum;
    if (step <= 1e-12 * scale) break;
  }
  return x;
}

/// SingleFailureCapacity() on `model`: the demand τ(t) = g(0) − w(t) every 0.1 s (T F_trim for
/// koch2017).
template <int Nu, typename Model>
std::vector<FailureCapacity> CapacityOnModel(const RunSpec& spec, const Model& model, const VehicleController<Nu>& c) {
  using Thrust = Eigen::Matrix<double, Nu, 1>;
  const Eigen::Matrix<double, 6, Nu> T = model.Allocation();
  // The wrench that holds the plant at rest, level at the origin: a vehicle-file plant's own
  // restoring wrench g(0) (its parameters and the scenario's scaling); koch2017's model has no
  // separate g, its nominal trim is that equilibrium.
  Vector6 hold = T * c.trim;
  if constexpr (std::is_same_v<Model, models::FossenModel<Nu>>) hold = model.template Restoring<double>(0.0, 0.0);
  std::vector<FailureCapacity> report;
  const long samples = std::lround(spec.scenario.duration / 0.1);
  for (int failed = 0; failed < Nu; ++failed) {
    FailureCapacity r;
    r.thruster = c.input_names[static_cast<size_t>(failed)];
    Thrust lower = c.lower, upper = c.upper;
    lower(failed) = 0.0;
    upper(failed) = 0.0;
    Thrust u = c.trim;
    for (long k = 0; k <= samples; ++k) {
      const double t = static_cast<double>(k) * 0.1;
      const Vector6 tau = hold - spec.scenario.Disturbance(t);
      u = BoundedLeastSquares<Nu>(T, tau, lower, upper, u);
      const double residual = (T * u - tau).cwiseAbs().maxCoeff();
      if (residual > r.worst_residual) {
        r.worst_residual = residual;
        r.worst_time = t;
      }
    }
    r.survivable = r.worst_residual <= kCapacityTolerance;
    report.push_back(r);
  }
  return report;
}

}  // namespace plant

/// Calls f(model) with the plant of `c`'s vehicle for `spec`: its spec's model (koch2017 or a
/// registered vehicle) or the scenario's [plant].vehicle file, scaled and perturbed.
template <typename Result, int Nu, typename F>
Result WithPlant(const RunSpec& spec, const VehicleController<Nu>& c, F&& f) {
  using namespace plant;
  const gen::ControllerSpec controller_spec = gen::ParseSpecFile(c.spec_path);
  std::string vehicle_file = spec.scenario.plant_vehicle;
  std::string model_name = controller_spec.model_name;
  if (vehicle_file.empty() && model_name == "fossen") vehicle_file = controller_spec.vehicle_file;
  if (!vehicle_file.empty()) return f(models::FossenModel<Nu>(Perturbed<Nu>(gen::LoadVehicleFile<Nu>(vehicle_file), spec)));
  if (model_name == "koch2017") {
    if constexpr (Nu == 6) {
      models::Koch2017Perturbation perturbation;
      const Faults& faults = spec.faults;
      const PlantScaling& k = spec.scenario.plant_scaling;
      if (faults.perturbed || k.Any()) {
        std::array<double, 6> added = faults.perturbed ? faults.added_mass : std::array<double, 6>{1, 1, 1, 1, 1, 1};
        for (double& a : added) a *= k.added_mass;
        perturbation.inertia = models::Koch2017Perturbation::InertiaFactors((faults.perturbed ? faults.mass : 1.0) * k.mass, added);
        for (int i = 0; i < 6; ++i) {
          perturbation.damping[static_cast<size_t>(i)] = (faults.perturbed ? faults.damping[static_cast<size_t>(i)] : 1.0) * k.damping;
        }
        perturbation.buoyancy = (faults.perturbed ? faults.buoyancy : 1.0) * k.buoyancy;
        perturbation.righting = faults.perturbed ? faults.righting : 1.0;
      }
      return f(models::Koch2017{perturbation});
    }
  }
  std::optional<Result> result;
  const auto load = [](const char* relative_path, auto size) {
    return gen::LoadVehicleFile<decltype(size)::value>(gen::RegisteredVehiclePath(relative_path));
  };
  models::VisitModel(model_name, [&](const auto& m) {
    using M = std::decay_t<decltype(m)>;
    if constexpr (std::is_same_v<M, models::FossenModel<Nu>>) result = f(models::FossenModel<Nu>(Perturbed<Nu>(m.parameters(), spec)));
  }, load);
  if (!result) {
    throw std::invalid_argument(fmt::format("RunClosedLoop(): {}: model \"{}\" of spec {} has no {}-thruster plant here. Fix: give "
                                            "the scenario a [plant].vehicle file with {} thrusters",
                                            c.name, model_name, c.spec_path, Nu, Nu));
  }
  return std::move(*result);
}

template <int Nu>
RunResult RunVehicle(const RunSpec& spec, const VehicleController<Nu>& c) {
  return WithPlant<RunResult, Nu>(spec, c, [&](const auto& model) { return plant::RunOnModel<Nu>(spec, model, c); });
}

template <int Nu>
std::vector<FailureCapacity> CapacityOfVehicle(const RunSpec& spec, const VehicleController<Nu>& c) {
  return WithPlant<std::vector<FailureCapacity>, Nu>(spec, c, [&](const auto& model) { return plant::CapacityOnModel<Nu>(spec, model, c); });
}

}  // namespace holdfast::validation::detail
