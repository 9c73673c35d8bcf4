// The non-template parts of a closed-loop run: ids, fault draws, the run list of a scenario,
// the registry lookup and the figures computed from a finished run (closed_loop_impl.hpp has
// the loop itself).
#include "closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "holdfast/models/koch2017.hpp"
#include "holdfast/runtime/status.hpp"
#include "registry.hpp"

namespace holdfast::validation {
namespace {
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
}

std::string RunSpec::Id() const {
  std::string id = scenario.name + "_" + ControllerName();
  if (Generated()) id += fmt::format("_c{:03d}", static_cast<int>(std::lround(certainty * 100.0)));
  if (scenario.rate_limit > 0.0) id += fmt::format("_rate{:g}", scenario.rate_limit);
  if (scenario.thruster_lag > 0.0) id += fmt::format("_lag{:g}", scenario.thruster_lag);
  return id;
}

Faults DrawFaults(const FaultSpec& k, std::uint64_t seed, const std::vector<std::string>& thruster_names) {
  // The draws, always all of them in this order, so a case's settings change only what they use.
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double s = k.parameter_spread;
  Faults f;
  f.mass = 1.0 + s * unit(rng);
  for (double& a : f.added_mass) a = 1.0 + s * unit(rng);
  for (double& d : f.damping) d = 1.0 + s * unit(rng);
  f.buoyancy = 1.0 + s * unit(rng);
  f.righting = 1.0 + s * unit(rng);
  const int count = static_cast<int>(thruster_names.size());
  const int drawn_thruster = std::uniform_int_distribution<int>(0, count - 1)(rng);
  f.noise_seed = rng();
  f.perturbed = s > 0.0;
  if (!f.perturbed) {  // exactly the nominal vehicle
    const Faults nominal;
    f.mass = nominal.mass;
    f.added_mass = nominal.added_mass;
    f.damping = nominal.damping;
    f.buoyancy = nominal.buoyancy;
    f.righting = nominal.righting;
  }
  if (k.fail_thruster) {
    if (k.failed_thruster_name.empty()) {
      f.failed_thruster = k.failed_thruster >= 0 ? k.failed_thruster : drawn_thruster;
    } else {
      const auto it = std::find(thruster_names.begin(), thruster_names.end(), k.failed_thruster_name);
      if (it == thruster_names.end()) {
        throw std::invalid_argument(fmt::format("failed_thruster: the vehicle has no thruster \"{}\". Fix: use \"random\" or one of {}",
                                                k.failed_thruster_name, fmt::join(thruster_names, ", ")));
      }
      f.failed_thruster = static_cast<int>(it - thruster_names.begin());
    }
  }
  f.failure_known = k.fail_thruster && k.failure_known;
  f.computation_delay = k.computation_delay;
  f.sensors = k.sensors;
  f.measurement_delay = k.measurement_delay;
  f.noise_sigma = k.noise_sigma;
  f.noise_period = k.noise_period;
  return f;
}

const RegisteredController& FindController(const std::string& name) {
  const auto& all = RegisteredControllers();
  const auto it = std::find_if(all.begin(), all.end(), [&](const RegisteredController& c) { return c.name == name; });
  if (it != all.end()) return *it;
  std::vector<std::string> names;
  for (const RegisteredController& c : all) names.push_back(c.name);
  throw std::invalid_argument(fmt::format("no generated controller \"{}\" in this tool. Fix: use one of {} (or add it to the tool's "
                                          "holdfast_add_validation_tool(... CONTROLLERS ...) in CMake)",
                                          name, fmt::join(names, ", ")));
}

std::vector<RunSpec> ScenarioRuns(const Scenario& scenario, const std::vector<std::string>& only, int log_every) {
  std::vector<ScenarioController> chosen;
  if (only.empty()) {
    chosen = scenario.controllers;
  } else {
    for (const std::string& name : only) {
      const auto it = std::find_if(scenario.controllers.begin(), scenario.controllers.end(),
                                   [&](const ScenarioController& c) { return c.name == name || c.label == name; });
      if (it != scenario.controllers.end()) {
        chosen.push_back(*it);
      } else {
        chosen.push_back({name, name});  // open_loop, pilim or any registered controller
      }
    }
  }
  if (chosen.empty()) {
    throw std::invalid_argument(fmt::format("{}: no controllers to run. Fix: list them in the scenario (controllers = [\"pilim\", "
                                            "\"<generated controller>\"]) or give --controller",
                                            scenario.path));
  }
  // The vehicle: the first generated controller of the run list, else of the scenario's list.
  std::string vehicle;
  for (const std::vector<ScenarioController>* list : {static_cast<const std::vector<ScenarioController>*>(&chosen), &scenario.controllers}) {
    for (const ScenarioController& c : *list) {
      if (c.name != "open_loop" && c.name != "pilim" && vehicle.empty()) vehicle = c.name;
    }
  }
  for (const ScenarioController& c : chosen) {
    if (c.name != "open_loop" && c.name != "pilim") FindController(c.name);  // fails early, naming the registered ones
  }
  if (!vehicle.empty()) FindController(vehicle);
  if (vehicle.empty()) {
    throw std::invalid_argument(fmt::format("{}: open_loop and pilim need a vehicle, and no generated controller is in the run or "
                                            "the scenario. Fix: add one (--controller <name> or the scenario's controllers): its "
                                            "vehicle, trim and bounds are used",
                                            scenario.path.empty() ? scenario.name : scenario.path));
  }
  std::vector<RunSpec> runs;
  for (const ScenarioController& c : chosen) {
    RunSpec spec;
    spec.scenario = scenario;
    spec.controller = c;
    spec.vehicle = vehicle;
    spec.log_every = log_every;
    if (scenario.faults.Any()) spec.faults = DrawFaults(scenario.faults, scenario.faults.seed, FindController(vehicle).input_names);
    if (spec.Generated()) {
      for (double c_value : scenario.certainties) {
        spec.certainty = c_value;
        runs.push_back(spec);
      }
    } else {
      spec.certainty = 0.0;
      runs.push_back(spec);
    }
  }
  return runs;
}

RunResult RunClosedLoop(const RunSpec& spec) {
  const RegisteredController& c = FindController(spec.Generated() ? spec.controller.name : spec.vehicle);
  if (spec.log_every < 1) throw std::invalid_argument("RunClosedLoop(): log_every must be positive. Fix: give --log-every >= 1");
  return c.run(spec, c);
}

std::vector<FailureCapacity> SingleFailureCapacity(const RunSpec& spec) {
  const RegisteredController& c = FindController(spec.Generated() ? spec.controller.name : spec.vehicle);
  return c.capacity(spec, c);
}

namespace detail {

void FinishMetrics(RunResult& result, const State& x) {
  RunMetrics& m = result.metrics;
  m.final_pose_error = x.tail<6>().cwiseAbs().maxCoeff();
  m.final_theta_deg = x(10) * kRadToDeg;
  m.final_x_m = x(6);
  if (result.samples.empty()) return;
  std::vector<double> times;
  double cpu_max = 0.0;
  for (const SampleRecord& r : result.samples) {
    times.push_back(r.solve_us);
    cpu_max = std::max(cpu_max, r.solve_cpu_us);
    m.invalid_samples += r.status == static_cast<int>(runtime::SolveStatus::kInvalidInput);
    m.capped_samples += r.status == static_cast<int>(runtime::SolveStatus::kMaxIterations);
    m.max_newton_iterations = std::max(m.max_newton_iterations, r.newton_iterations);
    m.max_gradient_iterations = std::max(m.max_gradient_iterations, r.gradient_iterations);
    m.max_active_bounds = std::max(m.max_active_bounds, r.active_bounds);
  }
  std::sort(times.begin(), times.end());
  m.solve_us_median = times[times.size() / 2];
  m.solve_us_max = times.back();
  m.solve_cpu_us_max = cpu_max;
}

}  // namespace detail
}  // namespace holdfast::validation
