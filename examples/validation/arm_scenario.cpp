#include "arm_scenario.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <type_traits>

#include <Eigen/QR>
#include <fmt/format.h>

#include "bluerov2_heavy/bluerov2_heavy.hpp"
#include "bluerov2_heavy_offset_free/bluerov2_heavy_offset_free.hpp"
#include "holdfast/gen/vehicle_file.hpp"
#include "holdfast/models/registry.hpp"
#include "holdfast/models/simulator.hpp"

namespace holdfast::validation {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadToDeg = 180.0 / kPi;
constexpr double kDegree = kPi / 180.0;

using Thrust8 = BlueRov2::Input<double>;
using Allocation8 = Eigen::Matrix<double, 6, 8>;

/// τ_trim for a level vehicle at rest under w: T u = g(0) − w, minimum-norm u.
Thrust8 EquilibriumThrust(const BlueRov2& model, const Vector6& w) {
  const Allocation8& T = model.Allocation();
  const Vector6 force = model.Restoring<double>(0.0, 0.0) - w;
  return T.completeOrthogonalDecomposition().solve(force);
}

class ArmController {
 public:
  virtual ~ArmController() = default;
  virtual Thrust8 Compute(long step, double t, const State& x) = 0;
  virtual const std::vector<SampleRecord>& samples() const { return no_samples_; }

 private:
  std::vector<SampleRecord> no_samples_;
};

class HeldThrust final : public ArmController {
 public:
  explicit HeldThrust(const Thrust8& thrust) : thrust_(thrust) {}
  Thrust8 Compute(long, double, const State&) override { return thrust_; }

 private:
  Thrust8 thrust_;
};

/// PILIM as in controllers.cpp (pose error in the body frame, outer P with speed limits, inner PI
/// on the body velocity, T⁺ allocation, saturation, conditional-integration anti-windup,
/// continuous time at the plant step), with the BlueROV2 gains and all six DoFs.
class BlueRov2Pilim final : public ArmController {
 public:
  BlueRov2Pilim(const BlueRov2& model, const Thrust8& initial, double step)
      : gains_(BlueRov2PilimGains()), step_(step) {
    const Allocation8& T = model.Allocation();
    allocation_inverse_ = T.completeOrthogonalDecomposition().pseudoInverse();
    // Every integrator starts at the force that holds the initial equilibrium.
    const Vector6 force = T * initial;
    for (int i = 0; i < 6; ++i) integral_(i) = force(i) / gains_.velocity_i(i);
  }

