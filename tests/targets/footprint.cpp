// The footprint image: the least firmware that runs a generated controller (one instance, one
// step on inputs from memory), so that its flash and RAM are the controller's plus a few hundred
// bytes of start-up code (docs/targets.md). Built like target_test.cpp. A controller with an
// estimator runs as its firmware would: EstimatorReset() once, then StepWithReadings() on the
// readings of the sample (the estimator's workspace in .bss beside the controller's).
#define HOLDFAST_STRINGIFY2(x) #x
#define HOLDFAST_STRINGIFY(x) HOLDFAST_STRINGIFY2(x)
#include HOLDFAST_STRINGIFY(HOLDFAST_CONTROLLER/HOLDFAST_CONTROLLER.hpp)

#include "estimator_load.hpp"

namespace ctl = holdfast::generated::HOLDFAST_CONTROLLER;

namespace {
ctl::Workspace workspace;
volatile ctl::Scalar measured[ctl::kNumStates];  // written by the sensor fusion, here never
volatile ctl::Scalar command[ctl::kNumInputs];   // read by the thruster driver

/// One sample: Step() on the measured state.
template <typename D, bool = holdfast::target_images::HasEstimator<D>::value>
struct Sample {
  static holdfast::runtime::StepInfo Run(const ctl::StateVector& reference, const ctl::PreviewMatrix& preview, ctl::InputVector& thrust) {
    ctl::StateVector x;
    for (int i = 0; i < ctl::kNumStates; ++i) x(i) = measured[i];
    return ctl::Step(x, reference, preview, workspace, thrust);
  }
};

/// With an estimator: StepWithReadings() on the readings a sensor driver left in memory.
template <typename D>
struct Sample<D, true> {
  static constexpr int kReadings = holdfast::target_images::kWorstCaseReadings<D>;
  static inline typename D::EstimatorWorkspace estimator;
  static inline volatile int reading_count;
  static inline volatile int reading_state[kReadings];
  static inline volatile int reading_age[kReadings];
  static inline volatile typename D::Scalar reading_value[kReadings];
  static inline volatile typename D::Scalar reading_variance[kReadings];

  static holdfast::runtime::StepInfo Run(const ctl::StateVector& reference, const ctl::PreviewMatrix& preview, ctl::InputVector& thrust) {
    holdfast::runtime::EstimatorReset(D::estimator_model(), decltype(estimator.estimate)::Zero(), estimator);
    typename D::Reading readings[kReadings];
    const int count = reading_count < kReadings ? reading_count : kReadings;
    for (int m = 0; m < count; ++m) readings[m] = {reading_state[m], reading_value[m], reading_variance[m], reading_age[m]};
    return D::StepWithReadings(readings, count, reference, preview, estimator, workspace, thrust, nullptr);
  }
};
}  // namespace

int main() {
  const ctl::StateVector reference = Eigen::Map<const ctl::StateVector>(ctl::problem().operating_state);
  const ctl::PreviewMatrix preview = ctl::PreviewMatrix::Zero();
  ctl::InputVector thrust;
  const auto info = Sample<ctl::Descriptor>::Run(reference, preview, thrust);
  for (int i = 0; i < ctl::kNumInputs; ++i) command[i] = thrust(i);
  return info.status == holdfast::runtime::SolveStatus::kInvalidInput ? 1 : 0;
}
