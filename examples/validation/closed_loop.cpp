#include "closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include <fmt/format.h>

#include "holdfast/models/simulator.hpp"
#include "holdfast/models/thruster_lag.hpp"
#include "arm_scenario.hpp"
#include "koch2017/koch2017.hpp"

namespace holdfast::validation {
namespace {
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
}

std::string RunSpec::ControllerName() const {
  switch (controller) {
    case ControllerKind::kOpenLoop: return "open_loop";
    case ControllerKind::kPilim: return "pilim";
    case ControllerKind::kMpc: return "mpc";
    case ControllerKind::kMpcOffsetFree: return "mpc_offset_free";
  }
  return "unknown";
}

std::string RunSpec::Id() const {
  std::string id = scenario.name + "_" + ControllerName();
  if (controller == ControllerKind::kMpc || controller == ControllerKind::kMpcOffsetFree) id += fmt::format("_c{:03d}", static_cast<int>(std::lround(certainty * 100.0)));
  if (rate_limit > 0.0) id += fmt::format("_rate{:g}", rate_limit);
  if (thruster_lag > 0.0) id += fmt::format("_lag{:g}", thruster_lag);
  return id;
}

namespace {

/// The plant without or with thruster lag: its state, and the vehicle state the controller sees.
struct DirectPlant {
  using Plant = Model;
  static Plant Make(const RunSpec& spec) { return Model{spec.faults.plant}; }
  static Plant::State<double> Initial() { return Plant::State<double>::Zero(); }
  static State Vehicle(const Plant::State<double>& x) { return x; }
  static Thrust Delivered(const Plant::State<double>&, const Thrust& last_command) { return last_command; }
};
struct LaggedPlant {
  using Plant = models::LaggedThrusters<Model>;
  static Plant Make(const RunSpec& spec) { return Plant(Model{spec.faults.plant}, spec.thruster_lag); }
  static Plant::State<double> Initial(const Thrust& trim) {
    Plant::State<double> x = Plant::State<double>::Zero();
    x.tail<6>() = trim;  // the thrusters already deliver the trim thrust
    return x;
  }
  static State Vehicle(const Plant::State<double>& x) { return x.head<12>(); }
  static Thrust Delivered(const Plant::State<double>& x, const Thrust&) { return x.tail<6>(); }
};

struct Pending {
  double time;
  State state;
  Thrust thrust;
  Vector6 w;
  size_t samples;
};

/// What the controller measures: the vehicle state measurement_delay ago plus noise drawn every
/// noise_period and held in between. Without faults it returns the true state unchanged.
class Sensor {
 public:
  Sensor(const Faults& faults, double plant_step)
      : sigma_(faults.noise_sigma), delay_steps_(std::lround(faults.measurement_delay / plant_step)),
        noise_steps_(std::max(1L, std::lround(faults.noise_period / plant_step))), rng_(faults.noise_seed),
        noisy_(faults.noise_sigma.cwiseAbs().maxCoeff() > 0.0) {
    if (delay_steps_ < 0 || std::abs(static_cast<double>(delay_steps_) * plant_step - faults.measurement_delay) > 1e-9) {
      throw std::invalid_argument(fmt::format("Sensor(): measurement delay {} s is not a non-negative multiple of the plant "
                                              "step {} s. Fix: use a multiple of the plant step",
                                              faults.measurement_delay, plant_step));
    }
    history_.resize(static_cast<size_t>(delay_steps_ + 1), State::Zero());
  }

  /// Called once per plant step i with the true vehicle state; before the delay has elapsed the
  /// sensor reports the initial state.
  State Measure(long i, const State& truth) {
    const size_t n = history_.size();
    if (i == 0) std::fill(history_.begin(), history_.end(), truth);
    history_[static_cast<size_t>(i) % n] = truth;
    State measured = history_[static_cast<size_t>(i + 1) % n];  // the state delay_steps_ ago
    if (!noisy_) return measured;
    if (i % noise_steps_ == 0) {
      for (int k = 0; k < measured.size(); ++k) noise_(k) = sigma_(k) * normal_(rng_);
    }
    return measured + noise_;
  }

