#pragma once
/// @file
/// The closed loop for any generated controller, as templates on its Descriptor (emitted in
/// every generated header) and on the plant model: included by the registration sources that
/// CMake writes (registry.hpp), not by hand-written code.
///
///   - plant: the controller's vehicle (its spec's [model]: koch2017, a registered vehicle or a
///     vehicle file), or the scenario's [plant].vehicle, scaled by [plant].scale and the faults'
///     parameter factors; with the scenario's thruster lag; RK4 at the plant step;
///   - start: the scenario's initial state at the trim thrust (or the thrust balancing w(0));
///     an unrecorded pre-roll of the scenario's length first;
///   - controllers: the generated controller with the preview c·w((k + j) Ts) on its previewed
///     channels, PILIM (gains from the scenario or derived from the vehicle's inertia), or open
///     loop (the initial thrust, held).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <Eigen/QR>
#include <fmt/format.h>

#include "closed_loop.hpp"
#include "holdfast/gen/spec.hpp"
#include "holdfast/gen/vehicle_file.hpp"
#include "holdfast/models/fossen.hpp"
#include "holdfast/models/koch2017.hpp"
#include "holdfast/models/registry.hpp"
#include "holdfast/models/simulator.hpp"
#include "holdfast/models/thruster_lag.hpp"
#include "holdfast/runtime/mpc_step.hpp"
#include "registry.hpp"
#include "sensor.hpp"

namespace holdfast::validation {
namespace detail {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegree = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;

/// CPU time of the calling thread [µs] (POSIX): a step's cost without the time it was preempted.
inline double ThreadCpuMicroseconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
}

/// The figures of a finished run that need only its samples and final state (closed_loop.cpp).
void FinishMetrics(RunResult& result, const State& final_state);

template <int Nu>
class LoopController {
 public:
  using Thrust = Eigen::Matrix<double, Nu, 1>;
  virtual ~LoopController() = default;
  /// Thrust to apply from plant step `step` (counted from the start of the pre-roll) at scenario
  /// time t, with the measured vehicle state and the thrust the thrusters deliver now.
  virtual Thrust Compute(long step, double t, const State& measured, const Thrust& delivered) = 0;
  virtual const std::vector<SampleRecord>& samples() const { return no_samples_; }

 private:
  std::vector<SampleRecord> no_samples_;
};

template <int Nu>
class HeldThrust final : public LoopController<Nu> {
 public:
  using Thrust = typename LoopController<Nu>::Thrust;
  explicit HeldThrust(const Thrust& thrust) : thrust_(thrust) {}
  Thrust Compute(long, double, const State&, const Thrust&) override { return thrust_; }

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

