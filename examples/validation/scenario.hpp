#pragma once
/// @file
/// The closed-loop experiments of the thesis, section 4.2: station keeping at η_ref = 0 for
/// 40 s from the trim equilibrium while a disturbance ramps 0 → 20 between t = 5 s and 10 s and
/// then stays, on pitch (w5, N m) or on surge (w1, N); and beyond the thesis, the BlueROV2 Heavy
/// holding station while its Reach Alpha 5 works (arm_scenario.hpp, docs/vehicles.md §6).

#include <memory>
#include <string>

#include <Eigen/Core>

#include "holdfast/models/reach_alpha5.hpp"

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
  /// The arm scenario: the vehicle is the BlueROV2 Heavy and w(t) is this task's wrench.
  std::shared_ptr<const models::ArmTask> arm;

  /// w(t): the arm's wrench, or the ramp on `channel` (zero on the others).
  Vector6 Disturbance(double t) const {
    if (arm) return arm->WrenchAt(t);
    Vector6 w = Vector6::Zero();
    if (t <= ramp_start) return w;
    const double level = t >= ramp_end ? 1.0 : (t - ramp_start) / (ramp_end - ramp_start);
    w(channel) = ramp_height * level;
    return w;
  }
};

inline Scenario RampScenario(const char* name, int channel) {
  Scenario s;
  s.name = name;
  s.channel = channel;
  return s;
}
inline Scenario PitchScenario() { return RampScenario("pitch", 4); }
inline Scenario SurgeScenario() { return RampScenario("surge", 0); }

}  // namespace holdfast::validation
