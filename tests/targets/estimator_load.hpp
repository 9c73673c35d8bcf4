#pragma once
// The worst case of a generated controller's StepWithReadings() for the target images
// (target_test.cpp, scenario_steps.cpp, footprint.cpp; docs/targets.md, "Estimator and step").
//
// EstimatorUpdate()'s work is bounded by its workspace: in one call it replays at most MaxDelay
// time updates and fuses at most (MaxDelay + 1) · MaxReadings readings, and the step's by its
// iteration caps. The worst-case sequence reaches both (R = MaxReadings, D = MaxDelay):
//   - the samples k ≡ 0 (mod D + 1) take R − 1 readings of their own, every other sample R;
//   - a sample k ≡ D (mod D + 1), from k = D on, also brings one reading taken D samples ago,
//     which fills that sample (R − 1 + 1): the call replays the whole history, all D + 1 samples
//     of it full, (D + 1) · R fusions and D time updates (R + 1 readings in the call);
//   - the readings of the current sample are the state of a recorded closed-loop run (the
//     recovery from a large offset) within ±5 mm or mrad, so the estimate follows it and every
//     step's QP is as hard as the recording's; the late one is within 5 mm of the prior of the
//     sample it belongs to, so that no gate drops it. The data depend only on the recording and
//     the filter's own state: the same bits on every target.
// WorstCaseEstimator checks each call: every reading fused, and on the filling calls the whole
// history replayed and every sample of it full.
#include <limits>
#include <type_traits>

#include "holdfast/runtime/estimated_step.hpp"
#include "platform.h"

namespace holdfast::target_images {

/// True for a controller Descriptor with a spec [estimator] (StepWithReadings()).
template <typename D, typename = void>
struct HasEstimator : std::false_type {};
template <typename D>
struct HasEstimator<D, std::void_t<decltype(D::kHasEstimator)>> : std::bool_constant<D::kHasEstimator> {};

/// Readings one WorstCaseReadings() call writes at most.
template <typename D>
inline constexpr int kWorstCaseReadings = D::EstimatorWorkspace::kMaxReadings + (D::EstimatorWorkspace::kMaxDelay > 0 ? 1 : 0);

/// Whether call `sample` of the sequence is one that replays the full history.
template <typename D>
constexpr bool FillsHistory(int sample) noexcept {
  constexpr int kDelay = D::EstimatorWorkspace::kMaxDelay;
  return kDelay > 0 && sample >= kDelay && sample % (kDelay + 1) == kDelay;
}

/// Writes the readings of call `sample` into `out` (at most kWorstCaseReadings<D>); `state` is
/// the recorded state of this sample relative to the operating point. Returns their number.
template <typename D>
int WorstCaseReadings(const typename D::EstimatorWorkspace& estimator, int sample, const typename D::StateVector& state,
                      typename D::Reading* out) noexcept {
  using Scalar = typename D::Scalar;
  using Workspace = typename D::EstimatorWorkspace;
  constexpr int kReadings = Workspace::kMaxReadings;
  constexpr int kDelay = Workspace::kMaxDelay;
  const int own = kDelay > 0 && sample % (kDelay + 1) == 0 ? kReadings - 1 : kReadings;
  int n = 0;
  for (int m = 0; m < own; ++m) {
    const int i = (sample + m) % D::kNumStates;
    const Scalar offset = Scalar(m % 2 == 0 ? 0.005 : -0.005);
    out[n++] = typename D::Reading{i, state(i) + offset, Scalar(1e-4), 0};
  }
  if (FillsHistory<D>(sample)) {
    const int i = sample % D::kNumStates;
    const auto& oldest = estimator.slots[(estimator.head - kDelay + Workspace::kSlots) % Workspace::kSlots];
    out[n++] = typename D::Reading{i, oldest.prior_mean(i) + Scalar(0.005), Scalar(1e-4), kDelay};
  }
  return n;
}

/// The measured worst-case samples of one estimator controller, in order from a reset: Step()
/// is runtime::EstimatedStep (the code StepWithReadings() forwards to) on a copy of the problem
/// whose solves all run to both iteration caps; EstimatorOnly() the estimator's share of it,
/// EstimatorUpdate + EstimatorPredict on the same kind of readings. Each call is one marker region
/// of the instruction-count plugin; `stack` is the stack it used (bare metal, else −1).
template <typename D>
class WorstCaseEstimator {
 public:
  using Scalar = typename D::Scalar;
  static constexpr int kDelay = D::EstimatorWorkspace::kMaxDelay;

  WorstCaseEstimator() : capped_(D::problem()) {
    capped_.tolerance = std::numeric_limits<Scalar>::min();
    capped_.hessian_norm = Scalar(0);  // no rounding term: no certificate may end the search as rounding-dominated
  }

  /// The two measured passes over the recording: the step on readings at the caps, and the
  /// estimator alone (the image's output sets cap_estimated and estimator).
  enum class Pass { kStepAtCaps, kEstimatorAlone };
  static constexpr Pass kPasses[] = {Pass::kStepAtCaps, Pass::kEstimatorAlone};
  static constexpr const char* SetName(Pass pass) noexcept { return pass == Pass::kStepAtCaps ? "cap_estimated" : "estimator"; }

