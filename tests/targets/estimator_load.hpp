#pragma once
// The worst case of a generated controller's StepWithReadings() for the target images
// (target_test.cpp, scenario_steps.cpp, footprint.cpp; docs/targets.md, "Estimator and step").
//
// EstimatorUpdate()'s work is bounded by its workspace: in one call it replays at most MaxDelay
// time updates and fuses at most (MaxDelay + 1) · MaxReadings readings (every sample of the
// history full). WorstCaseReadings() writes the readings of one call that reach both bounds
// once MaxDelay such calls have filled the history: MaxReadings − 1 readings at age 0 and one
// at age MaxDelay (whose sample held MaxReadings − 1 and is full after it; the first MaxDelay
// calls, which fill the history, get only the MaxReadings − 1 of age 0), so that the call
// fuses the newest sample's readings and replays the whole history. Each reading is within
// 5 mm (or 5 mrad, 5 mm/s) of the estimate, so that no gate drops one, and the data depend
// only on the estimate: the same bits on every target.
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

/// Readings one WorstCaseReadings() call writes.
template <typename D>
inline constexpr int kWorstCaseReadings = D::EstimatorWorkspace::kMaxReadings;

/// Writes kWorstCaseReadings<D> readings for call `sample` into `out`; returns their number.
template <typename D>
int WorstCaseReadings(const typename D::EstimatorWorkspace& estimator, int sample, typename D::Reading* out) noexcept {
  using Scalar = typename D::Scalar;
  constexpr int kReadings = D::EstimatorWorkspace::kMaxReadings;
  constexpr int kDelay = D::EstimatorWorkspace::kMaxDelay;
  constexpr int kFresh = kDelay > 0 ? kReadings - 1 : kReadings;
  int n = 0;
  for (int m = 0; m < kFresh; ++m) {
    const int i = (sample + m) % D::kNumStates;
    const Scalar offset = Scalar(m % 2 == 0 ? 0.005 : -0.005);
    out[n++] = typename D::Reading{i, estimator.estimate(i) + offset, Scalar(1e-4), 0};
  }
  if (kDelay > 0 && sample >= kDelay) {  // the history is full: one reading for its oldest sample
    const int i = sample % D::kNumStates;
    out[n++] = typename D::Reading{i, estimator.estimate(i) + Scalar(0.005), Scalar(1e-4), kDelay};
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

  void Reset(typename D::Workspace& workspace) noexcept {
    D::Reset(workspace);
    runtime::EstimatorReset(D::estimator_model(), decltype(estimator_.estimate)::Zero(), estimator_);
    sample_ = 0;
  }

  runtime::StepInfo Step(const typename D::StateVector& reference, const typename D::PreviewMatrix& preview,
                         typename D::Workspace& workspace, typename D::InputVector& thrust, runtime::EstimatorInfo& e,
                         long& stack) noexcept {
    const int count = Readings();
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
  runtime::StepInfo EstimatorOnly(const typename D::PreviewMatrix& preview, typename D::InputVector& first_entries,
                                  runtime::EstimatorInfo& e, long& stack) noexcept {
    const int count = Readings();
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

  /// Null when the last call reached both bounds (every reading fused, and once the history is
  /// full the whole history replayed), else what it missed.
  [[nodiscard]] const char* missed() const noexcept { return missed_; }
  [[nodiscard]] int sample() const noexcept { return sample_; }

 private:
  int Readings() noexcept { return WorstCaseReadings<D>(estimator_, sample_, readings_); }
  void Close(const runtime::EstimatorInfo& e, int count) noexcept {
    missed_ = nullptr;
    if (e.fused != count || e.rejected_invalid + e.rejected_late + e.rejected_gate != 0) missed_ = "a worst-case reading was not fused";
    if (sample_ >= kDelay && e.replayed_samples != kDelay) missed_ = "the worst case did not replay the whole history";
    ++sample_;
  }

  typename D::Problem capped_;
  typename D::EstimatorWorkspace estimator_;
  typename D::Reading readings_[kWorstCaseReadings<D>];
  int sample_ = 0;
  const char* missed_ = nullptr;
};

}  // namespace holdfast::target_images
