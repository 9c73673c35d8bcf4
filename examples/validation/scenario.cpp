// Evaluating a scenario's disturbance wrench (scenario.hpp).
#include "scenario.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace holdfast::validation {
namespace {

constexpr double kTwoPi = 2.0 * 3.14159265358979323846;
constexpr double kDefaultGravity = 9.82;  // m/s², as models::ArmHydrodynamics

/// Linear interpolation of a series, held outside its time range.
Vector6 Interpolate(const std::vector<double>& times, const std::vector<Vector6>& values, double t) {
  if (t <= times.front()) return values.front();
  if (t >= times.back()) return values.back();
  const auto upper = std::upper_bound(times.begin(), times.end(), t);
  const size_t k = static_cast<size_t>(upper - times.begin());
  const double a = (t - times[k - 1]) / (times[k] - times[k - 1]);
  return values[k - 1] + a * (values[k] - values[k - 1]);
}

}  // namespace

Vector6 DisturbancePiece::At(double t, const Eigen::Vector3d& gravity_body) const {
  switch (kind) {
    case Kind::kConstant: return value * channels;
    case Kind::kStep: return t >= start ? Vector6(value * channels) : Vector6::Zero();
    case Kind::kRamp: {
      // The thesis's ramp (section 4.2): 0 up to `start`, linear to `value` at `end`, then held.
      Vector6 w = Vector6::Zero();
      if (t <= start) return w;
      const double level = t >= end ? 1.0 : (t - start) / (end - start);
      for (int i = 0; i < 6; ++i) {
        if (channels(i) != 0.0) w(i) = value * level;
      }
      return w;
    }
    case Kind::kSine:
      return t < start ? Vector6::Zero() : Vector6(value * std::sin(kTwoPi * (t - start) / period + phase) * channels);
    case Kind::kSeries: return Interpolate(times, values, t).cwiseProduct(channels);
    case Kind::kArm: return arm->WrenchAt(t, gravity_body);
  }
  return Vector6::Zero();
}

Eigen::Vector3d Scenario::LevelGravity() const {
  for (const DisturbancePiece& p : disturbance) {
    if (p.arm) return Eigen::Vector3d(0.0, 0.0, p.arm->hydrodynamics().gravity);
  }
  return Eigen::Vector3d(0.0, 0.0, kDefaultGravity);
}

Eigen::Vector3d Scenario::GravityBody(double roll, double pitch) const {
  const double g = LevelGravity()(2);
  return g * Eigen::Vector3d(-std::sin(pitch), std::cos(pitch) * std::sin(roll), std::cos(pitch) * std::cos(roll));
}

bool Scenario::AttitudeDependent() const {
  return std::any_of(disturbance.begin(), disturbance.end(), [](const DisturbancePiece& p) { return p.arm != nullptr; });
}

Vector6 Scenario::Disturbance(double t, const Eigen::Vector3d& gravity_body) const {
  if (disturbance.size() == 1) return disturbance.front().At(t, gravity_body);  // no 0 + w (keeps −0.0 and the bits)
  Vector6 w = Vector6::Zero();
  for (const DisturbancePiece& p : disturbance) w += p.At(t, gravity_body);
  return w;
}

std::string ResolveScenarioPath(const std::string& argument, const std::string& scenarios_dir) {
  namespace fs = std::filesystem;
  if (argument.find('/') != std::string::npos || (argument.size() > 5 && argument.substr(argument.size() - 5) == ".toml")) {
    return argument;
  }
  return (fs::path(scenarios_dir) / (argument + ".toml")).string();
}

}  // namespace holdfast::validation
