#pragma once
// Recovers the measured state and the preview behind a shared QP instance (tests/data/qp), so
// the generated controller can be stepped on exactly the instances the peer solvers were timed
// on. The files store f, not the state: with the scenario's preview known (README: pitch c = 100 %
// ramp on w5, surge c = 0, stress no disturbance), δx0 is the least-squares solution of
// Fx δx0 = f − Fw W − f0, which is exact because Fx has full column rank.
#include <cstdlib>
#include <string>

#include <Eigen/Core>
#include <Eigen/QR>

namespace holdfast::testing {

/// The thesis disturbance ramp: 0 until 5 s, 4 per second up to 20 at 10 s, then constant.
inline double ThesisRamp(double t) { return t < 5.0 ? 0.0 : (t < 10.0 ? 4.0 * (t - 5.0) : 20.0); }

struct InstanceScenario {
  double time = 0.0;       ///< sampling time of the instance [s]
  int channel = -1;        ///< previewed disturbance channel with a ramp, -1 for none
  double certainty = 0.0;  ///< c
};

inline InstanceScenario ScenarioOf(const std::string& file) {
  const std::string name = file.substr(file.find_last_of('/') + 1);
  InstanceScenario s;
  s.time = std::strtod(name.substr(name.find("_t") + 2).c_str(), nullptr);
  if (name.rfind("pitch_c100", 0) == 0) {
    s.channel = 4;
    s.certainty = 1.0;
  } else if (name.rfind("surge_c0", 0) == 0) {
    s.channel = 0;
    s.certainty = 0.0;
  }
  return s;
}

/// Preview matrix (channels × N) of a scenario: column j = c·w((k + j) Ts).
inline Eigen::MatrixXd ScenarioPreview(const InstanceScenario& s, int channels, int horizon, double sample_time) {
  Eigen::MatrixXd preview = Eigen::MatrixXd::Zero(channels, horizon);
  if (s.channel >= 0) {
    for (int j = 0; j < horizon; ++j) preview(s.channel, j) = s.certainty * ThesisRamp(s.time + j * sample_time);
  }
  return preview;
}

/// δx0 with Fx δx0 = f − Fw vec(preview) − f0 (least squares); `residual` gets the relative misfit.
inline Eigen::VectorXd RecoverStateDeviation(const Eigen::MatrixXd& state_map, const Eigen::MatrixXd& preview_map,
                                             const Eigen::VectorXd& constant_term, const Eigen::VectorXd& f,
                                             const Eigen::MatrixXd& preview, double* residual) {
  const Eigen::VectorXd w = Eigen::Map<const Eigen::VectorXd>(preview.data(), preview.size());
  const Eigen::VectorXd rhs = f - preview_map * w - constant_term;
  const Eigen::VectorXd dx = state_map.colPivHouseholderQr().solve(rhs);
  if (residual) *residual = (state_map * dx - rhs).norm() / std::max(1e-300, f.norm());
  return dx;
}

}  // namespace holdfast::testing
