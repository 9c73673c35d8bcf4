#pragma once
/// @file
/// A generated controller in the closed loop, as templates on its Descriptor (emitted in every
/// generated header): the controller with the preview of eq. 4.1, its registry entry and its
/// step timing. Included by the registration sources CMake writes (registry.hpp), not by
/// hand-written code; the plant side is compiled once in the library (vehicle_run.hpp).

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <fmt/format.h>

#include "closed_loop.hpp"
#include "holdfast/runtime/estimator.hpp"
#include "holdfast/runtime/mpc_step.hpp"
#include "registry.hpp"
#include "sensor.hpp"
#include "vehicle_run.hpp"

namespace holdfast::validation {
namespace detail {

/// Whether generated controller D carries an estimator (spec [estimator]); Descriptors without
/// one do not declare kHasEstimator.
template <typename D, typename = void>
struct HasEstimator : std::false_type {};
template <typename D>
struct HasEstimator<D, std::void_t<decltype(D::kHasEstimator)>> : std::bool_constant<D::kHasEstimator> {};

template <typename D, bool = HasEstimator<D>::value>
struct EstimatorOf {
  struct Workspace {};
  static constexpr bool kComputationDelay = false;
};
template <typename D>
struct EstimatorOf<D, true> {
  using Workspace = typename D::EstimatorWorkspace;
  static constexpr bool kComputationDelay = D::kComputationDelay;
};

/// The generated controller D with the preview of eq. 4.1: at sample k it sees c·w((k + j) Ts)
/// held over prediction step j, j = 0..N−1, on its previewed channels.
template <typename D>
class GeneratedController final : public LoopController<D::kNumInputs> {
 public:
  using Thrust = typename LoopController<D::kNumInputs>::Thrust;
  GeneratedController(const RunSpec& spec, const Thrust& initial, long pre_roll_samples)
      : scenario_(spec.scenario), certainty_(spec.certainty), keep_inputs_(spec.keep_step_inputs),
        steps_per_sample_(std::lround(D::kSampleTime / spec.scenario.plant_step)), pre_roll_samples_(pre_roll_samples),
        workspace_(std::make_unique<typename D::Workspace>()),
        estimator_(std::make_unique<typename EstimatorOf<D>::Workspace>()),
        delayed_(EstimatorOf<D>::kComputationDelay || spec.faults.computation_delay), held_(initial), pending_(initial) {
    D::Reset(*workspace_);
    if constexpr (EstimatorOf<D>::kComputationDelay) {
      // What the actuators apply until the first computed thrust takes over.
      workspace_->previous_thrust = initial.template cast<typename D::Scalar>();
      workspace_->has_previous_thrust = true;
    }
    if (spec.faults.failure_known && spec.faults.failed_thruster >= 0) {
      // The controller is told: that thruster's run-time bounds are 0 N (the QP redistributes).
      const auto& p = D::problem();
      typename D::InputVector lower = Eigen::Map<const typename D::InputVector>(p.input_lower);
      typename D::InputVector upper = Eigen::Map<const typename D::InputVector>(p.input_upper);
      lower(spec.faults.failed_thruster) = 0;
      upper(spec.faults.failed_thruster) = 0;
      if (runtime::MpcSetInputBounds(p, *workspace_, lower, upper) != runtime::SolveStatus::kConverged) {
        throw std::invalid_argument(fmt::format("RunClosedLoop(): {}: 0 N is outside the bounds of thruster {}; a known failure "
                                                "cannot be declared. Fix: drop failure_known",
                                                D::kName, D::kInputNames[spec.faults.failed_thruster]));
      }
    }
    if constexpr (HasEstimator<D>::value) {
      // The estimate starts at the operating point, with the spec's initial_std around it.
      runtime::EstimatorReset(D::estimator_model(), D::EstimatorWorkspace::Vector::Zero(), *estimator_);
    }
    const auto& p = D::problem();
    for (int i = 0; i < D::kNumInputs; ++i) trim_(i) = static_cast<double>(p.trim_input[i]);
  }

  bool TakesReadings() const override { return HasEstimator<D>::value; }