  Thrust8 Compute(long, double, const State& x) override {
    using std::cos;
    using std::sin;
    const double phi = x(BlueRov2::kRoll), theta = x(BlueRov2::kPitch), psi = x(BlueRov2::kYaw);
    const double cf = cos(phi), sf = sin(phi), ct = cos(theta), st = sin(theta), cp = cos(psi), sp = sin(psi);
    Eigen::Matrix3d R;  // body → NED
    R << cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st,  //
        sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf,   //
        -st, ct * sf, ct * cf;
    Eigen::Matrix3d T_inverse;  // inverse of the Euler-rate matrix
    T_inverse << 1.0, 0.0, -st,  //
        0.0, cf, ct * sf,        //
        0.0, -sf, ct * cf;
    Vector6 pose_error_body;
    pose_error_body << R.transpose() * (-x.segment<3>(BlueRov2::kNorth)), T_inverse * (-x.segment<3>(BlueRov2::kRoll));
    Vector6 velocity_reference = gains_.pose_p.cwiseProduct(pose_error_body);
    velocity_reference = velocity_reference.cwiseMax(-gains_.speed_limit).cwiseMin(gains_.speed_limit);
    const Vector6 velocity_error = velocity_reference - x.head<6>();
    const Vector6 force = gains_.velocity_p.cwiseProduct(velocity_error) + gains_.velocity_i.cwiseProduct(integral_);
    const Thrust8 demanded = allocation_inverse_ * force;
    const Thrust8 thrust = demanded.cwiseMax(-gains_.thrust_limit).cwiseMin(gains_.thrust_limit);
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
  Eigen::Matrix<double, 8, 6> allocation_inverse_;
  Vector6 integral_ = Vector6::Zero();
};

#define HOLDFAST_GENERATED_API(Adapter, controller)                                                           \
  struct Adapter {                                                                                              \
    using Workspace = generated::controller::Workspace;                                                         \
    using PreviewMatrix = generated::controller::PreviewMatrix;                                                 \
    using StateVector = generated::controller::StateVector;                                                     \
    static constexpr int kHorizon = generated::controller::kHorizon;                                            \
    static constexpr double kSampleTime = generated::controller::kSampleTime;                                   \
    static runtime::StepInfo Step(const StateVector& x, const StateVector& r, const PreviewMatrix& p, Workspace& w, \
                                  Thrust8& u) {                                                                 \
      return generated::controller::Step(x, r, p, w, u);                                                        \
    }                                                                                                           \
    static void Reset(Workspace& w) { generated::controller::Reset(w); }                                       \
  }
HOLDFAST_GENERATED_API(PlainMpc, bluerov2_heavy);
HOLDFAST_GENERATED_API(OffsetFreeMpc, bluerov2_heavy_offset_free);
#undef HOLDFAST_GENERATED_API

/// The generated MPC with the preview c·τ_arm((k + j) Ts), j = 0..N−1, as for koch2017.
template <typename Api>
class ArmMpc final : public ArmController {
 public:
  ArmMpc(const Scenario& scenario, double certainty, const Thrust8& initial)
      : scenario_(scenario), certainty_(certainty), steps_per_sample_(std::lround(Api::kSampleTime / scenario.plant_step)),
        workspace_(std::make_unique<typename Api::Workspace>()), held_(initial) {
    Api::Reset(*workspace_);
  }

  /// `step` counts plant steps from the start of the pre-roll (a whole number of samples), `t`
  /// is the scenario time (negative during the pre-roll, whose samples are not recorded).
  Thrust8 Compute(long step, double t, const State& x) override {
    if (step % steps_per_sample_ == 0) {
      typename Api::PreviewMatrix preview;
      for (int j = 0; j < Api::kHorizon; ++j) {
        preview.col(j) = certainty_ * scenario_.Disturbance(t + static_cast<double>(j) * Api::kSampleTime);
      }
      const typename Api::StateVector reference = Api::StateVector::Zero();
      const auto start = std::chrono::steady_clock::now();
      const auto info = Api::Step(x, reference, preview, *workspace_, held_);
      const auto stop = std::chrono::steady_clock::now();
      if (t > -0.5 * scenario_.plant_step) {
        samples_.push_back({t, static_cast<int>(info.status), info.newton_iterations, info.gradient_iterations,
                            info.optimality, std::chrono::duration<double, std::micro>(stop - start).count()});
      }
    }
    return held_;
  }

  const std::vector<SampleRecord>& samples() const override { return samples_; }

