#include "controllers.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>

#include <Eigen/QR>

#include "koch2017/koch2017.hpp"
#include "koch2017_offset_free/koch2017_offset_free.hpp"
#include "koch2017_lagged/koch2017_lagged.hpp"
#include "koch2017_offset_free_lagged/koch2017_offset_free_lagged.hpp"

namespace holdfast::validation {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;

/// CPU time of the calling thread [µs] (POSIX): a step's cost without the time it was preempted.
double ThreadCpuMicroseconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
}

Thrust TrimThrust() {
  const auto& p = generated::koch2017::problem();
  return Eigen::Map<const Thrust>(p.trim_input);
}

class OpenLoop final : public Controller {
 public:
  std::string name() const override { return "open_loop"; }
  Thrust Compute(long, double, const State&, const Thrust&) override { return TrimThrust(); }
};

/// PILIM (Koch 2017 §3.2, Fig. 3.3, Table 4.2): per DoF, an outer P loop on the pose error in
/// the body frame, e_b = J(η)⁻¹ (η_ref − η), gives a velocity reference saturated at the speed
/// limit; an inner PI loop on the body velocity gives the generalised force τ; the thrusts are
/// T⁺ τ saturated at ±50 N. Anti-windup by conditional integration: a DoF's integrator stops
/// while some thruster saturates and the DoF's error pushes its force further the same way.
/// Continuous time: evaluated at every plant step, the integrators advanced by Euler at that step.
class Pilim final : public Controller {
 public:
  /// `slew_limit` [N per plant step], 0 for none: the continuous counterpart of a per-sample rate limit.
  Pilim(double step, double slew_limit) : step_(step), slew_limit_(slew_limit) {
    const Model model;
    const Eigen::Matrix<double, 6, 6> T = model.Allocation();
    allocation_inverse_ = T.completeOrthogonalDecomposition().pseudoInverse();
    // Heave (and any other) integrator starts at the trim force, so the run starts at equilibrium.
    const Vector6 trim_force = T * TrimThrust();
    for (int i = 0; i < 6; ++i) integral_(i) = kVelocityI(i) > 0.0 ? trim_force(i) / kVelocityI(i) : 0.0;
  }

  std::string name() const override { return "pilim"; }

  Thrust Compute(long, double, const State& x, const Thrust&) override {
    using std::cos;
    using std::sin;
    const double phi = x(Model::kRoll), theta = x(Model::kPitch), psi = x(Model::kYaw);
    const double cf = cos(phi), sf = sin(phi), ct = cos(theta), st = sin(theta), cp = cos(psi), sp = sin(psi);
    const Eigen::Vector3d position_error = -x.segment<3>(Model::kNorth);  // η_ref = 0
    const Eigen::Vector3d angle_error = -x.segment<3>(Model::kRoll);
    Eigen::Matrix3d R;  // body → NED, eq. (2.5) upper block
    R << cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st,  //
        sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf,   //
        -st, ct * sf, ct * cf;
    Eigen::Matrix3d T_inverse;  // inverse of the Euler-rate matrix of eq. (2.5)
    T_inverse << 1.0, 0.0, -st,  //
        0.0, cf, ct * sf,        //
        0.0, -sf, ct * cf;
    Vector6 pose_error_body;
    pose_error_body << R.transpose() * position_error, T_inverse * angle_error;
    Vector6 velocity_reference = kPoseP.cwiseProduct(pose_error_body);
    velocity_reference = velocity_reference.cwiseMax(-kSpeedLimit).cwiseMin(kSpeedLimit);
    const Vector6 velocity_error = velocity_reference - x.head<6>();
    const Vector6 force = kVelocityP.cwiseProduct(velocity_error) + kVelocityI.cwiseProduct(integral_);
    const Thrust demanded = allocation_inverse_ * force;
    Thrust thrust = demanded.cwiseMax(-kThrustLimit).cwiseMin(kThrustLimit);
    if (slew_limit_ > 0.0) {
      thrust = thrust.cwiseMax(previous_ - Thrust::Constant(slew_limit_)).cwiseMin(previous_ + Thrust::Constant(slew_limit_));
    }
    previous_ = thrust;
    const bool saturated = (demanded - thrust).cwiseAbs().maxCoeff() > 0.0;
    for (int i = 0; i < 6; ++i) {
      const bool winding_up = saturated && velocity_error(i) * force(i) > 0.0;
      if (!winding_up) integral_(i) += velocity_error(i) * step_;
    }
    return thrust;
  }

 private:
  // Table 4.2 in SI units, angles in radians; roll gains are zero (roll is uncontrollable).
  inline static const Vector6 kPoseP = (Vector6() << 1.85, 1.0, 1.0, 0.0, 4.0, 5.0).finished();
  inline static const Vector6 kVelocityP = (Vector6() << 3500.0, 3500.0, 3500.0, 0.0, 1000.0, 3000.0).finished();
  inline static const Vector6 kVelocityI = (Vector6() << 300.0, 300.0, 300.0, 0.0, 100.0, 300.0).finished();
  inline static const Vector6 kSpeedLimit =
      (Vector6() << 1.25, 0.25, 0.17, 0.0, 22.5 * kDegree, 36.0 * kDegree).finished();
  static constexpr double kThrustLimit = 50.0;

