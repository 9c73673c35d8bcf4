#pragma once
/// @file
/// The closed-loop experiments of the thesis, section 4.2: station keeping at η_ref = 0 for
/// 40 s from the trim equilibrium while a disturbance ramps 0 → 20 between t = 5 s and 10 s and
/// then stays, on pitch (w5, N m) or on surge (w1, N).

#include <string>

#include <Eigen/Core>

namespace holdfast::validation {

using Vector6 = Eigen::Matrix<double, 6, 1>;

struct Scenario {
  std::string name;            ///< "pitch" or "surge"
  int channel = 4;             ///< disturbance channel (0-based: w1 = 0, w5 = 4)
  double ramp_start = 5.0;     ///< [s]
  double ramp_end = 10.0;      ///< [s]
  double ramp_height = 20.0;   ///< [N or N m]
  double duration = 40.0;      ///< [s]
  double plant_step = 1e-3;    ///< RK4 step [s]

  /// w(t): the ramp on `channel`, zero on the others.
  Vector6 Disturbance(double t) const {
    Vector6 w = Vector6::Zero();
    if (t <= ramp_start) return w;
    const double level = t >= ramp_end ? 1.0 : (t - ramp_start) / (ramp_end - ramp_start);
    w(channel) = ramp_height * level;
    return w;
  }
};

inline Scenario PitchScenario() { return Scenario{"pitch", 4}; }
inline Scenario SurgeScenario() { return Scenario{"surge", 0}; }

}  // namespace holdfast::validation
