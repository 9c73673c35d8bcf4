#pragma once
/// @file
/// A multi-rate Kalman filter for sensors that measure entries of the state directly (an IMU's
/// attitude and rates, a depth sensor, a DVL's velocities, a position fix), each at its own rate
/// and with its own latency:
///
///   x[k+1] = A x[k] + B u[k] + W w[k] + e + process noise (covariance Q)
///   y = x_i[k − age] + measurement noise (variance r)
///
/// in the model's coordinates (deviations from the operating point; an augmented model with
/// disturbance states is just a larger x). Per sample, the caller
///   1. EstimatorUpdate(): fuses whatever subset of readings arrived since the last call, each
///      one at the sample it was taken (k − age), by sequential scalar updates, and predicts the
///      estimate forward to sample k through the inputs applied since — exactly the filter that
///      had received every reading on time (rewind and replay over at most MaxDelay samples);
///   2. reads the estimate x̂[k|k] (EstimatorWorkspace::estimate) for its controller;
///   3. EstimatorPredict(): after the input u[k] (and the disturbance preview w[k]) is applied,
///      advances to k + 1 (time update, covariance A P Aᵀ + Q).
///
/// Contract, for an onboard integrator:
/// - No heap, no exceptions, no hidden statics; all memory is the caller's EstimatorWorkspace,
///   whose size is fixed by the template arguments; work per call is bounded by
///   (MaxDelay + 1) time updates and (MaxDelay + 1) · MaxReadingsPerSample scalar updates.
/// - A reading is fused only when its index names a state, its value is finite and within
///   kEstimatorSignalLimit, its variance is finite and positive, its age is within MaxDelay and
///   the samples seen since the last reset, its sample has room (MaxReadingsPerSample) and, with
///   a gate g > 0, its innovation is within g standard deviations. Every other reading is
///   counted in EstimatorInfo by reason, and changes nothing.
/// - A model with a missing array makes every call return kInvalidInput and change nothing
///   (EstimatorReset() then starts from P = I).
/// - A non-finite or too large input to EstimatorPredict() is replaced by zero (status
///   kInvalidInput); the estimate and covariance stay finite and the covariance symmetric with
///   a positive diagonal. Should the covariance ever lose that (it cannot with valid model
///   data), the filter restarts from its initial covariance around the last finite estimate.

#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "holdfast/runtime/status.hpp"

namespace holdfast::runtime {

/// Readings and inputs larger than this in magnitude (model units) are rejected.
inline constexpr double kEstimatorSignalLimit = 1e6;

/// One sensor reading of one state entry, taken `age` samples before the current call.
template <typename Scalar>
struct Reading {
  int state_index{-1};  ///< which entry of x it measures (0 … Nx − 1)
  Scalar value{0};      ///< measured value, model units, relative to the operating point
  Scalar variance{0};   ///< noise variance σ², model units²
  int age{0};           ///< samples since the reading was taken (0: at this sample)
};

/// The filter's model, emitted by the generator (or written by a user of another controller):
/// pointers to row-major arrays, as in MpcProblem, so that a generated model is a constexpr
/// object in flash. A model with a null pointer (w may be null when Nw = 0) is rejected.
template <typename Scalar, int Nx, int Nu, int Nw>
struct EstimatorModel {
  const Scalar* a = nullptr;                 ///< A, Nx × Nx
  const Scalar* b = nullptr;                 ///< B, Nx × Nu (input: deviation from the trim)
  const Scalar* w = nullptr;                 ///< W, Nx × Nw (the disturbance applied over the sample, e.g. the mean of the preview's first two columns)
  const Scalar* e = nullptr;                 ///< e, Nx (affine term of the linearisation)
  const Scalar* process_noise = nullptr;     ///< Q, Nx × Nx, symmetric positive semidefinite
  const Scalar* initial_variance = nullptr;  ///< diagonal of P after a reset, Nx, positive
  Scalar gate_sigmas{0};                     ///< innovation gate in σ; 0: no gate
  static constexpr int kStates = Nx, kInputs = Nu, kPreviews = Nw;

