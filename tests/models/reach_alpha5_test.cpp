// The Reach Alpha 5's wrench on the vehicle (RNEA, rnea.hpp): against a static hand calculation
// of weight and buoyancy moments in two poses, against finite differences of the arm's momentum
// (rigid body plus fluid impulse) in a slow motion, drag dissipation, and the planned task.

#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <doctest/doctest.h>

#include "holdfast/models/reach_alpha5.hpp"

namespace {

using holdfast::models::AlphaJoints;
using holdfast::models::ArmHydrodynamics;
using holdfast::models::SerialArm;
using holdfast::models::Wrench;

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.82, kRho = 1000.0;
const Eigen::Vector3d kGravity(0.0, 0.0, kG);  // level vehicle, FRD: down is +z

// A point load: net downward force (weight − buoyancy) of a link whose CoM and CoB coincide.
struct PointLoad {
  Eigen::Vector3d at;
  double mass, litres;
};

// τ_arm of static point loads, by hand: force Σ F_i ẑ, moment Σ r_i × F_i ẑ = Σ F_i (y_i, −x_i, 0).
Wrench HandWrench(const std::vector<PointLoad>& loads) {
  Wrench w = Wrench::Zero();
  for (const PointLoad& l : loads) {
    const double down = (l.mass - kRho * l.litres * 1e-3) * kG;
    w(2) += down;
    w(3) += l.at(1) * down;
    w(4) -= l.at(0) * down;
  }
  return w;
}

// The model's geometry written out by hand (reach_alpha5.hpp's header comment): mount, housing
// centre 0.075 m behind it, shoulder block, shoulder joint 0.02 ahead and 0.046 above the mount.
const Eigen::Vector3d kMount = holdfast::models::kAlphaMountOnBlueRov2;
const Eigen::Vector3d kShoulder = kMount + Eigen::Vector3d(0.02, 0.0, -0.046);

// Loads with the upper arm along `upper` and the forearm along `fore` (unit vectors, vehicle frame).
std::vector<PointLoad> Loads(const Eigen::Vector3d& upper, const Eigen::Vector3d& fore) {
  const Eigen::Vector3d elbow = kShoulder + 0.151 * upper;
  const Eigen::Vector3d wrist = elbow + 0.033 * fore;
  return {{kMount + Eigen::Vector3d(-0.075, 0.0, 0.0), 0.341, 0.202},
          {kMount + Eigen::Vector3d(0.01, 0.0, -0.023), 0.194, 0.018},
          {kShoulder + 0.0755 * upper, 0.429, 0.203},
          {elbow + 0.0165 * fore, 0.115, 0.025},
          {wrist + 0.054875 * fore, 0.333, 0.115},
          {wrist + (0.10975 + 0.045) * fore, 0.05, 0.02}};
}

Wrench StaticWrench(const SerialArm& arm, const AlphaJoints& q, const ArmHydrodynamics& hydro = {}) {
  return arm.BaseWrench(q, AlphaJoints::Zero(), AlphaJoints::Zero(), hydro, kGravity);
}

// A slow, smooth motion of all four joints (peak 0.3 rad/s), not one of the task's quintics.
AlphaJoints SlowQ(double t) {
  AlphaJoints q;
  q << 0.3 * std::sin(0.5 * t), 2.0 + 0.5 * std::sin(0.6 * t + 0.3), 2.2 + 0.5 * std::cos(0.4 * t), 0.4 * std::sin(0.7 * t);
  return q;
}
AlphaJoints SlowQd(double t) {
  AlphaJoints qd;
  qd << 0.15 * std::cos(0.5 * t), 0.3 * std::cos(0.6 * t + 0.3), -0.2 * std::sin(0.4 * t), 0.28 * std::cos(0.7 * t);
  return qd;
}
AlphaJoints SlowQdd(double t) {
  AlphaJoints qdd;
  qdd << -0.075 * std::sin(0.5 * t), -0.18 * std::sin(0.6 * t + 0.3), -0.08 * std::cos(0.4 * t), -0.196 * std::sin(0.7 * t);
  return qdd;
}

// Angular velocity of a rotating frame from R(t ± h): ω^ = Ṙ Rᵀ.
Eigen::Vector3d AngularVelocity(const Eigen::Matrix3d& before, const Eigen::Matrix3d& now, const Eigen::Matrix3d& after,
                                double h) {
  const Eigen::Matrix3d s = (after - before) / (2.0 * h) * now.transpose();
  return 0.5 * Eigen::Vector3d(s(2, 1) - s(1, 2), s(0, 2) - s(2, 0), s(1, 0) - s(0, 1));
}

// Linear and angular momentum (about the vehicle origin) of the moving arm plus the fluid
// impulse of its cylinders, with every velocity from central differences of the link poses
// (independent of the RNEA's forward recursion).
struct Momentum {
  Eigen::Vector3d linear = Eigen::Vector3d::Zero(), angular = Eigen::Vector3d::Zero();
};

Momentum ArmMomentum(const SerialArm& arm, double t, bool added_mass) {
  const double h = 1e-5;
  const auto before = arm.Poses(SlowQ(t - h)), now = arm.Poses(SlowQ(t)), after = arm.Poses(SlowQ(t + h));
  Momentum p;
  for (size_t i = 0; i < arm.links().size(); ++i) {
    const auto& l = arm.links()[i];
    const Eigen::Matrix3d& r = now[i].rotation;
    const Eigen::Vector3d omega = AngularVelocity(before[i].rotation, r, after[i].rotation, h);
    const auto point = [&](const std::vector<holdfast::models::LinkState>& poses, const Eigen::Vector3d& local) {
      return Eigen::Vector3d(poses[i].position + poses[i].rotation * local);
    };
    const Eigen::Vector3d c = point(now, l.center_of_mass);
    const Eigen::Vector3d v_c = (point(after, l.center_of_mass) - point(before, l.center_of_mass)) / (2.0 * h);
    p.linear += l.mass * v_c;
    p.angular += r * l.inertia * r.transpose() * omega + l.mass * c.cross(v_c);
    if (added_mass && l.cylinder_radius > 0.0) {
      const Eigen::Matrix3d axes = SerialArm::CylinderAxes(l.cylinder_axis);
      const double transverse = kRho * kPi * l.cylinder_radius * l.cylinder_radius * l.cylinder_length;
      const double rotational = transverse * l.cylinder_length * l.cylinder_length / 12.0;
      const Eigen::Matrix3d m_t = r * axes * Eigen::Vector3d(0.1 * l.mass, transverse, transverse).asDiagonal() * axes.transpose() * r.transpose();
      const Eigen::Matrix3d m_r = r * axes * Eigen::Vector3d(0.0, rotational, rotational).asDiagonal() * axes.transpose() * r.transpose();
      const Eigen::Vector3d hc = point(now, l.cylinder_center);
      const Eigen::Vector3d v_h = (point(after, l.cylinder_center) - point(before, l.cylinder_center)) / (2.0 * h);
      p.linear += m_t * v_h;
      p.angular += hc.cross(m_t * v_h) + m_r * omega;
    }
  }
  return p;
}

}  // namespace