  /// The estimator warm-up: at each sample, the readings fused and the filter predicted through
  /// the thrust held meanwhile (the initial thrust) and the previewed disturbance, as
  /// StepWithReadings() does with the thrust it returns; no step, nothing recorded.
  void Observe(long step, Sensor& sensor) override {
    if constexpr (HasEstimator<D>::value) {
      if (step % steps_per_sample_ != 0) return;
      using Scalar = typename D::Scalar;
      const int count = ReadingsSince(step, sensor);
      (void)runtime::EstimatorUpdate(D::estimator_model(), readings_.data(), count, *estimator_);
      const long k = step / steps_per_sample_ - pre_roll_samples_;
      Eigen::Matrix<Scalar, D::kNumPreviewed == 0 ? 1 : D::kNumPreviewed, 1> w;
      w.setZero();
      for (int r = 0; r < D::kNumPreviewed; ++r) {
        const int channel = D::kPreviewedChannelIndices[r];
        const double now = scenario_.Disturbance(static_cast<double>(k) * D::kSampleTime)(channel);
        const double next = scenario_.Disturbance(static_cast<double>(k + 1) * D::kSampleTime)(channel);
        w(r) = static_cast<Scalar>(certainty_ * (D::kHorizon > 1 ? 0.5 * (now + next) : now));
      }
      const typename D::InputVector applied = (held_ - trim_).template cast<Scalar>();
      (void)runtime::EstimatorPredict(D::estimator_model(), applied, w, *estimator_);
    } else {
      (void)step;
      (void)sensor;
    }
  }

  Thrust Compute(long step, double, const State& vehicle, const Thrust& delivered, Sensor& sensor) override {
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
    runtime::StepInfo info;
    runtime::EstimatorInfo estimator_info;
    if constexpr (HasEstimator<D>::value) {
      // The readings fused first (so that the records hold x̂[k|k]), then the combined step on
      // them (its own update has nothing left to fuse): step on the estimate, then prediction.
      const int count = ReadingsSince(step, sensor);
      estimator_info = runtime::EstimatorUpdate(D::estimator_model(), readings_.data(), count, *estimator_);
      const Eigen::Map<const typename D::StateVector> x_p(D::problem().operating_state);
      // The records and --bench re-time Step() on x̂[k|k]: the QP this step solved for a plain
      // estimator controller; for an offset-free one (d̂ from the estimator) or one with a
      // computation delay (the predicted start) a QP of the same size and data, not the same one.
      x = x_p + estimator_->estimate.template head<D::kNumStates>();
      runtime::EstimatorInfo predicted;
      info = D::StepWithReadings(nullptr, 0, reference, preview, *estimator_, *workspace_, thrust, &predicted);
      if (predicted.status != runtime::SolveStatus::kConverged) estimator_info.status = predicted.status;
    } else {
      info = D::Step(x, reference, preview, *workspace_, thrust);
    }
    const auto stop = std::chrono::steady_clock::now();
    const double cpu_stop = ThreadCpuMicroseconds();
    if (delayed_) {  // computed now, applied from the next sample
      held_ = pending_;
      pending_ = thrust.template cast<double>();
    } else {
      held_ = thrust.template cast<double>();
    }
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
      r.readings_fused = estimator_info.fused;
      r.readings_rejected = estimator_info.rejected_invalid + estimator_info.rejected_late + estimator_info.rejected_gate;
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
        for (int i = 0; i < D::kNumInputs; ++i) r.thrust.push_back(static_cast<double>(thrust(i)));
      }
      samples_.push_back(std::move(r));
    }
    return held_;
  }

  const std::vector<SampleRecord>& samples() const override { return samples_; }