  Thrust Compute(long, double, const State& x, const Thrust&) override {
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

/// The generated controller D with the preview of eq. 4.1: at sample k it sees c·w((k + j) Ts)
/// held over prediction step j, j = 0..N−1, on its previewed channels.
template <typename D>
class GeneratedController final : public LoopController<D::kNumInputs> {
 public:
  using Thrust = typename LoopController<D::kNumInputs>::Thrust;
  GeneratedController(const RunSpec& spec, const Thrust& initial, long pre_roll_samples)
      : scenario_(spec.scenario), certainty_(spec.certainty), keep_inputs_(spec.keep_step_inputs),
        steps_per_sample_(std::lround(D::kSampleTime / spec.scenario.plant_step)), pre_roll_samples_(pre_roll_samples),
        workspace_(std::make_unique<typename D::Workspace>()), held_(initial) {
    D::Reset(*workspace_);
    const auto& p = D::problem();
    for (int i = 0; i < D::kNumInputs; ++i) trim_(i) = static_cast<double>(p.trim_input[i]);
  }

  Thrust Compute(long step, double, const State& vehicle, const Thrust& delivered) override {
    if (step % steps_per_sample_ != 0) return held_;
    using Scalar = typename D::Scalar;
    // A thruster-aware controller measures the delivered thrust too (its state is [x; F]).
    typename D::StateVector x = D::StateVector::Zero();
    x.template head<12>() = vehicle.template cast<Scalar>();
    if constexpr (D::kNumStates > 12) x.template tail<D::kNumInputs>() = delivered.template cast<Scalar>();
    const long k = step / steps_per_sample_ - pre_roll_samples_;
    typename D::PreviewMatrix preview;
    for (int j = 0; j < D::kHorizon; ++j) {
      if constexpr (D::kNumPreviewed > 0) {
        const Vector6 w = certainty_ * scenario_.Disturbance(static_cast<double>(k + j) * D::kSampleTime);
        for (int r = 0; r < D::kNumPreviewed; ++r) preview(r, j) = static_cast<Scalar>(w(D::kPreviewedChannelIndices[r]));
      }
    }
    typename D::StateVector reference = D::StateVector::Zero();
    if constexpr (D::kNumStates > 12) reference.template tail<D::kNumInputs>() = trim_.template cast<Scalar>();
    typename D::InputVector thrust = held_.template cast<Scalar>();
    const double cpu_start = ThreadCpuMicroseconds();
    const auto start = std::chrono::steady_clock::now();
    const auto info = D::Step(x, reference, preview, *workspace_, thrust);
    const auto stop = std::chrono::steady_clock::now();
    const double cpu_stop = ThreadCpuMicroseconds();
    held_ = thrust.template cast<double>();
    if (k >= 0) {
      SampleRecord r;
      r.time = static_cast<double>(k) * D::kSampleTime;
      r.status = static_cast<int>(info.status);
      r.path = static_cast<int>(info.path);
      r.newton_iterations = info.newton_iterations;
      r.face_solves = info.face_solves;
      r.gradient_iterations = info.gradient_iterations;
      r.optimality = info.optimality;
      r.solve_us = std::chrono::duration<double, std::micro>(stop - start).count();
      r.solve_cpu_us = cpu_stop - cpu_start;
      if (info.status != runtime::SolveStatus::kInvalidInput) {
        const auto& w = *workspace_;
        for (int i = 0; i < D::kNumDecisionVariables; ++i) {
          r.active_bounds += (w.solution(i) <= w.lower(i) || w.solution(i) >= w.upper(i)) ? 1 : 0;
        }
      }
      if (keep_inputs_) {
        r.inputs.reserve(static_cast<size_t>(2 * D::kNumStates + D::kNumPreviewed * D::kHorizon));
        for (int i = 0; i < D::kNumStates; ++i) r.inputs.push_back(static_cast<double>(x(i)));
        for (int i = 0; i < D::kNumStates; ++i) r.inputs.push_back(static_cast<double>(reference(i)));
        for (int j = 0; j < D::kHorizon; ++j) {
          for (int i = 0; i < D::kNumPreviewed; ++i) r.inputs.push_back(static_cast<double>(preview(i, j)));
        }
        for (int i = 0; i < D::kNumInputs; ++i) r.thrust.push_back(held_(i));
      }
      samples_.push_back(std::move(r));
    }
    return held_;
  }

  const std::vector<SampleRecord>& samples() const override { return samples_; }

 private:
  const Scenario& scenario_;
  double certainty_;
  bool keep_inputs_;
  long steps_per_sample_;
  long pre_roll_samples_;
  std::unique_ptr<typename D::Workspace> workspace_;
  Thrust held_;
  Thrust trim_;
  std::vector<SampleRecord> samples_;
};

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
    const Thrust thrust = controller.Compute(i + pre_roll, t, sensor.Measure(i + pre_roll, vehicle), PlantKind::Delivered(x, last));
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

/// Runs `spec` on the plant `model` with controller D's problem data.
template <typename D, typename Model>
RunResult RunOnModel(const RunSpec& spec, const Model& model) {
  constexpr int Nu = D::kNumInputs;
  using Thrust = Eigen::Matrix<double, Nu, 1>;
  const Scenario& s = spec.scenario;
  const auto& problem = D::problem();
  Thrust trim, lower, upper;
  for (int i = 0; i < Nu; ++i) {
    trim(i) = static_cast<double>(problem.trim_input[i]);
    lower(i) = static_cast<double>(problem.input_lower[i]);
    upper(i) = static_cast<double>(problem.input_upper[i]);
  }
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
  const double steps_per_sample = D::kSampleTime / s.plant_step;
  if (std::abs(steps_per_sample - std::round(steps_per_sample)) > 1e-9 * steps_per_sample) {
    throw std::invalid_argument(fmt::format("RunClosedLoop(): {}: the sample time {} s of {} is not a whole number of plant steps of "
                                            "{} s. Fix: set plant_step in the scenario to a divisor of {} s",
                                            s.path, D::kSampleTime, D::kName, s.plant_step, D::kSampleTime));
  }
  const double pre_roll_samples = s.pre_roll / D::kSampleTime;
  if (std::abs(pre_roll_samples - std::round(pre_roll_samples)) > 1e-9) {
    throw std::invalid_argument(fmt::format("RunClosedLoop(): {}: pre_roll = {} s is not a whole number of {}'s samples ({} s). "
                                            "Fix: round pre_roll",
                                            s.path, s.pre_roll, D::kName, D::kSampleTime));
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
    controller = std::make_unique<GeneratedController<D>>(spec, initial, std::lround(pre_roll_samples));
  }
  RunResult result;
  result.spec = spec;
  for (int i = 0; i < Nu; ++i) result.thrust_names.emplace_back(D::kInputNames[i]);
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

/// Controller D's run: resolves the plant from D's spec (and the scenario) and runs it.
template <typename D>
RunResult Run(const RunSpec& spec, const RegisteredController& self) {
  constexpr int Nu = D::kNumInputs;
  const gen::ControllerSpec controller_spec = gen::ParseSpecFile(self.spec_path);
  std::string vehicle_file = spec.scenario.plant_vehicle;
  std::string model_name = controller_spec.model_name;
  if (vehicle_file.empty() && model_name == "fossen") vehicle_file = controller_spec.vehicle_file;
  if (!vehicle_file.empty()) {
    return RunOnModel<D>(spec, models::FossenModel<Nu>(Perturbed<Nu>(gen::LoadVehicleFile<Nu>(vehicle_file), spec)));
  }
  if (model_name == "koch2017") {
    if constexpr (Nu == 6) {
      models::Koch2017Perturbation perturbation;
      const Faults& f = spec.faults;
      const PlantScaling& k = spec.scenario.plant_scaling;
      if (f.perturbed || k.Any()) {
        std::array<double, 6> added = f.perturbed ? f.added_mass : std::array<double, 6>{1, 1, 1, 1, 1, 1};
        for (double& a : added) a *= k.added_mass;
        perturbation.inertia = models::Koch2017Perturbation::InertiaFactors((f.perturbed ? f.mass : 1.0) * k.mass, added);
        for (int i = 0; i < 6; ++i) perturbation.damping[static_cast<size_t>(i)] = (f.perturbed ? f.damping[static_cast<size_t>(i)] : 1.0) * k.damping;
        perturbation.buoyancy = (f.perturbed ? f.buoyancy : 1.0) * k.buoyancy;
        perturbation.righting = f.perturbed ? f.righting : 1.0;
      }
      return RunOnModel<D>(spec, models::Koch2017{perturbation});
    }
  }
  std::optional<RunResult> result;
  const auto load = [](const char* relative_path, auto size) {
    return gen::LoadVehicleFile<decltype(size)::value>(gen::RegisteredVehiclePath(relative_path));
  };
  models::VisitModel(model_name, [&](const auto& m) {
    using M = std::decay_t<decltype(m)>;
    if constexpr (std::is_same_v<M, models::FossenModel<Nu>>) {
      result = RunOnModel<D>(spec, models::FossenModel<Nu>(Perturbed<Nu>(m.parameters(), spec)));
    }
  }, load);
  if (!result) {
    throw std::invalid_argument(fmt::format("RunClosedLoop(): {}: model \"{}\" of spec {} has no {}-thruster plant here. Fix: give "
                                            "the scenario a [plant].vehicle file with {} thrusters",
                                            D::kName, model_name, self.spec_path, Nu, Nu));
  }
  return std::move(*result);
}

/// Step timing on recorded samples (holdfast-validate --bench), cold and in sequence.
template <typename D>
BenchFigures Bench(const RunResult& run, int repetitions);

}  // namespace detail

/// The registry entry of generated controller D (generated at `spec_path`).
template <typename D>
RegisteredController MakeRegisteredController(const char* spec_path) {
  RegisteredController c;
  c.name = D::kName;
  c.spec_path = spec_path;
  c.scalar = std::is_same_v<typename D::Scalar, float> ? "float" : "double";
  c.num_states = D::kNumStates;
  c.num_inputs = D::kNumInputs;
  c.num_previewed = D::kNumPreviewed;
  c.horizon = D::kHorizon;
  c.num_decision_variables = D::kNumDecisionVariables;
  c.sample_time = D::kSampleTime;
  for (int i = 0; i < D::kNumInputs; ++i) c.input_names.emplace_back(D::kInputNames[i]);
  c.run = &detail::Run<D>;
  c.bench = &detail::Bench<D>;
  return c;
}

}  // namespace holdfast::validation

#include "bench_impl.hpp"