TEST_CASE("models/reach_alpha5: the static wrench is the hand calculation of weight and buoyancy, arm straight ahead") {
  // q_d = π points the upper arm ahead, q_c = π keeps the forearm straight: every link on a line
  // through the shoulder, parallel to x.
  const SerialArm arm = holdfast::models::MakeReachAlpha5();
  const AlphaJoints q(0.0, kPi, kPi, 0.0);
  const Wrench hand = HandWrench(Loads(Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitX()));
  const Wrench rnea = StaticWrench(arm, q);
  CAPTURE(rnea.transpose());
  CHECK((rnea - hand).cwiseAbs().maxCoeff() <= 1e-12);
  // domain.md §2.3's magnitudes: net weight in water 8.6 N, nose-down pitch moment ~3 N m.
  CHECK(rnea(2) == doctest::Approx((1.462 - 0.583) * kG).epsilon(1e-9));
  CHECK(rnea(4) < -3.0);
  CHECK(rnea(4) > -3.6);
  CHECK(rnea(3) == doctest::Approx(kMount(1) * rnea(2)));  // every load at y = y_mount: roll = y F
  CHECK(rnea(0) == doctest::Approx(0.0).scale(1e-12));
}

TEST_CASE("models/reach_alpha5: the static wrench is the hand calculation of weight and buoyancy, arm pointing down") {
  const SerialArm arm = holdfast::models::MakeReachAlpha5();
  const AlphaJoints q(0.0, kPi / 2.0, kPi, 1.0);  // the wrist roll moves no CoM (axisymmetric wrist)
  const Wrench hand = HandWrench(Loads(Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ()));
  const Wrench rnea = StaticWrench(arm, q);
  CAPTURE(rnea.transpose());
  CHECK((rnea - hand).cwiseAbs().maxCoeff() <= 1e-12);
  // Hanging below the shoulder, the moving links' lever is only the shoulder's x: less pitch.
  CHECK(std::abs(rnea(4)) < std::abs(StaticWrench(arm, AlphaJoints(0.0, kPi, kPi, 0.0))(4)) - 0.8);
  // Without buoyancy the same pose gives the dry weight.
  ArmHydrodynamics dry;
  dry.buoyancy = false;
  CHECK(StaticWrench(arm, q, dry)(2) == doctest::Approx(1.462 * kG).epsilon(1e-9));
}