  double step_;
  double slew_limit_;
  Thrust previous_ = TrimThrust();
  Eigen::Matrix<double, 6, 6> allocation_inverse_;
  Vector6 integral_ = Vector6::Zero();
};

/// The generated controllers share one API; these adapters name them.
#define HOLDFAST_GENERATED_API(Adapter, controller, label)                                                  \
  struct Adapter {                                                                                           \
    using Workspace = generated::controller::Workspace;                                                      \
    using PreviewMatrix = generated::controller::PreviewMatrix;                                              \
    static constexpr const char* kName = label;                                                              \
    static constexpr int kHorizon = generated::controller::kHorizon;                                         \
    static constexpr double kSampleTime = generated::controller::kSampleTime;                                \
    using StateVector = generated::controller::StateVector;                                                  \
    static runtime::StepInfo Step(const StateVector& x, const StateVector& r, const PreviewMatrix& p, Workspace& w, \
                                  Thrust& u) {                                                               \
      return generated::controller::Step(x, r, p, w, u);                                                     \
    }                                                                                                        \
    static void Reset(Workspace& w) { generated::controller::Reset(w); }                                    \
  }
HOLDFAST_GENERATED_API(PlainMpc, koch2017, "mpc");
HOLDFAST_GENERATED_API(OffsetFreeMpc, koch2017_offset_free, "mpc_offset_free");
HOLDFAST_GENERATED_API(LaggedMpc, koch2017_lagged, "mpc");
HOLDFAST_GENERATED_API(LaggedOffsetFreeMpc, koch2017_offset_free_lagged, "mpc_offset_free");
#undef HOLDFAST_GENERATED_API

template <typename Api>
class Mpc final : public Controller {
 public:
  Mpc(const Scenario& scenario, double certainty)
      : scenario_(scenario), certainty_(certainty), steps_per_sample_(std::lround(Api::kSampleTime / scenario.plant_step)),
        workspace_(std::make_unique<typename Api::Workspace>()) {
    Api::Reset(*workspace_);
  }

  std::string name() const override { return Api::kName; }

  Thrust Compute(long step, double, const State& vehicle, const Thrust& delivered) override {
    if (step % steps_per_sample_ == 0) {
      // A thruster-aware controller measures the delivered thrust too (its state is [x; F]).
      using StateVector = typename Api::StateVector;
      StateVector x = StateVector::Zero();
      x.template head<12>() = vehicle;
      if constexpr (StateVector::RowsAtCompileTime > 12) x.template tail<6>() = delivered;
      const long k = step / steps_per_sample_;
      typename Api::PreviewMatrix preview;
      for (int j = 0; j < Api::kHorizon; ++j) {
        // Eq. (4.1): c·w((k + j) Ts), held over prediction step j.
        preview.col(j) = certainty_ * scenario_.Disturbance(static_cast<double>(k + j) * Api::kSampleTime);
      }
      StateVector reference = StateVector::Zero();
      if constexpr (StateVector::RowsAtCompileTime > 12) reference.template tail<6>() = TrimThrust();
      const double cpu_start = ThreadCpuMicroseconds();
      const auto start = std::chrono::steady_clock::now();
      const auto info = Api::Step(x, reference, preview, *workspace_, held_);
      const auto stop = std::chrono::steady_clock::now();
      const double cpu_stop = ThreadCpuMicroseconds();
      samples_.push_back({static_cast<double>(k) * Api::kSampleTime, static_cast<int>(info.status), info.newton_iterations,
                          info.gradient_iterations, info.optimality,
                          std::chrono::duration<double, std::micro>(stop - start).count(), cpu_stop - cpu_start});
    }
    return held_;
  }

  const std::vector<SampleRecord>& samples() const override { return samples_; }

 private:
  Scenario scenario_;
  double certainty_;
  long steps_per_sample_;
  std::unique_ptr<typename Api::Workspace> workspace_;
  Thrust held_ = TrimThrust();
  std::vector<SampleRecord> samples_;
};

}  // namespace

std::unique_ptr<Controller> MakeOpenLoop() { return std::make_unique<OpenLoop>(); }
std::unique_ptr<Controller> MakePilim(const Scenario& scenario, double rate_limit, double sample_time) {
  return std::make_unique<Pilim>(scenario.plant_step, rate_limit * scenario.plant_step / sample_time);
}
std::unique_ptr<Controller> MakeMpc(const Scenario& scenario, double certainty, bool thruster_aware) {
  if (thruster_aware) return std::make_unique<Mpc<LaggedMpc>>(scenario, certainty);
  return std::make_unique<Mpc<PlainMpc>>(scenario, certainty);
}
std::unique_ptr<Controller> MakeOffsetFreeMpc(const Scenario& scenario, double certainty, bool thruster_aware) {
  if (thruster_aware) return std::make_unique<Mpc<LaggedOffsetFreeMpc>>(scenario, certainty);
  return std::make_unique<Mpc<OffsetFreeMpc>>(scenario, certainty);
}

}  // namespace holdfast::validation