  using SquareMap = Eigen::Map<const Eigen::Matrix<Scalar, Nx, Nx, Nx == 1 ? Eigen::ColMajor : Eigen::RowMajor>>;
  using InputMap = Eigen::Map<const Eigen::Matrix<Scalar, Nx, Nu, Nu == 1 ? Eigen::ColMajor : Eigen::RowMajor>>;
  using PreviewMap = Eigen::Map<const Eigen::Matrix<Scalar, Nx, Nw, Nw == 1 ? Eigen::ColMajor : Eigen::RowMajor>>;
  using VectorMap = Eigen::Map<const Eigen::Matrix<Scalar, Nx, 1>>;

  [[nodiscard]] constexpr bool Complete() const noexcept {
    return a != nullptr && (Nu == 0 || b != nullptr) && (Nw == 0 || w != nullptr) && e != nullptr && process_noise != nullptr &&
           initial_variance != nullptr;
  }
};

/// What one EstimatorUpdate() or EstimatorPredict() did.
struct EstimatorInfo {
  SolveStatus status{SolveStatus::kConverged};  ///< kInvalidInput when anything was rejected
  int fused{0};             ///< readings fused (this call)
  int rejected_invalid{0};  ///< bad index, value or variance
  int rejected_late{0};     ///< older than MaxDelay or than the last reset, or their sample full
  int rejected_gate{0};     ///< innovation beyond the gate
  int replayed_samples{0};  ///< time updates recomputed for late readings
  bool restarted{false};    ///< the covariance had to be restarted (never with valid data)
};

/// All the filter's memory. One per filter instance; EstimatorReset() before first use.
template <typename Scalar, int Nx, int Nu, int Nw, int MaxDelay, int MaxReadingsPerSample = 16>
struct EstimatorWorkspace {
  static_assert(Nx > 0 && Nu >= 0 && Nw >= 0, "EstimatorWorkspace: Nx must be positive");
  static_assert(MaxDelay >= 0 && MaxDelay <= 1000, "EstimatorWorkspace: MaxDelay in [0, 1000]");
  static_assert(MaxReadingsPerSample > 0, "EstimatorWorkspace: MaxReadingsPerSample must be positive");
  using Vector = Eigen::Matrix<Scalar, Nx, 1>;
  using Matrix = Eigen::Matrix<Scalar, Nx, Nx>;
  using ReadingType = Reading<Scalar>;
  static constexpr int kSlots = MaxDelay + 1;
  static constexpr int kMaxDelay = MaxDelay;
  static constexpr int kMaxReadings = MaxReadingsPerSample;  ///< per sample of the history

  /// The state of one past sample: its prior (before its readings), its readings, and the
  /// inputs applied from it to the next sample.
  struct Slot {
    Vector prior_mean;
    Matrix prior_covariance;
    Eigen::Matrix<Scalar, Nu == 0 ? 1 : Nu, 1> input;
    Eigen::Matrix<Scalar, Nw == 0 ? 1 : Nw, 1> preview;
    Reading<Scalar> readings[MaxReadingsPerSample];
    int count{0};  ///< readings of this sample fused so far
    int fresh{0};  ///< of which the last `fresh` arrived in the current call (not yet gated)
  };

