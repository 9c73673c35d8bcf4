// Generated estimators (spec [estimator], tests/generated/estimator/*.toml, generated at build
// time): the filter is consistent with its own model. The truth follows the emitted model with
// process noise drawn from the emitted Q; multi-rate sensors read it (attitude and rates every
// sample, depth every 2nd, velocities every 2nd with 20 % dropouts, a position fix every 5th
// sample arriving 3 samples late); the controller closes the loop through StepWithReadings() on
// x_p + x̂ (and d̂, offset-free). Then every estimated state's normalised squared error e²/P must
// average to 1 (a filter whose Q, A, B or latency handling were wrong would be over- or
// under-confident), and the loop must hold station.
//
// Steady-state or time-varying covariance (docs/spec.md, "[estimator]"): beside the generated
// filter runs its steady-state counterpart on the same readings, SteadyStateFilter: the gains of
// the periodic steady state of the same schedule without dropouts (period 10 samples, computed
// here from the emitted A, Q and the reading variances), applied as constants, with the same
// replay of late readings on the mean only. It costs Nx per reading and Nx² per sample instead of
// Nx² and 2 Nx³, but cannot follow a dropout (the gains of the readings fused after a missing one
// assume it arrived). Measured: the mean squared error of both; the time-varying one must not be
// worse (it is the optimal linear filter for the readings that did arrive).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>

#include "estimator_controllers.hpp"

namespace {

/// One reading of the test's schedule: which state, its σ, how many samples late it arrives, and
/// whether it may drop out (a dropout is a reading of the schedule that did not arrive).
struct ScheduledReading {
  int state;
  double sigma;
  int delay;
  bool may_drop;
};

/// The steady-state filter (file comment): constant gains per phase of the schedule and per
/// reading, from the periodic Riccati recursion of the schedule without dropouts; late readings
/// replayed on the mean through the stored inputs, as the time-varying filter replays them.
class SteadyStateFilter {
 public:
  using Matrix = Eigen::MatrixXd;
  using Vector = Eigen::VectorXd;

  /// schedule[φ]: the readings of a sample of phase φ = k mod period, in the order they are fused.
  SteadyStateFilter(const Matrix& a, const Matrix& q, const Matrix& p0, std::vector<std::vector<ScheduledReading>> schedule, int max_delay)
      : a_(a), schedule_(std::move(schedule)), max_delay_(max_delay) {
    const int period = static_cast<int>(schedule_.size());
    gains_.assign(static_cast<std::size_t>(period), {});
    Matrix p = p0;
    for (int cycle = 0; cycle < 400; ++cycle) {  // 4000 samples: converged to rounding
      for (int phase = 0; phase < period; ++phase) {
        auto& gains = gains_[static_cast<std::size_t>(phase)];
        gains.clear();
        for (const ScheduledReading& r : schedule_[static_cast<std::size_t>(phase)]) {
          const Vector pi = p.col(r.state);
          const double s = pi(r.state) + r.sigma * r.sigma;
          gains.push_back(pi / s);
          p -= pi * pi.transpose() / s;
        }
        p = a * p * a.transpose() + q;
        p = 0.5 * (p + p.transpose()).eval();
      }
    }
  }

  /// A reading: the sample it was taken at, its position in that phase's schedule, its value.
  struct Entry {
    int slot_sample;
    int position;  // in the schedule of its phase
    double value;
  };

  void Reset(const Vector& x0) {
    history_.clear();
    history_.push_back({0, x0, {}, Vector::Zero(x0.size())});
    estimate_ = x0;
  }

