// Simulator: RK4 against closed forms, zero-order hold and exact end time of Advance, and the
// times at which the disturbance is sampled.

#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <doctest/doctest.h>

#include "holdfast/models/simulator.hpp"

namespace {

using holdfast::models::Simulator;

// ẋ = λ x + F + w, one state: the scalar linear test equation of numerical analysis.
struct LinearTestModel {
  static constexpr int kNumStates = 1, kNumInputs = 1, kNumDisturbances = 1;
  template <typename Scalar> using State = Eigen::Matrix<Scalar, 1, 1>;
  template <typename Scalar> using Input = Eigen::Matrix<Scalar, 1, 1>;
  template <typename Scalar> using Disturbance = Eigen::Matrix<Scalar, 1, 1>;
  double lambda = -1.0;
  template <typename Scalar>
  State<Scalar> Derivative(const State<Scalar>& x, const Input<Scalar>& input, const Disturbance<Scalar>& w) const {
    return State<Scalar>(lambda * x(0) + input(0) + w(0));
  }
};

// ẍ = −x + F + w as [position, velocity]: the harmonic oscillator, x(t) = cos t from (1, 0).
struct OscillatorModel {
  static constexpr int kNumStates = 2, kNumInputs = 1, kNumDisturbances = 1;
  template <typename Scalar> using State = Eigen::Matrix<Scalar, 2, 1>;
  template <typename Scalar> using Input = Eigen::Matrix<Scalar, 1, 1>;
  template <typename Scalar> using Disturbance = Eigen::Matrix<Scalar, 1, 1>;
  template <typename Scalar>
  State<Scalar> Derivative(const State<Scalar>& x, const Input<Scalar>& input, const Disturbance<Scalar>& w) const {
    return State<Scalar>(x(1), -x(0) + input(0) + w(0));
  }
};

using Scalar1 = Eigen::Matrix<double, 1, 1>;
const auto kNoDisturbance = [](double) { return Scalar1::Zero().eval(); };

}  // namespace

TEST_CASE("models/simulator: one RK4 step of x' = lambda x is the degree-4 Taylor polynomial of exp(lambda h)") {
  // The closed form of classical RK4 on a linear system: x1 = (1 + z + z²/2 + z³/6 + z⁴/24) x0.
  for (const double lambda : {-1.0, -20.0, 3.0}) {
    for (const double h : {1e-3, 0.05, 0.1}) {
      LinearTestModel model;
      model.lambda = lambda;
      const Simulator<LinearTestModel> simulator(model, h);
      const double z = lambda * h;
      const double expected = 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0;
      const Scalar1 x1 = simulator.Step(Scalar1(1.0), Scalar1::Zero(), kNoDisturbance, 0.0, h);
      // A handful of roundings of numbers ≤ 4 in magnitude.
      CHECK(x1(0) == doctest::Approx(expected).epsilon(1e-14));
    }
  }
}

TEST_CASE("models/simulator: the RK4 global error on the harmonic oscillator falls as h^4") {
  // Integrate to t = 2 with h, h/2, h/4 and compare with (cos t, −sin t). The error is
  // C h⁴ + O(h⁵), so log2 of successive ratios is 4 + O(h): within 0.1 of 4 at h ≤ 0.2.
  const OscillatorModel model;
  const Eigen::Vector2d initial(1.0, 0.0);
  const Eigen::Vector2d exact(std::cos(2.0), -std::sin(2.0));
  std::vector<double> errors;
  for (const double h : {0.2, 0.1, 0.05}) {
    const Simulator<OscillatorModel> simulator(model, h);
    Eigen::Vector2d x = initial;
    simulator.Advance(x, Scalar1::Zero(), kNoDisturbance, 0.0, 2.0);
    errors.push_back((x - exact).norm());
  }
  for (std::size_t k = 1; k < errors.size(); ++k) {
    CAPTURE(k);
    CHECK(std::log2(errors[k - 1] / errors[k]) == doctest::Approx(4.0).epsilon(0.025));
  }
  // And the 1 ms default step is accurate far beyond what A.2 needs.
  const Simulator<OscillatorModel> fine(model);
  Eigen::Vector2d x = initial;
  fine.Advance(x, Scalar1::Zero(), kNoDisturbance, 0.0, 2.0);
  CHECK((x - exact).norm() < 1e-12);
}

TEST_CASE("models/simulator: Advance holds the input and ends at exactly t + duration") {
  // ẋ = F with F = 3 held: x(t0 + d) = x(t0) + 3 d, whatever the last step's length.
  LinearTestModel integrator;
  integrator.lambda = 0.0;
  const Simulator<LinearTestModel> simulator(integrator, 1e-3);
  for (const double duration : {0.0123, 0.0127, 0.5, 1e-4}) {
    CAPTURE(duration);
    Scalar1 x(2.0);
    const double t0 = 0.25;
    const double t_end = simulator.Advance(x, Scalar1(3.0), kNoDisturbance, t0, duration);
    CHECK(t_end == t0 + duration);  // bitwise: the last step ends on t0 + duration
    // Up to 500 steps, each adding h·F with about one rounding: 500 ulp ≈ 1e-13 relative.
    CHECK(x(0) == doctest::Approx(2.0 + 3.0 * duration).epsilon(1e-12));
  }
  // Advance is the same as the steps it takes, with the input unchanged between them.
  const OscillatorModel oscillator;
  const Simulator<OscillatorModel> oscillator_simulator(oscillator, 1e-2);
  Eigen::Vector2d advanced(1.0, 0.0), stepped(1.0, 0.0);
  const Scalar1 thrust(0.7);
  oscillator_simulator.Advance(advanced, thrust, kNoDisturbance, 0.0, 0.05);
  double t = 0.0;
  for (int k = 0; k < 5; ++k, t += 1e-2) stepped = oscillator_simulator.Step(stepped, thrust, kNoDisturbance, t, 1e-2);
  CHECK((advanced - stepped).cwiseAbs().maxCoeff() < 1e-15);
}

TEST_CASE("models/simulator: the disturbance is evaluated at the RK4 stage times t, t + h/2 and t + h") {
  LinearTestModel integrator;
  integrator.lambda = 0.0;
  const Simulator<LinearTestModel> simulator(integrator, 1e-2);
  std::vector<double> times;
  const auto recording = [&times](double t) {
    times.push_back(t);
    return Scalar1::Zero().eval();
  };
  simulator.Step(Scalar1(0.0), Scalar1::Zero(), recording, 0.3, 0.01);
  REQUIRE(times.size() == 3);
  CHECK(times[0] == 0.3);
  CHECK(times[1] == 0.3 + 0.5 * 0.01);
  CHECK(times[2] == 0.3 + 0.01);

  // ẋ = w(t) = t³: RK4 with stage times t, t + h/2, t + h is Simpson's rule, exact for cubics, so
  // x(1) = 1/4 to rounding. Sampling w at other times would
  // leave an error of order h or h² (≥ 1e-5 here).
  const auto cubic = [](double t) { return Scalar1(t * t * t); };
  Scalar1 x(0.0);
  simulator.Advance(x, Scalar1::Zero(), cubic, 0.0, 1.0);
  CHECK(x(0) == doctest::Approx(0.25).epsilon(1e-13));
}