  Vector estimate;       ///< x̂[k|k]: the current sample's estimate after its readings
  Matrix covariance;     ///< P[k|k]
  Slot slots[kSlots];    ///< ring: slots[head] is the current sample, head − j the sample k − j
  int head{0};
  int samples_seen{0};   ///< samples since the reset, capped at MaxDelay (limits a reading's age)
};

namespace detail {

template <typename Scalar>
[[nodiscard]] inline bool EstimatorFinite(Scalar value) noexcept {
  return value >= Scalar(-kEstimatorSignalLimit) && value <= Scalar(kEstimatorSignalLimit);  // false for NaN
}

/// One scalar measurement update of (x, P) with y = x_i + noise(r); false when gated out.
/// The measured variance is set in its exact form P_ii r / s, and no variance may fall below
/// ε times its prior value: with a reading far more precise than the prior (r < ε P_ii in
/// float) the plain P_ii − P_ii²/s rounds to 0, which would read as a corrupt covariance.
template <typename Vector, typename Matrix, typename Scalar>
[[nodiscard]] bool FuseReading(Vector& x, Matrix& p, int i, Scalar value, Scalar variance, Scalar gate) noexcept {
  const Scalar s = p(i, i) + variance;
  const Scalar innovation = value - x(i);
  if (gate > Scalar(0) && innovation * innovation > gate * gate * s) return false;
  const Vector pi = p.col(i);
  const Vector k = pi / s;
  x.noalias() += k * innovation;
  const Vector floor = p.diagonal() * std::numeric_limits<Scalar>::epsilon();
  const Scalar measured = pi(i) * variance / s;
  p.noalias() -= k * pi.transpose();  // P − P eᵢ eᵢᵀ P / s
  p(i, i) = measured;
  for (int j = 0; j < p.rows(); ++j) {
    if (!(p(j, j) >= floor(j))) p(j, j) = floor(j);
  }
  return true;
}

/// A covariance is usable when finite with a positive diagonal; symmetrised in place.
template <typename Matrix>
[[nodiscard]] bool Symmetrise(Matrix& p) noexcept {
  using Scalar = typename Matrix::Scalar;
  bool ok = true;
  for (int j = 0; j < p.cols(); ++j) {
    for (int i = 0; i < j; ++i) {
      const Scalar mean = Scalar(0.5) * (p(i, j) + p(j, i));
      p(i, j) = mean;
      p(j, i) = mean;
      ok &= std::isfinite(mean);
    }
    ok &= p(j, j) > Scalar(0) && std::isfinite(p(j, j));
  }
  return ok;
}

/// Applies a slot's readings to its prior: the posterior (x, P) of that sample. The readings
/// appended in this call (the last `fresh`) pass the gate first; one that fails it is dropped
/// for good and counted.
template <typename Model, typename Slot, typename Vector, typename Matrix>
void FuseSlot(const Model& model, Slot& slot, Vector& x, Matrix& p, EstimatorInfo& info) noexcept {
  using Scalar = typename Vector::Scalar;
  x = slot.prior_mean;
  p = slot.prior_covariance;
  const int first_fresh = slot.count - slot.fresh;
  int kept = 0;
  for (int m = 0; m < slot.count; ++m) {
    const auto r = slot.readings[m];
    const Scalar gate = m >= first_fresh ? model.gate_sigmas : Scalar(0);
    if (FuseReading(x, p, r.state_index, r.value, r.variance, gate)) {
      slot.readings[kept++] = r;
      if (m >= first_fresh) ++info.fused;
    } else {
      ++info.rejected_gate;
    }
  }
  slot.count = kept;
  slot.fresh = 0;
}

/// The prior of the next sample from the posterior (x, P) and the inputs applied in between.
template <typename Model, typename Vector, typename Matrix, typename Input, typename Preview, typename Slot>
void TimeUpdate(const Model& model, const Vector& x, const Matrix& p, const Input& u, const Preview& w, Slot& next) noexcept {
  // Coefficient-based products throughout: Eigen's blocked matrix-matrix kernel (which it picks
  // from a 12 × 12 product on) keeps a heap fallback for its blocking buffers, linked even when
  // unused, and GCC 12 misreads the loop bounds of its matrix-vector kernel for some fixed sizes
  // (a false -Waggressive-loop-optimizations in float at 20 states).
  const typename Model::SquareMap a(model.a);
  next.prior_mean.noalias() = a.lazyProduct(x);
  if constexpr (Model::kInputs > 0) next.prior_mean.noalias() += typename Model::InputMap(model.b).lazyProduct(u);
  if constexpr (Model::kPreviews > 0) next.prior_mean.noalias() += typename Model::PreviewMap(model.w).lazyProduct(w);
  next.prior_mean += typename Model::VectorMap(model.e);
  const Matrix ap = a.lazyProduct(p);
  next.prior_covariance.noalias() = ap.lazyProduct(a.transpose());
  next.prior_covariance += typename Model::SquareMap(model.process_noise);
}

/// Keeps (x, P) usable: on a covariance that is not finite with a positive diagonal (impossible
/// with valid model data), restarts from the initial covariance around the last good estimate.
template <typename Model, typename Vector, typename Matrix>
void Guard(const Model& model, const Vector& last_good, Vector& x, Matrix& p, EstimatorInfo& info) noexcept {
  bool ok = Symmetrise(p);
  for (int i = 0; i < x.size(); ++i) ok &= std::isfinite(x(i));
  if (ok) return;
  x = last_good;
  p = typename Model::VectorMap(model.initial_variance).asDiagonal();
  info.restarted = true;
  info.status = SolveStatus::kInvalidInput;
}

}  // namespace detail

/// Forgets everything: x̂ = initial_mean, P = diag(initial_variance), no history.
template <typename Scalar, int Nx, int Nu, int Nw, int MaxDelay, int MaxReadings>
void EstimatorReset(const EstimatorModel<Scalar, Nx, Nu, Nw>& model,
                    const typename EstimatorWorkspace<Scalar, Nx, Nu, Nw, MaxDelay, MaxReadings>::Vector& initial_mean,
                    EstimatorWorkspace<Scalar, Nx, Nu, Nw, MaxDelay, MaxReadings>& ws) noexcept {
  ws.head = 0;
  ws.samples_seen = 0;
  for (auto& slot : ws.slots) {
    slot.count = 0;
    slot.fresh = 0;
    slot.input.setZero();
    slot.preview.setZero();
    slot.prior_mean.setZero();
    slot.prior_covariance.setZero();
  }
  auto& current = ws.slots[0];
  for (int i = 0; i < Nx; ++i) current.prior_mean(i) = detail::EstimatorFinite(initial_mean(i)) ? initial_mean(i) : Scalar(0);
  if (model.Complete()) {
    current.prior_covariance = typename EstimatorModel<Scalar, Nx, Nu, Nw>::VectorMap(model.initial_variance).asDiagonal();
  } else {
    current.prior_covariance.setIdentity();
  }
  ws.estimate = current.prior_mean;
  ws.covariance = current.prior_covariance;
}

/// Fuses the readings that arrived since the last call (any subset, any order, each with its
/// age) and leaves x̂[k|k], P[k|k] in ws.estimate, ws.covariance.
/// Work: a constant per reading handed over to check and file it (`count` is the caller's to
/// bound), then at most (MaxDelay + 1) · MaxReadings scalar updates of O(Nx²) and MaxDelay time
/// updates of O(Nx³), however many readings arrive (a sample's readings beyond MaxReadings are
/// rejected as late). The worst case is measured on the targets (docs/targets.md).
template <typename Scalar, int Nx, int Nu, int Nw, int MaxDelay, int MaxReadings>
EstimatorInfo EstimatorUpdate(const EstimatorModel<Scalar, Nx, Nu, Nw>& model,
                              const typename EstimatorWorkspace<Scalar, Nx, Nu, Nw, MaxDelay, MaxReadings>::ReadingType* readings, int count,
                              EstimatorWorkspace<Scalar, Nx, Nu, Nw, MaxDelay, MaxReadings>& ws) noexcept {
  using Workspace = EstimatorWorkspace<Scalar, Nx, Nu, Nw, MaxDelay, MaxReadings>;
  constexpr int kSlots = Workspace::kSlots;
  EstimatorInfo info;
  if (!model.Complete()) {
    info.status = SolveStatus::kInvalidInput;
    info.rejected_invalid = count > 0 ? count : 0;
    return info;
  }
  int oldest = -1;  // the largest age of a reading accepted in this call
  for (int m = 0; readings != nullptr && m < count; ++m) {
    const Reading<Scalar>& r = readings[m];
    const bool valid = r.state_index >= 0 && r.state_index < Nx && detail::EstimatorFinite(r.value) &&
                       r.variance > Scalar(0) && detail::EstimatorFinite(r.variance);
    if (!valid) {
      ++info.rejected_invalid;
      continue;
    }
    if (r.age < 0 || r.age > ws.samples_seen) {
      ++info.rejected_late;
      continue;
    }
    auto& slot = ws.slots[(ws.head - r.age + kSlots) % kSlots];
    if (slot.count >= MaxReadings) {
      ++info.rejected_late;
      continue;
    }
    slot.readings[slot.count++] = r;
    ++slot.fresh;
    if (r.age > oldest) oldest = r.age;
  }
  if (oldest >= 0) {
    typename Workspace::Vector x;
    typename Workspace::Matrix p;
    const typename Workspace::Vector last_good = ws.estimate;
    for (int age = oldest; age >= 0; --age) {
      auto& slot = ws.slots[(ws.head - age + kSlots) % kSlots];
      detail::FuseSlot(model, slot, x, p, info);
      detail::Guard(model, last_good, x, p, info);
      if (age == 0) break;
      auto& next = ws.slots[(ws.head - age + 1 + kSlots) % kSlots];
      detail::TimeUpdate(model, x, p, slot.input, slot.preview, next);
      static_cast<void>(detail::Symmetrise(next.prior_covariance));
      ++info.replayed_samples;
    }
    ws.estimate = x;
    ws.covariance = p;
  }
  if (info.rejected_invalid + info.rejected_late + info.rejected_gate > 0) info.status = SolveStatus::kInvalidInput;
  return info;
}

/// After u[k] (deviation from the trim) and the disturbance w[k] were applied: advances the
/// filter to sample k + 1. A non-finite or too large entry is taken as 0 (kInvalidInput).
template <typename Scalar, int Nx, int Nu, int Nw, int MaxDelay, int MaxReadings, typename Input, typename Preview>
EstimatorInfo EstimatorPredict(const EstimatorModel<Scalar, Nx, Nu, Nw>& model, const Input& input, const Preview& preview,
                               EstimatorWorkspace<Scalar, Nx, Nu, Nw, MaxDelay, MaxReadings>& ws) noexcept {
  using Workspace = EstimatorWorkspace<Scalar, Nx, Nu, Nw, MaxDelay, MaxReadings>;
  EstimatorInfo info;
  if (!model.Complete()) {
    info.status = SolveStatus::kInvalidInput;
    return info;
  }
  auto& current = ws.slots[ws.head];
  bool clean = true;
  for (int i = 0; i < Nu; ++i) {
    const bool ok = detail::EstimatorFinite(input(i));
    current.input(i) = ok ? input(i) : Scalar(0);
    clean &= ok;
  }
  for (int i = 0; i < Nw; ++i) {
    const bool ok = detail::EstimatorFinite(preview(i));
    current.preview(i) = ok ? preview(i) : Scalar(0);
    clean &= ok;
  }
  const int next_index = (ws.head + 1) % Workspace::kSlots;
  auto& next = ws.slots[next_index];
  detail::TimeUpdate(model, ws.estimate, ws.covariance, current.input, current.preview, next);
  next.count = 0;
  next.fresh = 0;
  const typename Workspace::Vector last_good = ws.estimate;
  ws.estimate = next.prior_mean;
  ws.covariance = next.prior_covariance;
  detail::Guard(model, last_good, ws.estimate, ws.covariance, info);
  next.prior_mean = ws.estimate;
  next.prior_covariance = ws.covariance;
  ws.head = next_index;
  if (ws.samples_seen < MaxDelay) ++ws.samples_seen;
  if (!clean) info.status = SolveStatus::kInvalidInput;
  return info;
}

}  // namespace holdfast::runtime
