// The multi-rate Kalman filter (runtime/estimator.hpp) against a long-double reference written
// for the tests: a textbook filter that is given, at every sample k, all readings that have
// arrived by k, each at the sample it was taken, with one batch update per sample
// (K = P Hᵀ (H P Hᵀ + R)⁻¹). Sequential scalar updates with rewind and replay must give the same
// estimate and covariance to rounding; readings that break the contract must change nothing.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "holdfast/runtime/estimator.hpp"

namespace holdfast::runtime {
namespace {

constexpr int kNx = 12, kNu = 3, kNw = 2, kMaxDelay = 5;
using Long = long double;
using LMatrix = Eigen::Matrix<Long, Eigen::Dynamic, Eigen::Dynamic>;
using LVector = Eigen::Matrix<Long, Eigen::Dynamic, 1>;

struct TestSystem {
  LMatrix a, b, w, q;
  LVector e, p0;
};

/// A 12-state vehicle-like system: positions and attitudes integrate velocities (Ts = 0.2 s),
/// velocities are damped and coupled, three inputs and two disturbances act on the velocities.
TestSystem MakeSystem(unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Long ts = 0.2L;
  TestSystem s;
  s.a = LMatrix::Identity(kNx, kNx);
  for (int i = 0; i < 6; ++i) s.a(i, i + 6) = ts;
  for (int i = 6; i < 12; ++i) {
    for (int j = 6; j < 12; ++j) s.a(i, j) = (i == j ? 0.9L : 0.0L) + 0.02L * u(rng);
  }
  s.b = LMatrix::Zero(kNx, kNu);
  s.w = LMatrix::Zero(kNx, kNw);
  for (int i = 6; i < 12; ++i) {
    for (int j = 0; j < kNu; ++j) s.b(i, j) = 0.01L * u(rng);
    for (int j = 0; j < kNw; ++j) s.w(i, j) = 0.005L * u(rng);
  }
  s.e = LVector::Zero(kNx);
  s.e(8) = 1e-4L;  // an affine term (a trim residual) must be carried too
  LMatrix g = LMatrix::Zero(kNx, kNx);
  for (int i = 0; i < kNx; ++i) {
    for (int j = 0; j < kNx; ++j) g(i, j) = 1e-3L * u(rng);
  }
  s.q = g * g.transpose() + LMatrix::Identity(kNx, kNx) * 1e-6L;
  s.p0 = LVector::Constant(kNx, 0.01L);
  return s;
}

/// The model's arrays (row-major, as the generator emits them) and the model pointing at them.
template <typename Scalar>
struct ModelData {
  using RowMajor = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  RowMajor a, b, w, q;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> e, p0;
  EstimatorModel<Scalar, kNx, kNu, kNw> model;
  ModelData(const TestSystem& s, Scalar gate = Scalar(0))
      : a(s.a.cast<Scalar>()), b(s.b.cast<Scalar>()), w(s.w.cast<Scalar>()), q(s.q.cast<Scalar>()), e(s.e.cast<Scalar>()),
        p0(s.p0.cast<Scalar>()) {
    model = {a.data(), b.data(), w.data(), e.data(), q.data(), p0.data(), gate};
  }
  ModelData(const ModelData&) = delete;
  ModelData& operator=(const ModelData&) = delete;
};

struct TimedReading {
  int taken;     // sample at which it was taken
  int arrives;   // sample at whose update call it is handed over
  int index;
  double value, variance;
};

/// The reference: at `now`, the filter from sample 0 that fuses at each sample j every reading
/// taken at j that has arrived by `now` (one batch update), then predicts.
void Reference(const TestSystem& s, const std::vector<TimedReading>& readings, const std::vector<LVector>& inputs,
               const std::vector<LVector>& previews, int now, LVector& x, LMatrix& p) {
  x = LVector::Zero(kNx);
  p = s.p0.asDiagonal();
  for (int j = 0; j <= now; ++j) {
    std::vector<const TimedReading*> here;
    for (const TimedReading& r : readings) {
      if (r.taken == j && r.arrives <= now) here.push_back(&r);
    }
    if (!here.empty()) {
      const int m = static_cast<int>(here.size());
      LMatrix h = LMatrix::Zero(m, kNx);
      LMatrix r = LMatrix::Zero(m, m);
      LVector y(m);
      for (int i = 0; i < m; ++i) {
        h(i, here[i]->index) = 1.0L;
        r(i, i) = here[i]->variance;
        y(i) = here[i]->value;
      }
      const LMatrix s_inn = h * p * h.transpose() + r;
      const LMatrix k = p * h.transpose() * s_inn.inverse();
      x += k * (y - h * x);
      p = (LMatrix::Identity(kNx, kNx) - k * h) * p;
      p = (0.5L * (p + p.transpose())).eval();
    }
    if (j == now) break;
    x = s.a * x + s.b * inputs[j] + s.w * previews[j] + s.e;
    p = s.a * p * s.a.transpose() + s.q;
  }
}

/// Multi-rate sensors: IMU (φ θ ψ p q r) every sample, depth every 2nd, DVL (u v w) every 3rd
/// with 20 % dropouts, a position fix (x, y) every 5th sample arriving 3 samples late, and one
/// fix out of order (a 5-sample-old reading after a 3-sample-old one).
std::vector<TimedReading> MakeReadings(const TestSystem& s, int samples, std::vector<LVector>& inputs,
                                       std::vector<LVector>& previews, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  LVector truth = LVector::Zero(kNx);
  truth(0) = 0.05L;
  truth(4) = 0.02L;
  const Eigen::LLT<LMatrix> q_factor(s.q);
  std::vector<TimedReading> out;
  auto add = [&](int taken, int arrives, int index, double sigma) {
    out.push_back({taken, arrives, index, static_cast<double>(truth(index)) + sigma * normal(rng), sigma * sigma});
  };
  for (int k = 0; k < samples; ++k) {
    for (int i : {3, 4, 5}) add(k, k, i, 0.0087);
    for (int i : {9, 10, 11}) add(k, k, i, 0.002);
    if (k % 2 == 0) add(k, k, 2, 0.01);
    if (k % 3 == 0 && uniform(rng) > 0.2) {
      for (int i : {6, 7, 8}) add(k, k, i, 0.02);
    }
    if (k % 5 == 1) {
      add(k, k + 3, 0, 0.05);
      add(k, k + 3, 1, 0.05);
    }
    if (k == 20) add(k, k + 5, 0, 0.05);  // arrives after the fix taken at 21 (at 24): out of order
    LVector u(kNu), w(kNw), noise(kNx);
    for (int i = 0; i < kNu; ++i) u(i) = 2.0 * normal(rng);
    for (int i = 0; i < kNw; ++i) w(i) = 5.0 * std::sin(0.1 * k + i);
    for (int i = 0; i < kNx; ++i) noise(i) = normal(rng);
    inputs.push_back(u);
    previews.push_back(w);
    truth = s.a * truth + s.b * u + s.w * w + s.e + LMatrix(q_factor.matrixL()) * noise;
  }
  return out;
}

template <typename Scalar>
void CheckAgainstReference(double tolerance) {
  const TestSystem s = MakeSystem(11);
  constexpr int kSamples = 60;
  std::vector<LVector> inputs, previews;
  const std::vector<TimedReading> readings = MakeReadings(s, kSamples, inputs, previews, 12);
  const ModelData<Scalar> data(s);
  const auto& model = data.model;
  EstimatorWorkspace<Scalar, kNx, kNu, kNw, kMaxDelay> ws;
  EstimatorReset(model, Eigen::Matrix<Scalar, kNx, 1>::Zero(), ws);
  int replayed = 0, fused = 0;
  double worst_x = 0.0, worst_p = 0.0;
  for (int k = 0; k < kSamples; ++k) {
    std::vector<Reading<Scalar>> batch;
    for (const TimedReading& r : readings) {
      if (r.arrives == k) batch.push_back({r.index, Scalar(r.value), Scalar(r.variance), r.arrives - r.taken});
    }
    const EstimatorInfo info = EstimatorUpdate(model, batch.data(), static_cast<int>(batch.size()), ws);
    CHECK(info.status == SolveStatus::kConverged);
    CHECK(info.fused == static_cast<int>(batch.size()));
    replayed += info.replayed_samples;
    fused += info.fused;
    LVector x;
    LMatrix p;
    Reference(s, readings, inputs, previews, k, x, p);
    for (int i = 0; i < kNx; ++i) {
      worst_x = std::max(worst_x, static_cast<double>(std::abs(Long(ws.estimate(i)) - x(i)) / std::sqrt(p(i, i))));
      for (int j = 0; j < kNx; ++j) {
        worst_p = std::max(worst_p, static_cast<double>(std::abs(Long(ws.covariance(i, j)) - p(i, j)) / std::sqrt(p(i, i) * p(j, j))));
      }
    }
    const Eigen::Matrix<Scalar, kNu, 1> u = inputs[static_cast<size_t>(k)].cast<Scalar>();
    const Eigen::Matrix<Scalar, kNw, 1> w = previews[static_cast<size_t>(k)].cast<Scalar>();
    CHECK(EstimatorPredict(model, u, w, ws).status == SolveStatus::kConverged);
  }
  MESSAGE("worst estimate error ", worst_x, " sigma, worst covariance error ", worst_p, " (relative to sqrt(P_ii P_jj))");
  CHECK(worst_x <= tolerance);
  CHECK(worst_p <= tolerance);
  int arrived = 0, late = 0;
  for (const TimedReading& r : readings) {
    arrived += r.arrives < kSamples;
    late += r.arrives < kSamples && r.arrives > r.taken;
  }
  CHECK(fused == arrived);  // every reading handed over was fused
  CHECK(late >= 20);        // and the late ones were fused at their time (the comparison above)
  CHECK(replayed >= late / 2 * 3);
}

TEST_CASE("Estimator: sequential updates with rewind and replay equal the on-time batch Kalman filter (double, float)") {
  // Errors in units of the reference's own standard deviation: double 1e-9 is many orders above
  // its rounding (about 1e-13 after 60 samples) and far below any estimation effect; float keeps
  // 24 bits through 12x12 products and 5-sample replays: 1e-3 σ.
  CheckAgainstReference<double>(1e-9);
  CheckAgainstReference<float>(1e-3);
}

TEST_CASE("Estimator: readings that break the contract are counted and change nothing") {
  const TestSystem s = MakeSystem(3);
  const ModelData<double> data(s);
  const auto& model = data.model;
  using Ws = EstimatorWorkspace<double, kNx, kNu, kNw, kMaxDelay, 4>;
  Ws clean, dirty;
  EstimatorReset(model, Eigen::Matrix<double, kNx, 1>::Zero(), clean);
  EstimatorReset(model, Eigen::Matrix<double, kNx, 1>::Zero(), dirty);
  const Eigen::Vector3d u(1.0, -2.0, 0.5);
  const Eigen::Vector2d w(3.0, 0.0);
  for (int k = 0; k < 3; ++k) {  // three samples of history
    CHECK(EstimatorPredict(model, u, w, clean).status == SolveStatus::kConverged);
    CHECK(EstimatorPredict(model, u, w, dirty).status == SolveStatus::kConverged);
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Reading<double> good{4, 0.01, 1e-4, 1};
  const std::vector<Reading<double>> bad = {
      {12, 0.0, 1e-4, 0},  {-1, 0.0, 1e-4, 0},   {0, nan, 1e-4, 0},  {0, 2e6, 1e-4, 0},
      {0, 0.0, 0.0, 0},    {0, 0.0, -1.0, 0},    {0, 0.0, nan, 0},   {0, 0.0, 1e-4, -1},
      {0, 0.0, 1e-4, 4},  // older than the three samples seen since the reset
      {0, 0.0, 1e-4, 6},  // older than MaxDelay
  };
  std::vector<Reading<double>> mixed = bad;
  mixed.push_back(good);
  EstimatorInfo info = EstimatorUpdate(model, mixed.data(), static_cast<int>(mixed.size()), dirty);
  CHECK(info.status == SolveStatus::kInvalidInput);
  CHECK(info.fused == 1);
  CHECK(info.rejected_invalid == 7);
  CHECK(info.rejected_late == 3);
  CHECK(EstimatorUpdate(model, &good, 1, clean).status == SolveStatus::kConverged);
  CHECK(dirty.estimate == clean.estimate);
  CHECK(dirty.covariance == clean.covariance);
  // A sample holds at most MaxReadingsPerSample (4) readings: the fifth is refused.
  const std::vector<Reading<double>> five(5, Reading<double>{2, 0.0, 1e-4, 0});
  info = EstimatorUpdate(model, five.data(), 5, dirty);
  CHECK(info.fused == 4);
  CHECK(info.rejected_late == 1);
  // A null pointer is no readings.
  CHECK(EstimatorUpdate(model, nullptr, 3, dirty).fused == 0);
  // A non-finite input is taken as zero.
  Ws zero_input = dirty, nan_input = dirty;
  CHECK(EstimatorPredict(model, Eigen::Vector3d(0.0, 0.0, 0.0), w, zero_input).status == SolveStatus::kConverged);
  CHECK(EstimatorPredict(model, Eigen::Vector3d(nan, 0.0, 1e300), w, nan_input).status == SolveStatus::kInvalidInput);
  CHECK(nan_input.estimate == zero_input.estimate);
  CHECK(nan_input.covariance.allFinite());
  // A model with a missing array is refused by every call, which then changes nothing.
  auto incomplete = model;
  incomplete.process_noise = nullptr;
  Ws untouched = dirty;
  CHECK(EstimatorUpdate(incomplete, &good, 1, untouched).status == SolveStatus::kInvalidInput);
  CHECK(EstimatorPredict(incomplete, u, w, untouched).status == SolveStatus::kInvalidInput);
  CHECK(untouched.estimate == dirty.estimate);
  CHECK(untouched.head == dirty.head);
}

TEST_CASE("Estimator: a reading far more precise than the prior keeps the variance positive (float)") {
  // P_ii = 1, r = 1e-10: in float 1 + 1e-10 rounds to 1 and P_ii − P_ii²/s to 0, which would read
  // as a corrupt covariance and restart the filter; the exact form P_ii r / s keeps it at 1e-10.
  const TestSystem s = MakeSystem(9);
  TestSystem unit = s;
  unit.p0 = LVector::Constant(kNx, 1.0L);
  const ModelData<float> data(unit);
  EstimatorWorkspace<float, kNx, kNu, kNw, kMaxDelay> ws;
  EstimatorReset(data.model, Eigen::Matrix<float, kNx, 1>::Zero(), ws);
  const Reading<float> precise{6, 0.25f, 1e-10f, 0};
  const EstimatorInfo info = EstimatorUpdate(data.model, &precise, 1, ws);
  CHECK(info.status == SolveStatus::kConverged);
  CHECK(!info.restarted);
  CHECK(ws.estimate(6) == doctest::Approx(0.25f));
  CHECK(ws.covariance(6, 6) > 0.0f);
  CHECK(ws.covariance(6, 6) == doctest::Approx(1e-10f).epsilon(1e-3));
  for (int i = 0; i < kNx; ++i) CHECK(ws.covariance(i, i) > 0.0f);
}

TEST_CASE("Estimator: the innovation gate drops an outlier and keeps a reading within it") {
  const TestSystem s = MakeSystem(5);
  const ModelData<double> data(s, 5.0);
  const auto& model = data.model;
  EstimatorWorkspace<double, kNx, kNu, kNw, kMaxDelay> ws;
  EstimatorReset(model, Eigen::Matrix<double, kNx, 1>::Zero(), ws);
  // P(2,2) = 0.01 (σ 0.1 m) and r = 1e-4: s = 0.0101, 5σ gate = 0.502 m.
  const Reading<double> outlier{2, 0.6, 1e-4, 0}, inlier{2, 0.4, 1e-4, 0};
  EstimatorInfo info = EstimatorUpdate(model, &outlier, 1, ws);
  CHECK(info.rejected_gate == 1);
  CHECK(info.fused == 0);
  CHECK(ws.estimate(2) == 0.0);
  info = EstimatorUpdate(model, &inlier, 1, ws);
  CHECK(info.rejected_gate == 0);
  CHECK(info.fused == 1);
  CHECK(ws.estimate(2) == doctest::Approx(0.4 * 0.01 / 0.0101));
}

}  // namespace
}  // namespace holdfast::runtime
