// Generated estimators (spec [estimator], tests/generated/estimator/*.toml, generated at build
// time): the filter is consistent with its own model. The truth follows the emitted model with
// process noise drawn from the emitted Q; multi-rate sensors read it (attitude and rates every
// sample, depth every 2nd, velocities every 2nd with 20 % dropouts, a position fix every 5th
// sample arriving 3 samples late); the controller closes the loop through StepWithReadings() on
// x_p + x̂ (and d̂, offset-free). Then every estimated state's normalised squared error e²/P must
// average to 1 (a filter whose Q, A, B or latency handling were wrong would be over- or
// under-confident), and the loop must hold station.
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "estimator_controllers.hpp"

namespace {

template <typename D>
void CheckConsistency() {
  using Scalar = typename D::Scalar;
  // The estimator's states: the controller's, and its offset-free disturbance states if any.
  constexpr int nx = D::kEstimatorStates, ns = D::kNumStates, nu = D::kNumInputs, np = D::kNumPreviewed;
  using Row = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const auto& m = D::estimator_model();
  auto load = [](const Scalar* data, int rows, int cols) {
    return Eigen::Map<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(data, rows, cols).template cast<double>().eval();
  };
  const Row a = load(m.a, nx, nx), b = load(m.b, nx, nu), q = load(m.process_noise, nx, nx);
  const Row w = np > 0 ? load(m.w, nx, np) : Row::Zero(nx, 0);
  const Eigen::VectorXd e = load(m.e, nx, 1);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(q);
  const Eigen::MatrixXd q_root = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();

  std::mt19937_64 rng(2026);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  auto index = [](const char* name) {
    for (int i = 0; i < D::kNumVehicleStates; ++i) {
      if (std::string(D::kStateNames[i]) == name) return i;
    }
    FAIL("no state ", name);
    return -1;
  };
  const int ix = index("x"), iy = index("y"), iz = index("z");

  typename D::EstimatorWorkspace ws;
  holdfast::runtime::EstimatorReset(m, D::EstimatorWorkspace::Vector::Zero(), ws);
  typename D::Workspace controller;
  D::Reset(controller);
  const auto& p = D::problem();
  const Eigen::Map<const Eigen::Matrix<Scalar, ns, 1>> x_p(p.operating_state);
  const Eigen::Map<const Eigen::Matrix<Scalar, nu, 1>> trim(p.trim_input);

  Eigen::VectorXd truth = Eigen::VectorXd::Zero(nx);
  truth(ix) = 0.1;  // start 10 cm off station, the estimate at 0
  struct Pending {
    int taken, arrives;
    holdfast::runtime::Reading<Scalar> reading;
  };
  std::vector<Pending> pending;
  constexpr int kSamples = 20000, kBurnIn = 100;
  std::vector<double> nees(nx, 0.0);
  double position_sq = 0.0, error_x_sq = 0.0;
  int fused = 0;
  for (int k = 0; k < kSamples; ++k) {
    // Readings taken now, each with its noise; the fix arrives 3 samples late.
    auto read = [&](int i, double sigma, int delay) {
      pending.push_back({k, k + delay, {i, Scalar(truth(i) + sigma * normal(rng)), Scalar(sigma * sigma), 0}});
    };
    for (int i = 0; i < D::kNumVehicleStates; ++i) {
      const std::string unit = D::kStateUnits[i];
      if (unit == "rad") read(i, 0.0087, 0);
      if (unit == "rad/s") read(i, 0.002, 0);
      if (unit == "m/s" && k % 2 == 0 && uniform(rng) > 0.2) read(i, 0.02, 0);
    }
    if (k % 2 == 0) read(iz, 0.01, 0);
    if (k % 5 == 0) {
      read(ix, 0.05, 3);
      read(iy, 0.05, 3);
    }
    // Hand over what arrives at this sample, each reading with its age.
    std::vector<holdfast::runtime::Reading<Scalar>> arriving;
    std::vector<Pending> later;
    for (Pending& r : pending) {
      if (r.arrives == k) {
        r.reading.age = k - r.taken;
        arriving.push_back(r.reading);
      } else {
        later.push_back(r);
      }
    }
    pending = later;
    const holdfast::runtime::EstimatorInfo info = holdfast::runtime::EstimatorUpdate(m, arriving.data(), static_cast<int>(arriving.size()), ws);
    REQUIRE(info.status == holdfast::runtime::SolveStatus::kConverged);
    fused += info.fused;
    if (k >= kBurnIn) {
      for (int i = 0; i < nx; ++i) {
        const double err = double(ws.estimate(i)) - truth(i);
        nees[static_cast<size_t>(i)] += err * err / double(ws.covariance(i, i));
      }
      error_x_sq += std::pow(double(ws.estimate(ix)) - truth(ix), 2);
      position_sq += truth(ix) * truth(ix);
    }
    // The controller through the combined step (the readings are fused already: none passed),
    // which steps on x_p + x̂ (and d̂) and predicts the filter with the thrust it returns and the
    // preview's first column; the truth advances with the same input and disturbance.
    Eigen::Matrix<Scalar, np, 1> wk;
    for (int c = 0; c < np; ++c) wk(c) = Scalar(3.0 * std::sin(0.05 * k + c));
    typename D::PreviewMatrix preview;
    for (int j = 0; j < D::kHorizon; ++j) preview.col(j) = wk;
    typename D::InputVector thrust;
    holdfast::runtime::EstimatorInfo predicted;
    const auto step = D::StepWithReadings(nullptr, 0, x_p, preview, ws, controller, thrust, &predicted);
    REQUIRE(step.status != holdfast::runtime::SolveStatus::kInvalidInput);
    REQUIRE(predicted.status == holdfast::runtime::SolveStatus::kConverged);
    const Eigen::Matrix<Scalar, nu, 1> du = thrust - trim;
    Eigen::VectorXd noise(nx);
    for (int i = 0; i < nx; ++i) noise(i) = normal(rng);
    truth = a * truth + b * du.template cast<double>() + w * wk.template cast<double>() + e + q_root * noise;
  }
  const double samples = kSamples - kBurnIn;
  std::string report;
  const auto name = [](int i) { return i < ns ? std::string(D::kStateNames[i]) : "d" + std::to_string(i - ns); };
  for (int i = 0; i < nx; ++i) report += " " + name(i) + " " + std::to_string(nees[static_cast<size_t>(i)] / samples);
  MESSAGE(std::string(D::kName), ": mean e^2/P per state:", report, "; x error std ", std::sqrt(error_x_sq / samples), " m, rms x after ",
          kBurnIn, " samples ", std::sqrt(position_sq / samples), " m; ", fused, " readings fused");
  double pooled = 0.0;
  for (int i = 0; i < nx; ++i) {
    // The mean of e²/P (a χ²(1) variable for a consistent filter) over 19 900 strongly
    // correlated samples: per state within [0.75, 1.35] (seeds 7, 99, 2026, 12345 gave 0.78–1.26
    // at this length); pooled over the estimated states within [0.90, 1.10] (0.93–1.04 on those
    // seeds; 0.983, 0.995, 0.999 for the three controllers at seed 2026). A filter
    // whose Q were half or twice the truth's, or which fused the late fix at its arrival, leaves these.
    CAPTURE(name(i));
    CHECK(nees[static_cast<size_t>(i)] / samples > 0.75);
    CHECK(nees[static_cast<size_t>(i)] / samples < 1.35);
    pooled += nees[static_cast<size_t>(i)] / samples / nx;
  }
  MESSAGE(std::string(D::kName), ": pooled mean e^2/P ", pooled);
  CHECK(pooled > 0.90);
  CHECK(pooled < 1.10);
  CHECK(std::sqrt(error_x_sq / samples) < 0.05);  // better than the 5 cm fix alone
  CHECK(std::sqrt(position_sq / samples) < 0.05);  // the loop on the estimate holds station
}

}  // namespace

TEST_CASE("Generated estimators are consistent with their own model in closed loop (NEES), double and float") {
#define HOLDFAST_CHECK_ESTIMATOR(D) CheckConsistency<D>();
  HOLDFAST_ESTIMATOR_CONTROLLERS(HOLDFAST_CHECK_ESTIMATOR)
#undef HOLDFAST_CHECK_ESTIMATOR
}