  /// Fuses the readings that arrived (each: the sample it was taken at, its position in that
  /// phase's schedule, its value); the estimate of the current sample is then estimate().
  void Update(const std::vector<Entry>& arrived) {
    int oldest = -1;
    for (const Entry& e : arrived) {
      Slot& slot = SlotOf(e.slot_sample);
      slot.readings.push_back(e);
      oldest = std::max(oldest, history_.back().sample - e.slot_sample);
    }
    if (oldest < 0) return;
    const int first = static_cast<int>(history_.size()) - 1 - oldest;
    Vector x;
    for (int h = first; h < static_cast<int>(history_.size()); ++h) {
      Slot& slot = history_[static_cast<std::size_t>(h)];
      if (h > first) {
        const Slot& previous = history_[static_cast<std::size_t>(h - 1)];
        slot.prior = a_ * x + previous.drive;
      }
      x = slot.prior;
      // In the order of the schedule: a reading that dropped out is skipped, the others keep
      // their no-dropout gains.
      const auto& gains = gains_[static_cast<std::size_t>(slot.sample % static_cast<int>(gains_.size()))];
      const auto& order = schedule_[static_cast<std::size_t>(slot.sample % static_cast<int>(schedule_.size()))];
      for (std::size_t position = 0; position < order.size(); ++position) {
        for (const Entry& e : slot.readings) {
          if (e.position == static_cast<int>(position)) x += gains[position] * (e.value - x(order[position].state));
        }
      }
    }
    estimate_ = x;
  }

  /// After the sample's input: `drive` = B u + W w + e, applied from this sample to the next.
  void Predict(const Vector& drive) {
    Slot& current = history_.back();
    current.drive = drive;
    history_.push_back({current.sample + 1, a_ * estimate_ + drive, {}, Vector::Zero(drive.size())});
    if (static_cast<int>(history_.size()) > max_delay_ + 1) history_.erase(history_.begin());
    estimate_ = history_.back().prior;
  }

  [[nodiscard]] const Vector& estimate() const { return estimate_; }

 private:
  struct Slot {
    int sample;
    Vector prior;
    std::vector<Entry> readings;
    Vector drive;  // B u + W w + e from this sample to the next
  };
  Slot& SlotOf(int sample) {
    for (Slot& slot : history_) {
      if (slot.sample == sample) return slot;
    }
    FAIL("reading older than the history");
    return history_.back();
  }