 private:
  State sigma_;
  long delay_steps_, noise_steps_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  bool noisy_;
  State noise_ = State::Zero();
  std::vector<State> history_;
};

template <typename PlantKind, typename Initial>
void Simulate(const RunSpec& spec, Controller& controller, const Initial& initial, RunMetrics& m,
              std::vector<Pending>& pending, State& final_state) {
  const Scenario& s = spec.scenario;
  const auto plant_model = PlantKind::Make(spec);
  const models::Simulator<typename PlantKind::Plant> plant(plant_model, s.plant_step);
  const auto disturbance = [&s](double t) { return Model::Disturbance<double>(s.Disturbance(t)); };
  const long steps = std::lround(s.duration / s.plant_step);
  const long steps_per_sample = std::lround(0.2 / s.plant_step);
  auto x = initial;
  std::vector<Thrust> history;  // commanded thrust per plant step, for the rate measure
  history.reserve(static_cast<size_t>(steps));
  auto account = [&](const State& state, const Thrust* thrust) {
    m.peak_abs_theta_deg = std::max(m.peak_abs_theta_deg, std::abs(state(Model::kPitch)) * kRadToDeg);
    m.peak_abs_phi_deg = std::max(m.peak_abs_phi_deg, std::abs(state(Model::kRoll)) * kRadToDeg);
    m.peak_abs_psi_deg = std::max(m.peak_abs_psi_deg, std::abs(state(Model::kYaw)) * kRadToDeg);
    m.peak_abs_y_m = std::max(m.peak_abs_y_m, std::abs(state(Model::kEast)));
    m.peak_abs_x_m = std::max(m.peak_abs_x_m, std::abs(state(Model::kNorth)));
    m.peak_abs_z_m = std::max(m.peak_abs_z_m, std::abs(state(Model::kDown)));
    if (thrust) m.max_abs_thrust_n = std::max(m.max_abs_thrust_n, thrust->cwiseAbs().maxCoeff());
  };
  const Thrust trim = MakeOpenLoop()->Compute(0, 0.0, State::Zero(), Thrust::Zero());
  Sensor sensor(spec.faults, s.plant_step);
  for (long i = 0; i <= steps; ++i) {
    const double t = static_cast<double>(i) * s.plant_step;
    const State vehicle = PlantKind::Vehicle(x);
    if (i == steps) {
      account(vehicle, nullptr);
      pending.push_back({t, vehicle, history.empty() ? trim : history.back(), s.Disturbance(t), controller.samples().size()});
      final_state = vehicle;
      break;
    }
    const Thrust thrust = controller.Compute(i, t, sensor.Measure(i, vehicle), PlantKind::Delivered(x, history.empty() ? trim : history.back()));
    account(vehicle, &thrust);
    const Thrust& before = i >= steps_per_sample ? history[static_cast<size_t>(i - steps_per_sample)] : trim;
    m.max_rate_n = std::max(m.max_rate_n, (thrust - before).cwiseAbs().maxCoeff());
    history.push_back(thrust);
    if (i % spec.log_every == 0) pending.push_back({t, vehicle, thrust, s.Disturbance(t), controller.samples().size()});
    Thrust applied = thrust;
    if (spec.faults.failed_thruster >= 0) applied(spec.faults.failed_thruster) = 0.0;  // stuck at 0 N
    x = plant.Step(x, applied, disturbance, t, s.plant_step);
  }
}

}  // namespace

RunResult RunClosedLoop(const RunSpec& spec) {
  if (spec.scenario.arm) return RunArmClosedLoop(spec);
  const Scenario& s = spec.scenario;
  // Runs with a rate limit use the thruster-aware controllers (rate limit and lag model built in).
  const bool rate_limited = spec.rate_limit > 0.0;
  if (rate_limited && spec.rate_limit != kGeneratedRateLimit &&
      (spec.controller == ControllerKind::kMpc || spec.controller == ControllerKind::kMpcOffsetFree)) {
    throw std::invalid_argument(fmt::format("RunClosedLoop(): the generated thruster-aware controllers use {} N per sample, "
                                            "got {}. Fix: use --rate-limit {} or regenerate specs/*_lagged.toml",
                                            kGeneratedRateLimit, spec.rate_limit, kGeneratedRateLimit));
  }
  std::unique_ptr<Controller> controller;
  switch (spec.controller) {
    case ControllerKind::kOpenLoop: controller = MakeOpenLoop(); break;
    case ControllerKind::kPilim: controller = MakePilim(s, spec.rate_limit); break;
    case ControllerKind::kMpc: controller = MakeMpc(s, spec.certainty, rate_limited); break;
    case ControllerKind::kMpcOffsetFree: controller = MakeOffsetFreeMpc(s, spec.certainty, rate_limited); break;
  }
  RunResult result;
  result.spec = spec;
  result.thrust_names = {"F1", "F2", "F3", "F4", "F5", "F6"};
  RunMetrics& m = result.metrics;
  std::vector<Pending> pending;
  State x = State::Zero();
  if (spec.thruster_lag > 0.0) {
    const Thrust trim = MakeOpenLoop()->Compute(0, 0.0, State::Zero(), Thrust::Zero());
    Simulate<LaggedPlant>(spec, *controller, LaggedPlant::Initial(trim), m, pending, x);
  } else {
    Simulate<DirectPlant>(spec, *controller, DirectPlant::Initial(), m, pending, x);
  }
  result.samples = controller->samples();
  for (const Pending& p : pending) {
    result.rows.push_back({p.time, p.state, Eigen::VectorXd(p.thrust), p.w, p.samples > 0 ? &result.samples[p.samples - 1] : nullptr});
  }
  m.final_pose_error = x.tail<6>().cwiseAbs().maxCoeff();
  m.final_theta_deg = x(Model::kPitch) * kRadToDeg;
  m.final_x_m = x(Model::kNorth);
  if (!result.samples.empty()) {
    std::vector<double> times;
    double cpu_max = 0.0;
    for (const SampleRecord& r : result.samples) {
      times.push_back(r.solve_us);
      cpu_max = std::max(cpu_max, r.solve_cpu_us);
      m.invalid_samples += r.status == static_cast<int>(runtime::SolveStatus::kInvalidInput);
      m.capped_samples += r.status == static_cast<int>(runtime::SolveStatus::kMaxIterations);
      m.max_newton_iterations = std::max(m.max_newton_iterations, r.newton_iterations);
      m.max_gradient_iterations = std::max(m.max_gradient_iterations, r.gradient_iterations);
    }
    std::sort(times.begin(), times.end());
    m.solve_us_median = times[times.size() / 2];
    m.solve_us_max = times.back();
    m.solve_cpu_us_max = cpu_max;
  }
  return result;
}

}  // namespace holdfast::validation
