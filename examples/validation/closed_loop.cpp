#include "closed_loop.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "holdfast/models/simulator.hpp"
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
  return id;
}

RunResult RunClosedLoop(const RunSpec& spec) {
  const Scenario& s = spec.scenario;
  std::unique_ptr<Controller> controller;
  switch (spec.controller) {
    case ControllerKind::kOpenLoop: controller = MakeOpenLoop(); break;
    case ControllerKind::kPilim: controller = MakePilim(s); break;
    case ControllerKind::kMpc: controller = MakeMpc(s, spec.certainty); break;
    case ControllerKind::kMpcOffsetFree: controller = MakeOffsetFreeMpc(s, spec.certainty); break;
  }
  const models::Simulator<Model> plant(Model{}, s.plant_step);
  const auto disturbance = [&s](double t) { return Model::Disturbance<double>(s.Disturbance(t)); };
  const long steps = std::lround(s.duration / s.plant_step);

  RunResult result;
  result.spec = spec;
  State x = State::Zero();  // the trim equilibrium: at rest at η_ref = 0 with the trim thrust
  struct Pending {
    double time;
    State state;
    Thrust thrust;
    Vector6 w;
    size_t samples;
  };
  std::vector<Pending> pending;
  RunMetrics& m = result.metrics;
  auto account = [&](const State& state, const Thrust* thrust) {
    m.peak_abs_theta_deg = std::max(m.peak_abs_theta_deg, std::abs(state(Model::kPitch)) * kRadToDeg);
    m.peak_abs_x_m = std::max(m.peak_abs_x_m, std::abs(state(Model::kNorth)));
    m.peak_abs_z_m = std::max(m.peak_abs_z_m, std::abs(state(Model::kDown)));
    if (thrust) m.max_abs_thrust_n = std::max(m.max_abs_thrust_n, thrust->cwiseAbs().maxCoeff());
  };
  for (long i = 0; i <= steps; ++i) {
    const double t = static_cast<double>(i) * s.plant_step;
    if (i == steps) {
      account(x, nullptr);
      pending.push_back({t, x, pending.empty() ? Thrust::Zero() : pending.back().thrust, s.Disturbance(t),
                         controller->samples().size()});
      break;
    }
    const Thrust thrust = controller->Compute(i, t, x);
    account(x, &thrust);
    if (i % spec.log_every == 0) pending.push_back({t, x, thrust, s.Disturbance(t), controller->samples().size()});
    x = plant.Step(x, thrust, disturbance, t, s.plant_step);
  }
  result.samples = controller->samples();
  for (const Pending& p : pending) {
    result.rows.push_back({p.time, p.state, p.thrust, p.w, p.samples > 0 ? &result.samples[p.samples - 1] : nullptr});
  }
  m.final_theta_deg = x(Model::kPitch) * kRadToDeg;
  m.final_x_m = x(Model::kNorth);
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