  Matrix a_;
  std::vector<std::vector<ScheduledReading>> schedule_;
  std::vector<std::vector<Vector>> gains_;
  int max_delay_;
  std::vector<Slot> history_;
  Vector estimate_;
};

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
    int taken, arrives, position;
    holdfast::runtime::Reading<Scalar> reading;
  };
  // The sensors, per phase of the 10-sample period: attitude and rates every sample, velocities
  // every 2nd with 20 % dropouts, depth every 2nd, a position fix every 5th arriving 3 samples
  // late. The simulation takes its readings from it, and the steady-state filter its gains; the
  // order in which they are taken is the order in which both filters fuse them.
  std::vector<std::vector<ScheduledReading>> schedule(10);
  for (int phase = 0; phase < 10; ++phase) {
    auto& readings = schedule[static_cast<std::size_t>(phase)];
    for (int i = 0; i < D::kNumVehicleStates; ++i) {
      const std::string unit = D::kStateUnits[i];
      if (unit == "rad") readings.push_back({i, 0.0087, 0, false});
      if (unit == "rad/s") readings.push_back({i, 0.002, 0, false});
      if (unit == "m/s" && phase % 2 == 0) readings.push_back({i, 0.02, 0, true});
    }
    if (phase % 2 == 0) readings.push_back({iz, 0.01, 0, false});
    if (phase % 5 == 0) {
      readings.push_back({ix, 0.05, 3, false});
      readings.push_back({iy, 0.05, 3, false});
    }
  }
  const Eigen::VectorXd p0 = load(m.initial_variance, nx, 1);
  SteadyStateFilter steady(a, q, Eigen::MatrixXd(p0.asDiagonal()), schedule, D::kEstimatorMaxDelay);
  steady.Reset(Eigen::VectorXd::Zero(nx));
  Eigen::VectorXd error_sq_time_varying = Eigen::VectorXd::Zero(nx), error_sq_steady = Eigen::VectorXd::Zero(nx);
  std::vector<Pending> pending;
  constexpr int kSamples = 20000, kBurnIn = 100;
  std::vector<double> nees(nx, 0.0);
  double position_sq = 0.0, error_x_sq = 0.0;
  int fused = 0;
  for (int k = 0; k < kSamples; ++k) {
    // Readings taken now, each with its noise, by the schedule of this sample's phase.
    const auto& scheduled = schedule[static_cast<std::size_t>(k % 10)];
    for (std::size_t position = 0; position < scheduled.size(); ++position) {
      const ScheduledReading& r = scheduled[position];
      if (r.may_drop && !(uniform(rng) > 0.2)) continue;
      pending.push_back({k, k + r.delay, static_cast<int>(position),
                         {r.state, Scalar(truth(r.state) + r.sigma * normal(rng)), Scalar(r.sigma * r.sigma), 0}});
    }
    // Hand over what arrives at this sample, each reading with its age.
    std::vector<holdfast::runtime::Reading<Scalar>> arriving;
    std::vector<SteadyStateFilter::Entry> arriving_steady;
    std::vector<Pending> later;
    for (Pending& r : pending) {
      if (r.arrives == k) {
        r.reading.age = k - r.taken;
        arriving.push_back(r.reading);
        arriving_steady.push_back({r.taken, r.position, double(r.reading.value)});
      } else {
        later.push_back(r);
      }
    }
    pending = later;
    const holdfast::runtime::EstimatorInfo info = holdfast::runtime::EstimatorUpdate(m, arriving.data(), static_cast<int>(arriving.size()), ws);
    REQUIRE(info.status == holdfast::runtime::SolveStatus::kConverged);
    fused += info.fused;
    steady.Update(arriving_steady);
    if (k >= kBurnIn) {
      for (int i = 0; i < nx; ++i) {
        const double err = double(ws.estimate(i)) - truth(i);
        nees[static_cast<size_t>(i)] += err * err / double(ws.covariance(i, i));
        error_sq_time_varying(i) += err * err;
        error_sq_steady(i) += std::pow(steady.estimate()(i) - truth(i), 2);
      }
      error_x_sq += std::pow(double(ws.estimate(ix)) - truth(ix), 2);
      position_sq += truth(ix) * truth(ix);
    }
    // The controller through the combined step (the readings are fused already: none passed),
    // which steps on x_p + x̂ (and d̂) and predicts the filter with the thrust it returns and the
    // disturbance over the sample (every preview column is wk here); the truth advances with the
    // same input and disturbance.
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
    const Eigen::VectorXd drive = b * du.template cast<double>() + w * wk.template cast<double>() + e;
    steady.Predict(drive);
    truth = a * truth + drive + q_root * noise;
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

  // Steady-state against time-varying: the mean squared error of each state, as a ratio.
  std::string ratios;
  double worst_ratio = 1e300, sum_ratio = 0.0;
  for (int i = 0; i < nx; ++i) {
    const double ratio = error_sq_steady(i) / error_sq_time_varying(i);
    ratios += " " + name(i) + " " + std::to_string(ratio);
    worst_ratio = std::min(worst_ratio, ratio);
    sum_ratio += ratio / nx;
  }
  MESSAGE(std::string(D::kName), ": steady-state gains / time-varying covariance, mean squared error per state:", ratios,
          "; mean ", sum_ratio);
  // The time-varying filter is the optimal linear one for the readings that arrived: it may not
  // lose to the constant gains beyond the sampling noise of 19 900 correlated samples (the
  // states read every sample without dropouts, whose gains are the same, come out at 1 ± 3e-4;
  // seed 2026: mean 1.0022, 1.0030, 1.0142 for the three controllers, positions up to 1.14).
  CHECK(worst_ratio > 0.99);
  CHECK(sum_ratio > 0.999);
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