TEST_CASE("models/reach_alpha5: buoyancy acts at the CoB and weight at the CoM when they differ") {
  // One link on a fixed mount: CoM 0.1 m ahead, CoB 0.05 m ahead and 0.02 m above.
  holdfast::models::ArmJoint mount;
  mount.fixed = true;
  mount.origin = Eigen::Vector3d(0.2, 0.1, 0.0);
  holdfast::models::ArmLink link;
  link.mass = 1.0;
  link.center_of_mass = Eigen::Vector3d(0.1, 0.0, 0.0);
  link.volume = 0.4e-3;
  link.center_of_buoyancy = Eigen::Vector3d(0.05, 0.0, -0.02);
  const SerialArm arm({mount}, {link});
  const Wrench w = arm.BaseWrench(Eigen::VectorXd(), Eigen::VectorXd(), Eigen::VectorXd(), ArmHydrodynamics{}, kGravity);
  const double weight = kG, lift = kRho * 0.4e-3 * kG;
  CHECK(w(2) == doctest::Approx(weight - lift));
  CHECK(w(3) == doctest::Approx(0.1 * (weight - lift)));                   // y F_z
  CHECK(w(4) == doctest::Approx(-(0.3 * weight - 0.25 * lift)));          // −x F_z, each at its own x
  CHECK(w(5) == doctest::Approx(0.0).scale(1e-15));
  // Rolled 90° (gravity along +y in the body frame), the CoB height enters the roll moment.
  const Wrench rolled = arm.BaseWrench(Eigen::VectorXd(), Eigen::VectorXd(), Eigen::VectorXd(), ArmHydrodynamics{},
                                       Eigen::Vector3d(0.0, kG, 0.0));
  CHECK(rolled(1) == doctest::Approx(weight - lift));
  CHECK(rolled(3) == doctest::Approx(-0.02 * lift));                       // −z F_y: CoM at z 0, the lift −L at z −0.02
  CHECK(rolled(5) == doctest::Approx(0.3 * weight - 0.25 * lift));        // x F_y
}

TEST_CASE("models/reach_alpha5: the base wrench is minus the rate of change of momentum plus the net weight") {
  // Drag off (it is not a momentum term); with and without added mass (the fluid impulse).
  // Central differences of the momentum with step 1e-4 s over velocities differenced at 1e-5 s:
  // truncation ~1e-8 relative, rounding ~1e-16 · 0.4 m / 1e-5 s / 1e-4 s ≈ 4e-8 N; tolerance 1e-6.
  const SerialArm arm = holdfast::models::MakeReachAlpha5();
  for (const bool added_mass : {false, true}) {
    CAPTURE(added_mass);
    ArmHydrodynamics hydro;
    hydro.drag = false;
    hydro.added_mass = added_mass;
    for (const double t : {0.7, 3.1, 5.4}) {
      CAPTURE(t);
      const double h = 1e-4;
      const Momentum before = ArmMomentum(arm, t - h, added_mass), after = ArmMomentum(arm, t + h, added_mass);
      const Eigen::Vector3d force_rate = (after.linear - before.linear) / (2.0 * h);
      const Eigen::Vector3d moment_rate = (after.angular - before.angular) / (2.0 * h);
      // External loads on the arm: weight at each CoM, buoyancy at each CoB (here the same points).
      const auto poses = arm.Poses(SlowQ(t));
      Eigen::Vector3d net = Eigen::Vector3d::Zero(), net_moment = Eigen::Vector3d::Zero();
      for (size_t i = 0; i < arm.links().size(); ++i) {
        const auto& l = arm.links()[i];
        const Eigen::Vector3d c = poses[i].position + poses[i].rotation * l.center_of_mass;
        const Eigen::Vector3d b = poses[i].position + poses[i].rotation * l.center_of_buoyancy;
        net += l.mass * kGravity - kRho * l.volume * kGravity;
        net_moment += c.cross(l.mass * kGravity) - b.cross(kRho * l.volume * kGravity);
      }
      const Wrench rnea = arm.BaseWrench(SlowQ(t), SlowQd(t), SlowQdd(t), hydro, kGravity);
      CAPTURE(rnea.transpose());
      CAPTURE(force_rate.transpose());
      CHECK((rnea.head<3>() - (net - force_rate)).cwiseAbs().maxCoeff() <= 1e-6);
      CHECK((rnea.tail<3>() - (net_moment - moment_rate)).cwiseAbs().maxCoeff() <= 1e-6);
      // The dynamic part is not negligible here, so the check has teeth.
      CHECK(force_rate.norm() > 1e-3);
    }
  }
}