 private:
  /// The readings that arrived since the last sample, each state's newest one, as the
  /// estimator's deviations from x_p with their age in samples; returns their count. A sensor
  /// faster than the controller (an IMU at 50 Hz) is decimated to the controller's rate: the
  /// filter has one slot per sample, and an average over the interval would stand for the state
  /// half an interval ago with a variance σ²/n that hides that lag (measured: worse).
  int ReadingsSince(long step, Sensor& sensor) {
    using Scalar = typename D::Scalar;
    const auto& p = D::problem();
    const std::vector<SensorReading> arrived = sensor.TakeReadings();
    int newest[12];
    for (int& k : newest) k = -1;
    for (int k = 0; k < static_cast<int>(arrived.size()); ++k) {
      const SensorReading& r = arrived[static_cast<size_t>(k)];
      if (newest[r.state] < 0 || arrived[static_cast<size_t>(newest[r.state])].taken_step <= r.taken_step) newest[r.state] = k;
    }
    readings_.clear();
    for (int i = 0; i < 12; ++i) {
      if (newest[i] < 0) continue;
      const SensorReading& r = arrived[static_cast<size_t>(newest[i])];
      runtime::Reading<Scalar> out;
      out.state_index = i;
      out.value = static_cast<Scalar>(r.value - static_cast<double>(p.operating_state[i]));
      out.variance = static_cast<Scalar>(r.variance);
      out.age = static_cast<int>(std::lround(static_cast<double>(step - r.taken_step) / static_cast<double>(steps_per_sample_)));
      readings_.push_back(out);
    }
    return static_cast<int>(readings_.size());
  }

  const Scenario& scenario_;
  double certainty_;
  bool keep_inputs_;
  long steps_per_sample_;
  long pre_roll_samples_;
  std::unique_ptr<typename D::Workspace> workspace_;
  std::unique_ptr<typename EstimatorOf<D>::Workspace> estimator_;
  std::vector<runtime::Reading<typename D::Scalar>> readings_;
  bool delayed_;  ///< the thrust computed at a sample is applied at the next
  Thrust held_;
  Thrust pending_;
  Thrust trim_;
  std::vector<SampleRecord> samples_;
};

template <typename D>
std::unique_ptr<LoopController<D::kNumInputs>> MakeGenerated(const RunSpec& spec, const Eigen::Matrix<double, D::kNumInputs, 1>& initial,
                                                             long pre_roll_samples) {
  return std::make_unique<GeneratedController<D>>(spec, initial, pre_roll_samples);
}

/// What the plant side needs of controller D: name, spec, sample time, trim and bounds.
template <typename D>
VehicleController<D::kNumInputs> VehicleOf(const RegisteredController& self) {
  VehicleController<D::kNumInputs> c;
  c.name = D::kName;
  c.spec_path = self.spec_path;
  c.sample_time = D::kSampleTime;
  const auto& p = D::problem();
  for (int i = 0; i < D::kNumInputs; ++i) {
    c.trim(i) = static_cast<double>(p.trim_input[i]);
    c.lower(i) = static_cast<double>(p.input_lower[i]);
    c.upper(i) = static_cast<double>(p.input_upper[i]);
    c.input_names.emplace_back(D::kInputNames[i]);
  }
  return c;
}

/// Controller D's run: its vehicle's plant (the library's RunVehicle) with D in the loop.
template <typename D>
RunResult Run(const RunSpec& spec, const RegisteredController& self) {
  constexpr int Nu = D::kNumInputs;
  if constexpr (Nu != 6 && Nu != 8) {
    throw std::invalid_argument(fmt::format("RunClosedLoop(): {} has {} inputs; the closed loop simulates vehicles with 6 or 8 "
                                            "thrusters (models/registry.hpp). Fix: validate a 6- or 8-thruster controller",
                                            D::kName, Nu));
  } else {
    VehicleController<Nu> c = VehicleOf<D>(self);
    c.make = &MakeGenerated<D>;
    return RunVehicle<Nu>(spec, c);
  }
}

/// Controller D's vehicle against single thruster failures (SingleFailureCapacity()).
template <typename D>
std::vector<FailureCapacity> Capacity(const RunSpec& spec, const RegisteredController& self) {
  constexpr int Nu = D::kNumInputs;
  if constexpr (Nu != 6 && Nu != 8) {
    throw std::invalid_argument(fmt::format("SingleFailureCapacity(): {} has {} inputs; the closed loop simulates vehicles with 6 or 8 "
                                            "thrusters. Fix: use a 6- or 8-thruster controller",
                                            D::kName, Nu));
  } else {
    return CapacityOfVehicle<Nu>(spec, VehicleOf<D>(self));
  }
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
  c.capacity = &detail::Capacity<D>;
  return c;
}

}  // namespace holdfast::validation

#include "bench_impl.hpp"
