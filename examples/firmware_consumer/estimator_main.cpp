// The control task of a station-keeping firmware with navigation in the loop, reduced to what
// uses holdfast: the sensor drivers leave their readings in a queue, and once per 0.2 s sample
// the task hands whatever arrived to StepWithReadings() (koch2017_estimator: the thesis MPC on
// the estimate of a multi-rate Kalman filter), which fuses them at the sample each was taken,
// steps and predicts the filter to the next sample with the thrust it returns.
//
// A reading is one state entry relative to the operating point (problem().operating_state),
// with its noise variance and its age in controller samples (how long ago it was taken, e.g. from
// the sensor's timestamp); the filter fuses readings up to kEstimatorMaxDelay samples old. Here
// the vehicle starts 0.3 m north of its station and nose up, the IMU reads attitude and rates
// every sample, the depth sensor every other, the DVL every other with one dropout, and an
// acoustic fix of x, y arrives two samples late once a second (the values follow a made-up decay
// towards the station, not a plant: this shows the calls, docs/reliability.md §3 the closed loop).
// Exit status 0 when every sample converged within the thrust bounds with every reading fused.
//
// The filter alone, for a controller of one's own, is runtime::EstimatorUpdate() and
// EstimatorPredict() on estimator_model(): see the end of main().
#include <cmath>
#include <cstdio>

#include "koch2017_estimator/koch2017_estimator.hpp"

namespace ctl = holdfast::generated::koch2017_estimator;

namespace {
ctl::Workspace workspace;                 // the controller's memory: caller-owned, static, no heap
ctl::EstimatorWorkspace estimator;        // the filter's: its history of kEstimatorMaxDelay + 1 samples
ctl::EstimatorWorkspace other_estimator;  // the filter alone, for another controller (end of main)

constexpr int kX = 6, kY = 7, kZ = 8, kTheta = 10;  // indices in kStateNames
constexpr double kPi = 3.14159265358979323846;

/// What a sensor driver knows: the state it measures, the value, its σ and when it was taken.
struct Measured {
  int state;
  double value, sigma;
  int taken_sample;
};

/// The readings of sample k: a synthetic truth that decays towards the station, read without noise.
int SensorReadings(int k, ctl::Reading* out) {
  const auto truth = [](int state, int sample) {
    const double decay = std::exp(-0.3 * sample);
    return state == kX ? 0.3 * decay : state == kTheta ? 0.05 * decay : 0.0;
  };
  Measured measured[ctl::kNumStates + 4];
  int n = 0;
  for (int i = 9; i < 12; ++i) measured[n++] = {i, truth(i, k), 0.5 * kPi / 180.0, k};  // IMU attitude
  for (int i = 3; i < 6; ++i) measured[n++] = {i, truth(i, k), 0.002, k};               // IMU rates
  if (k % 2 == 0) measured[n++] = {kZ, truth(kZ, k), 0.02, k};                          // depth
  if (k % 2 == 0 && k != 4) {                                                           // DVL, a dropout at k = 4
    for (int i = 0; i < 3; ++i) measured[n++] = {i, truth(i, k), 0.02, k};
  }
  if (k >= 2 && (k - 2) % 5 == 0) {  // an acoustic fix taken two samples ago
    measured[n++] = {kX, truth(kX, k - 2), 0.02, k - 2};
    measured[n++] = {kY, truth(kY, k - 2), 0.02, k - 2};
  }
  const ctl::Problem& problem = ctl::problem();
  for (int m = 0; m < n; ++m) {
    const Measured& s = measured[m];
    out[m] = {s.state, s.value - problem.operating_state[s.state], s.sigma * s.sigma, k - s.taken_sample};
  }
  return n;
}
}  // namespace

int main() {
  const ctl::Problem& problem = ctl::problem();
  const ctl::StateVector reference = Eigen::Map<const ctl::StateVector>(problem.operating_state);
  const ctl::PreviewMatrix preview = ctl::PreviewMatrix::Zero();
  ctl::Reset(workspace);
  holdfast::runtime::EstimatorReset(ctl::estimator_model(), ctl::EstimatorWorkspace::Vector::Zero(), estimator);
  int bad = 0;
  for (int k = 0; k < 12; ++k) {
    ctl::Reading readings[ctl::kNumStates + 4];
    const int count = SensorReadings(k, readings);
    ctl::InputVector thrust;
    holdfast::runtime::EstimatorInfo filter;
    const auto info = ctl::StepWithReadings(readings, count, reference, preview, estimator, workspace, thrust, &filter);
    std::printf("sample %2d: %2d readings fused, %d samples replayed, %s, thrust F5 %7.2f N, x-hat at the next sample %.3f m\n", k,
                filter.fused, filter.replayed_samples, holdfast::runtime::ToString(info.status), thrust(4), estimator.estimate(kX));
    for (int i = 0; i < ctl::kNumInputs; ++i) bad += !(thrust(i) >= problem.input_lower[i] && thrust(i) <= problem.input_upper[i]);
    bad += info.status != holdfast::runtime::SolveStatus::kConverged || filter.fused != count;
  }

  // The filter alone: fuse, let one's own controller act on x_p + estimate, then predict with
  // the thrust applied (minus the trim) and the disturbance applied (here none).
  holdfast::runtime::EstimatorReset(ctl::estimator_model(), ctl::EstimatorWorkspace::Vector::Zero(), other_estimator);
  for (int k = 0; k < 12; ++k) {
    ctl::Reading readings[ctl::kNumStates + 4];
    const int count = SensorReadings(k, readings);
    const auto update = holdfast::runtime::EstimatorUpdate(ctl::estimator_model(), readings, count, other_estimator);
    // ... one's own controller computes its thrust from x_p + other_estimator.estimate here ...
    const ctl::InputVector thrust_minus_trim = ctl::InputVector::Zero();  // (it applied the trim)
    const Eigen::Matrix<double, ctl::kNumPreviewed, 1> disturbance = Eigen::Matrix<double, ctl::kNumPreviewed, 1>::Zero();
    const auto predict = holdfast::runtime::EstimatorPredict(ctl::estimator_model(), thrust_minus_trim, disturbance, other_estimator);
    bad += update.status != holdfast::runtime::SolveStatus::kConverged || predict.status != holdfast::runtime::SolveStatus::kConverged;
  }
  std::printf("the filter alone: x-hat %.3f m after 12 samples\n", other_estimator.estimate(kX));
  return bad == 0 ? 0 : 1;
}