TEST_CASE("models/reach_alpha5: drag dissipates: the joints do positive work against it") {
  const SerialArm arm = holdfast::models::MakeReachAlpha5();
  ArmHydrodynamics with_drag, without_drag;
  without_drag.drag = false;
  for (double t = 0.0; t < 10.0; t += 0.37) {
    Eigen::VectorXd tau_with, tau_without;
    arm.BaseWrench(SlowQ(t), SlowQd(t), SlowQdd(t), with_drag, kGravity, &tau_with);
    arm.BaseWrench(SlowQ(t), SlowQd(t), SlowQdd(t), without_drag, kGravity, &tau_without);
    CHECK((tau_with - tau_without).dot(SlowQd(t)) >= 0.0);
  }
}

TEST_CASE("models/reach_alpha5: joint torques balance gravity: the shoulder holds the arm straight ahead") {
  // Static, arm ahead: the shoulder torque about y equals the moment of the links beyond it.
  const SerialArm arm = holdfast::models::MakeReachAlpha5();
  Eigen::VectorXd torque;
  arm.BaseWrench(AlphaJoints(0.0, kPi, kPi, 0.0), AlphaJoints::Zero(), AlphaJoints::Zero(), ArmHydrodynamics{}, kGravity, &torque);
  const auto loads = Loads(Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitX());
  double expected = 0.0;  // moment about the shoulder's y axis of the net weights beyond it
  for (size_t i = 2; i < loads.size(); ++i) expected += -(loads[i].at(0) - kShoulder(0)) * (loads[i].mass - kRho * loads[i].litres * 1e-3) * kG;
  // Required torque n·y balances the load's moment: n = −Σ r × F, so n_y = +Σ x F_z.
  CHECK(torque(1) == doctest::Approx(-expected).epsilon(1e-12));
  CHECK(torque(3) == doctest::Approx(0.0).scale(1e-12));  // wrist roll: axisymmetric
}

TEST_CASE("models/reach_alpha5: the planned task stays within the joint limits and 0.5 rad/s, rest to rest") {
  const SerialArm arm = holdfast::models::MakeReachAlpha5();
  const auto plan = holdfast::models::AlphaStowReachGraspStow(5.0);
  CHECK(plan.waypoints().back().time - plan.waypoints().front().time == doctest::Approx(20.0));
  const AlphaJoints peak = plan.PeakSpeed();
  CHECK(peak.maxCoeff() <= 0.5);
  std::vector<const holdfast::models::ArmJoint*> moving;
  for (const auto& j : arm.joints()) {
    if (!j.fixed) moving.push_back(&j);
  }
  REQUIRE(moving.size() == 4);
  double fastest = 0.0;
  for (double t = 0.0; t <= 30.0; t += 0.01) {
    const auto s = plan.At(t);
    for (int i = 0; i < 4; ++i) {
      CHECK(s.q(i) >= moving[static_cast<size_t>(i)]->lower);
      CHECK(s.q(i) <= moving[static_cast<size_t>(i)]->upper);
    }
    fastest = std::max(fastest, s.velocity.cwiseAbs().maxCoeff());
  }
  CHECK(fastest <= peak.maxCoeff() + 1e-12);
  CHECK(fastest > 0.48);  // the stow → reach elbow move uses the limit
  // Rest at both ends, and the samples are consistent: velocity = d/dt position.
  CHECK(plan.At(5.0).velocity.norm() == 0.0);
  CHECK((plan.At(25.0).q - holdfast::models::AlphaStowPose()).norm() < 1e-14);
  const double t = 9.3, h = 1e-6;
  CHECK(((plan.At(t + h).q - plan.At(t - h).q) / (2.0 * h) - plan.At(t).velocity).norm() < 1e-8);
  CHECK(((plan.At(t + h).velocity - plan.At(t - h).velocity) / (2.0 * h) - plan.At(t).acceleration).norm() < 1e-8);
}