 private:
  Scenario scenario_;
  double certainty_;
  long steps_per_sample_;
  std::unique_ptr<typename Api::Workspace> workspace_;
  Thrust8 held_;
  std::vector<SampleRecord> samples_;
};

}  // namespace

const BlueRov2& BlueRov2Heavy() {
  static const BlueRov2 model = [] {
    std::optional<BlueRov2> found;
    const auto load = [](const char* relative_path, auto size) {
      return gen::LoadVehicleFile<decltype(size)::value>(gen::RegisteredVehiclePath(relative_path));
    };
    models::VisitModel("bluerov2_heavy", [&found](const auto& m) {
      if constexpr (std::is_same_v<std::decay_t<decltype(m)>, BlueRov2>) found.emplace(m);
    }, load);
    if (!found) throw std::invalid_argument("BlueRov2Heavy(): bluerov2_heavy is not a registered 8-thruster model");
    return *found;
  }();
  return model;
}

Scenario ArmBlueRov2Scenario() {
  Scenario s;
  s.name = "arm_bluerov2";
  s.duration = 40.0;
  s.plant_step = 1e-3;
  s.arm = std::make_shared<const models::ArmTask>(models::MakeReachAlpha5(), models::AlphaStowReachGraspStow(5.0));
  return s;
}

PilimGains BlueRov2PilimGains() {
  // docs/vehicles.md §5. Per DoF with inertia m = M_ii (M = M_RB + M_A): the inner PI on the
  // velocity has a double pole at −ω (K_νP = 2ωm, K_νI = ω²m), the outer P is ω/4, so the pose
  // loop m s³ + K_νP s² + (K_νP K_η + K_νI) s + K_νI K_η has a dominant real pole (−2.3 /s at
  // ω = 10 rad/s) and a pair damped at ζ = 0.85: no overshoot. ω = 10 rad/s matches the MPC's
  // closed-loop speed (its slowest mode has τ = 0.1 s). Roll is active: the vehicle is fully actuated.
  constexpr double kInnerBandwidth = 10.0;  // ω [rad/s]
  const Vector6 inertia = BlueRov2Heavy().MassMatrix().diagonal();
  PilimGains g;
  g.pose_p = Vector6::Constant(kInnerBandwidth / 4.0);
  g.velocity_p = 2.0 * kInnerBandwidth * inertia;
  g.velocity_i = kInnerBandwidth * kInnerBandwidth * inertia;
  g.speed_limit << 0.5, 0.5, 0.5, 30.0 * kDegree, 30.0 * kDegree, 30.0 * kDegree;
  g.thrust_limit = 30.0;
  return g;
}

RunResult RunArmClosedLoop(const RunSpec& spec) {
  const Scenario& s = spec.scenario;
  if (spec.rate_limit > 0.0 || spec.thruster_lag > 0.0) {
    throw std::invalid_argument(fmt::format("RunArmClosedLoop(): {} has no rate-limited or lagged controller. Fix: run it "
                                            "with rate_limit = thruster_lag = 0",
                                            s.name));
  }
  const BlueRov2& model = BlueRov2Heavy();
  const Thrust8 initial = EquilibriumThrust(model, s.Disturbance(0.0));
  std::unique_ptr<ArmController> controller;
  switch (spec.controller) {
    case ControllerKind::kOpenLoop: controller = std::make_unique<HeldThrust>(initial); break;
    case ControllerKind::kPilim: controller = std::make_unique<BlueRov2Pilim>(model, initial, s.plant_step); break;
    case ControllerKind::kMpc: controller = std::make_unique<ArmMpc<PlainMpc>>(s, spec.certainty, initial); break;
    case ControllerKind::kMpcOffsetFree: controller = std::make_unique<ArmMpc<OffsetFreeMpc>>(s, spec.certainty, initial); break;
  }

  RunResult result;
  result.spec = spec;
  for (const models::SignalInfo& input : model.info().inputs) result.thrust_names.emplace_back(input.name);
  RunMetrics& m = result.metrics;
  struct Pending {
    double time;
    State state;
    Thrust8 thrust;
    Vector6 w;
    size_t samples;
  };
  std::vector<Pending> pending;

  const models::Simulator<BlueRov2> plant(model, s.plant_step);
  // The plant's arm wrench sees the vehicle's attitude (gravity in the body frame, held over the
  // 1 ms step); the preview assumes the reference attitude (level).
  Eigen::Vector3d gravity_body(0.0, 0.0, s.arm->hydrodynamics().gravity);
  const auto disturbance = [&s, &gravity_body](double t) { return BlueRov2::Disturbance<double>(s.arm->WrenchAt(t, gravity_body)); };
  const auto tilt = [&gravity_body, &s](const State& state) {
    const double g = s.arm->hydrodynamics().gravity, phi = state(BlueRov2::kRoll), theta = state(BlueRov2::kPitch);
    gravity_body = g * Eigen::Vector3d(-std::sin(theta), std::cos(theta) * std::sin(phi), std::cos(theta) * std::cos(phi));
  };
  const long steps = std::lround(s.duration / s.plant_step);
  const long steps_per_sample = std::lround(0.2 / s.plant_step);
  const long pre_roll = std::lround(kArmPreRoll / s.plant_step);
  State x = State::Zero();
  std::vector<Thrust8> history;  // commanded thrust per plant step from t = 0
  history.reserve(static_cast<size_t>(steps));
  const auto account = [&](const State& state, const Thrust8* thrust) {
    m.peak_abs_theta_deg = std::max(m.peak_abs_theta_deg, std::abs(state(BlueRov2::kPitch)) * kRadToDeg);
    m.peak_abs_phi_deg = std::max(m.peak_abs_phi_deg, std::abs(state(BlueRov2::kRoll)) * kRadToDeg);
    m.peak_abs_psi_deg = std::max(m.peak_abs_psi_deg, std::abs(state(BlueRov2::kYaw)) * kRadToDeg);
    m.peak_abs_x_m = std::max(m.peak_abs_x_m, std::abs(state(BlueRov2::kNorth)));
    m.peak_abs_y_m = std::max(m.peak_abs_y_m, std::abs(state(BlueRov2::kEast)));
    m.peak_abs_z_m = std::max(m.peak_abs_z_m, std::abs(state(BlueRov2::kDown)));
    if (thrust) m.max_abs_thrust_n = std::max(m.max_abs_thrust_n, thrust->cwiseAbs().maxCoeff());
  };
  Thrust8 at_zero = initial;  // the command at the end of the pre-roll
  for (long i = -pre_roll; i <= steps; ++i) {
    const double t = static_cast<double>(i) * s.plant_step;
    if (i == steps) {
      account(x, nullptr);
      tilt(x);
      pending.push_back({t, x, history.empty() ? initial : history.back(), disturbance(t), controller->samples().size()});
      break;
    }
    const Thrust8 thrust = controller->Compute(i + pre_roll, t, x);
    tilt(x);
    if (i < 0) {  // pre-roll: the arm stowed, nothing recorded
      at_zero = thrust;
      x = plant.Step(x, thrust, disturbance, t, s.plant_step);
      continue;
    }
    account(x, &thrust);
    const Thrust8& before = i >= steps_per_sample ? history[static_cast<size_t>(i - steps_per_sample)] : at_zero;
    m.max_rate_n = std::max(m.max_rate_n, (thrust - before).cwiseAbs().maxCoeff());
    history.push_back(thrust);
    if (i % spec.log_every == 0) pending.push_back({t, x, thrust, disturbance(t), controller->samples().size()});
    x = plant.Step(x, thrust, disturbance, t, s.plant_step);
  }

  result.samples = controller->samples();
  for (const Pending& p : pending) {
    result.rows.push_back({p.time, p.state, Eigen::VectorXd(p.thrust), p.w, p.samples > 0 ? &result.samples[p.samples - 1] : nullptr});
  }
  m.final_pose_error = x.tail<6>().cwiseAbs().maxCoeff();
  m.final_theta_deg = x(BlueRov2::kPitch) * kRadToDeg;
  m.final_x_m = x(BlueRov2::kNorth);
  if (!result.samples.empty()) {
    std::vector<double> times;
    for (const SampleRecord& r : result.samples) {
      times.push_back(r.solve_us);
      m.invalid_samples += r.status == static_cast<int>(runtime::SolveStatus::kInvalidInput);
      m.capped_samples += r.status == static_cast<int>(runtime::SolveStatus::kMaxIterations);
      m.max_newton_iterations = std::max(m.max_newton_iterations, r.newton_iterations);
      m.max_gradient_iterations = std::max(m.max_gradient_iterations, r.gradient_iterations);
    }
    std::sort(times.begin(), times.end());
    m.solve_us_median = times[times.size() / 2];
    m.solve_us_max = times.back();
  }
  return result;
}

}  // namespace holdfast::validation