  /// From a reset at the recording's first `state`.
  void Reset(typename D::Workspace& workspace, const typename D::StateVector& state) noexcept {
    D::Reset(workspace);
    typename D::EstimatorWorkspace::Vector mean = D::EstimatorWorkspace::Vector::Zero();
    mean.template head<D::kNumStates>() = Deviation(state);
    runtime::EstimatorReset(D::estimator_model(), mean, estimator_);
    sample_ = 0;
  }

  /// One measured sample of `pass` on the recorded `state`, `reference` and `preview`: Step() or
  /// EstimatorOnly().
  runtime::StepInfo Sample(Pass pass, const typename D::StateVector& state, const typename D::StateVector& reference,
                           const typename D::PreviewMatrix& preview, typename D::Workspace& workspace, typename D::InputVector& thrust,
                           runtime::EstimatorInfo& e, long& stack) noexcept {
    return pass == Pass::kStepAtCaps ? Step(state, reference, preview, workspace, thrust, e, stack)
                                     : EstimatorOnly(state, preview, thrust, e, stack);
  }

  runtime::StepInfo Step(const typename D::StateVector& state, const typename D::StateVector& reference,
                         const typename D::PreviewMatrix& preview, typename D::Workspace& workspace, typename D::InputVector& thrust,
                         runtime::EstimatorInfo& e, long& stack) noexcept {
    const int count = Readings(state);
    hf_stack_mark();
    hf_marker_begin();
    const runtime::StepInfo info = runtime::EstimatedStep<D::kComputationDelay>(capped_, D::estimator_model(), readings_, count,
                                                                                reference, preview, estimator_, workspace, thrust, &e);
    hf_marker_end();
    stack = hf_stack_since_mark();
    Close(e, count);
    return info;
  }

  /// The "thrust" it leaves is the first entries of the estimate, its StepInfo the readings fused
  /// (newton_iterations) and the time updates replayed (gradient_iterations).
  runtime::StepInfo EstimatorOnly(const typename D::StateVector& state, const typename D::PreviewMatrix& preview,
                                  typename D::InputVector& first_entries, runtime::EstimatorInfo& e, long& stack) noexcept {
    const int count = Readings(state);
    hf_stack_mark();
    hf_marker_begin();
    e = runtime::EstimatorUpdate(D::estimator_model(), readings_, count, estimator_);
    const runtime::EstimatorInfo predict =
        runtime::EstimatorPredict(D::estimator_model(), D::InputVector::Zero(), preview.col(0), estimator_);
    hf_marker_end();
    stack = hf_stack_since_mark();
    if (predict.status != runtime::SolveStatus::kConverged) e.status = predict.status;
    Close(e, count);
    runtime::StepInfo info;
    info.status = e.status;
    info.newton_iterations = e.fused;
    info.gradient_iterations = e.replayed_samples;
    info.optimality = 0.0;
    for (int i = 0; i < D::kNumInputs; ++i) first_entries(i) = estimator_.estimate(i < D::kEstimatorStates ? i : 0);
    return info;
  }

  /// Null when the last call reached its bounds (every reading fused; on a filling call the
  /// whole history replayed with (MaxDelay + 1) · MaxReadings readings in it), else what it missed.
  [[nodiscard]] const char* missed() const noexcept { return missed_; }
  [[nodiscard]] int sample() const noexcept { return sample_; }

 private:
  static typename D::StateVector Deviation(const typename D::StateVector& state) noexcept {
    return state - Eigen::Map<const typename D::StateVector>(D::problem().operating_state);
  }
  int Readings(const typename D::StateVector& state) noexcept {
    return WorstCaseReadings<D>(estimator_, sample_, Deviation(state), readings_);
  }
  void Close(const runtime::EstimatorInfo& e, int count) noexcept {
    using Workspace = typename D::EstimatorWorkspace;
    missed_ = nullptr;
    if (e.fused != count || e.rejected_invalid + e.rejected_late + e.rejected_gate != 0) missed_ = "a worst-case reading was not fused";
    if (FillsHistory<D>(sample_)) {
      // After the call's prediction the oldest sample's slot is the new, empty current one; the
      // D others must be full (the oldest one was: its R − 1 own readings, checked at its call,
      // and the late one, fused now).
      int held = 0;
      for (const auto& slot : estimator_.slots) held += slot.count;
      if (e.replayed_samples != kDelay) missed_ = "the worst case did not replay the whole history";
      if (held != kDelay * Workspace::kMaxReadings) missed_ = "the worst case did not fill every sample of the history";
    }
    ++sample_;
  }

  typename D::Problem capped_;
  typename D::EstimatorWorkspace estimator_;
  typename D::Reading readings_[kWorstCaseReadings<D>];
  int sample_ = 0;
  const char* missed_ = nullptr;
};

}  // namespace holdfast::target_images
