#pragma once
// The closed-loop runs behind tests/data/qp_sequences (README there): the generated koch2017
// controller on the nonlinear thesis plant (RK4 at 1 ms), each run's recorded stretch of
// consecutive samples. Shared by the recorder (record_qp_sequences.cpp) and the benchmark of the
// step in sequence (bench_sequence.cpp), so both see the same states.
#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "holdfast/models/koch2017.hpp"
#include "holdfast/models/simulator.hpp"
#include "koch2017/koch2017.hpp"

namespace holdfast::bench {

namespace koch = generated::koch2017;
using Koch2017 = models::Koch2017;

struct ClosedLoopSequence {
  std::string name;
  Koch2017::State<double> initial;  ///< state deviation at t = 0
  int channel;                      ///< disturbance channel (w1..w6 = 0..5)
  double amplitude;                 ///< the constant disturbance, or the ramp's end value
  double ramp_end;                  ///< 0: constant from t = 0; else linear 0 → amplitude over [0, ramp_end] s
  double certainty;                 ///< preview = certainty · w
  int first_sample, samples;        ///< the recorded stretch

  Koch2017::Disturbance<double> Disturbance(double t) const {
    Koch2017::Disturbance<double> d = Koch2017::Disturbance<double>::Zero();
    d(channel) = ramp_end > 0.0 ? amplitude * std::min(t / ramp_end, 1.0) : amplitude;
    return d;
  }
};

inline std::vector<ClosedLoopSequence> RecordedSequences() {
  constexpr double kDegree = 3.14159265358979323846 / 180.0;
  using S = Koch2017;
  std::vector<ClosedLoopSequence> all;
  Koch2017::State<double> x = Koch2017::State<double>::Zero();
  // Recovery from a large pose offset against a known constant pitch moment.
  x(S::kNorth) = 2.0, x(S::kDown) = 1.0, x(S::kPitch) = 20 * kDegree, x(S::kYaw) = 30 * kDegree;
  all.push_back({"recovery_pitch", x, 4, 20.0, 0.0, 1.0, 0, 16});
  // Recovery against an unknown constant surge force (no preview).
  x.setZero();
  x(S::kNorth) = -1.2, x(S::kEast) = 0.8, x(S::kDown) = -0.5, x(S::kYaw) = -25 * kDegree;
  all.push_back({"recovery_surge", x, 0, 20.0, 0.0, 0.0, 0, 16});
  // A pitch moment ramped past what the thrusters can hold, with preview: saturated for long.
  x.setZero();
  all.push_back({"ramp_pitch", x, 4, 80.0, 4.0, 1.0, 4, 20});
  return all;
}

/// Runs the loop up to the end of the recorded stretch; for each recorded sample k (0-based within
/// the stretch) calls on_sample(k, t, x, preview, workspace) after the step, before the plant moves.
template <typename OnSample>
void RunClosedLoopSequence(const ClosedLoopSequence& s, OnSample&& on_sample) {
  const models::Simulator<Koch2017> plant(Koch2017{}, 1e-3);
  auto disturbance = [&s](double t) { return s.Disturbance(t); };
  auto workspace = std::make_unique<koch::Workspace>();
  koch::Reset(*workspace);
  Koch2017::State<double> x = s.initial;
  for (int k = 0; k < s.first_sample + s.samples; ++k) {
    const double t = k * koch::kSampleTime;
    koch::PreviewMatrix preview;
    for (int j = 0; j < koch::PreviewMatrix::ColsAtCompileTime; ++j) {
      preview.col(j) = s.certainty * s.Disturbance(t + j * koch::kSampleTime);
    }
    koch::InputVector thrust;
    (void)koch::Step(x, koch::StateVector::Zero(), preview, *workspace, thrust);
    if (k >= s.first_sample) on_sample(k - s.first_sample, t, x, preview, *workspace);
    plant.Advance(x, thrust, disturbance, t, koch::kSampleTime);
  }
}

}  // namespace holdfast::bench
