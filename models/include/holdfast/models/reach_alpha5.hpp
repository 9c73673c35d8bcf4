#pragma once
/// @file
/// The Reach Alpha 5 arm (Reach Robotics / Blueprint Lab) on the BlueROV2 Heavy, and a planned
/// task: the wrench the arm exerts on the vehicle, τ_arm(t), by RNEA (rnea.hpp) along quintic
/// joint trajectories, the vehicle assumed at rest at its reference (domain.md §2.2).
///
/// Data (domain.md §2.4): link masses from the vendor URDF (`alpha_5_robot.urdf`, matching
/// Kolano's "actual" masses), volumes from Kolano (`hkolano/PitchPrediction`), joint limits
/// 0.5 rad/s, the mount from Kolano's `blue_rov_hardware.urdf`. The URDF's CoM offsets are not
/// consistent with its own geometry (domain.md warning 1), so this model uses a simplified,
/// self-consistent geometry: every link a cylinder of radius 0.02 m with its CoM and CoB at the
/// geometric centre (the fix domain.md recommends), solid-cylinder inertia, and the link lengths
/// of the URDF's joint offsets. docs/vehicles.md §3 has the tables and every choice.
///
/// Arm base frame = vehicle body axes (FRD) at the mount. Joints (q = [q_e, q_d, q_c, q_b]):
///   e  base rotation about the vertical (z, positive turns the arm to starboard), at the mount
///   d  shoulder about y, 0.02 m ahead of and 0.046 m above the mount; q_d = 0 points the upper
///      arm back along the housing, π/2 straight down, π straight ahead
///   c  elbow about y at 0.151 m along the upper arm; q_c = 0 folds the forearm back onto the
///      upper arm, π is straight
///   b  wrist roll about the forearm axis, 0.033 m past the elbow (axisymmetric wrist: it moves
///      only the wrist's own rotational inertia)
/// Fixed: the base housing (0.150 m behind the mount) and the jaws (past the wrist).

#include <array>
#include <vector>

#include <Eigen/Core>

#include "holdfast/models/rnea.hpp"

namespace holdfast::models {

/// Joint positions, one per moving joint of the Reach Alpha 5: [q_e, q_d, q_c, q_b] [rad].
using AlphaJoints = Eigen::Matrix<double, 4, 1>;

/// Where the arm base sits on the vehicle, body frame (FRD) [m]. Kolano's
/// blue_rov_hardware.urdf mounts it at (0.255, −0.10965, 0.005) m in his z-up, y-left frame,
/// 0.02 m above his CG: (0.255, 0.10965, −0.025) m from the CG in FRD (starboard, slightly up).
inline const Eigen::Vector3d kAlphaMountOnBlueRov2{0.255, 0.10965, -0.025};

namespace alpha5_detail {

inline ArmLink Cylinder(const char* name, double mass, double volume_litres, const Eigen::Vector3d& center,
                        const Eigen::Vector3d& axis, double length, double radius = 0.02) {
  ArmLink l;
  l.name = name;
  l.mass = mass;
  l.volume = volume_litres * 1e-3;
  l.center_of_mass = center;
  l.center_of_buoyancy = center;
  l.cylinder_center = center;
  l.cylinder_axis = axis.normalized();
  l.cylinder_length = length;
  l.cylinder_radius = radius;
  // Solid cylinder about its centre: ½ m r² about the axis, m (3r² + L²)/12 across it.
  const double axial = 0.5 * mass * radius * radius;
  const double transverse = mass * (3.0 * radius * radius + length * length) / 12.0;
  const Eigen::Vector3d a = l.cylinder_axis;
  l.inertia = transverse * Eigen::Matrix3d::Identity() + (axial - transverse) * a * a.transpose();
  return l;
}

inline ArmJoint Revolute(const char* name, const Eigen::Vector3d& origin, const Eigen::Vector3d& axis, double lower,
                         double upper) {
  ArmJoint j;
  j.name = name;
  j.origin = origin;
  j.axis = axis;
  j.lower = lower;
  j.upper = upper;
  j.max_speed = 0.5;  // URDF velocity limit, every joint [rad/s]
  return j;
}

inline ArmJoint Fixed(const char* name, const Eigen::Vector3d& origin) {
  ArmJoint j;
  j.name = name;
  j.fixed = true;
  j.origin = origin;
  return j;
}

}  // namespace alpha5_detail

/// The Reach Alpha 5 as a SerialArm mounted at `mount` (vehicle body frame). Masses [kg] and
/// volumes [L]: housing 0.341/0.202 (fixed), shoulder 0.194/0.018, upper arm 0.429/0.203,
/// elbow 0.115/0.025, wrist and forearm 0.333/0.115, jaws 0.05/0.02 (fixed): Σm = 1.462 kg,
/// ΣV = 0.583 L, net weight in water 8.6 N at ρ = 1000, g = 9.82.
inline SerialArm MakeReachAlpha5(const Eigen::Vector3d& mount = kAlphaMountOnBlueRov2) {
  using alpha5_detail::Cylinder;
  using alpha5_detail::Fixed;
  using alpha5_detail::Revolute;
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
  constexpr double kPi = 3.14159265358979323846;
  constexpr double kUpperArm = 0.151;   // |(−0.04, 0, −0.1453)| of the URDF's axis_c origin
  constexpr double kElbow = 0.033;      // axis_b origin
  constexpr double kForearm = 0.10975;  // m1 → jaws
  constexpr double kJaws = 0.09;        // finger length
  std::vector<ArmJoint> joints{
      Fixed("mount", mount),
      Revolute("axis_e", Eigen::Vector3d::Zero(), z, -kPi, kPi),
      Revolute("axis_d", Eigen::Vector3d(0.02, 0.0, -0.046), y, 0.0, 3.8),
      Revolute("axis_c", Eigen::Vector3d(-kUpperArm, 0.0, 0.0), y, 0.0, 3.5),
      Revolute("axis_b", Eigen::Vector3d(kElbow, 0.0, 0.0), x, -kPi, kPi),
      Fixed("jaws", Eigen::Vector3d(kForearm, 0.0, 0.0)),
  };
  std::vector<ArmLink> links{
      Cylinder("housing", 0.341, 0.202, Eigen::Vector3d(-0.075, 0.0, 0.0), x, 0.150),
      Cylinder("shoulder", 0.194, 0.018, Eigen::Vector3d(0.01, 0.0, -0.023), z, 0.066),
      Cylinder("upper_arm", 0.429, 0.203, Eigen::Vector3d(-0.5 * kUpperArm, 0.0, 0.0), x, 0.145),
      Cylinder("elbow", 0.115, 0.025, Eigen::Vector3d(0.5 * kElbow, 0.0, 0.0), x, kElbow),
      Cylinder("wrist", 0.333, 0.115, Eigen::Vector3d(0.5 * kForearm, 0.0, 0.0), x, kForearm),
      Cylinder("jaws", 0.05, 0.02, Eigen::Vector3d(0.5 * kJaws, 0.0, 0.0), x, kJaws, 0.012),
  };
  return SerialArm(std::move(joints), std::move(links));
}

/// Joint trajectory through rest-to-rest waypoints: between consecutive waypoints each joint
/// follows the quintic q0 + Δ(10s³ − 15s⁴ + 6s⁵), s = (t − t0)/T, zero velocity and acceleration
/// at both ends (peak speed 1.875 Δ/T). Before the first and after the last waypoint q is held.
class JointPlan {
 public:
  struct Waypoint {
    double time;  ///< [s], increasing
    AlphaJoints q;
  };
  struct Sample {
    AlphaJoints q, velocity, acceleration;
  };

  explicit JointPlan(std::vector<Waypoint> waypoints) : waypoints_(std::move(waypoints)) {}

  Sample At(double t) const {
    Sample s{waypoints_.front().q, AlphaJoints::Zero(), AlphaJoints::Zero()};
    if (t <= waypoints_.front().time) return s;
    for (size_t i = 0; i + 1 < waypoints_.size(); ++i) {
      const Waypoint& a = waypoints_[i];
      const Waypoint& b = waypoints_[i + 1];
      if (t > b.time) continue;
      const double duration = b.time - a.time;
      const double u = (t - a.time) / duration;
      const AlphaJoints delta = b.q - a.q;
      const double u2 = u * u, u3 = u2 * u;
      s.q = a.q + delta * (10.0 * u3 - 15.0 * u3 * u + 6.0 * u3 * u2);
      s.velocity = delta * ((30.0 * u2 - 60.0 * u3 + 30.0 * u3 * u) / duration);
      s.acceleration = delta * ((60.0 * u - 180.0 * u2 + 120.0 * u3) / (duration * duration));
      return s;
    }
    s.q = waypoints_.back().q;
    return s;
  }

  /// Largest |q̇| of each joint over the plan (1.875 Δ/T per segment).
  AlphaJoints PeakSpeed() const {
    AlphaJoints peak = AlphaJoints::Zero();
    for (size_t i = 0; i + 1 < waypoints_.size(); ++i) {
      const double duration = waypoints_[i + 1].time - waypoints_[i].time;
      peak = peak.cwiseMax((waypoints_[i + 1].q - waypoints_[i].q).cwiseAbs() * (1.875 / duration));
    }
    return peak;
  }

  const std::vector<Waypoint>& waypoints() const { return waypoints_; }

 private:
  std::vector<Waypoint> waypoints_;
};

/// Named poses of the task [q_e, q_d, q_c, q_b] [rad].
inline AlphaJoints AlphaStowPose() { return (AlphaJoints() << 0.0, 1.2, 0.9, 0.0).finished(); }      // folded back under the hull
inline AlphaJoints AlphaReachPose() { return (AlphaJoints() << 0.0, 2.9, 3.1, 0.0).finished(); }     // straight ahead, 15° down
inline AlphaJoints AlphaGraspPose() { return (AlphaJoints() << -0.35, 2.4, 2.5, 0.6).finished(); }   // jaws pointing down, turned to port

/// The task of the validation scenario, starting at `start` [s]: stow → reach forward (8.5 s),
/// hold 1 s, → grasp pose (2.5 s), hold 1.5 s, → stow (6.5 s): 20 s, every joint below 0.5 rad/s.
inline JointPlan AlphaStowReachGraspStow(double start = 5.0) {
  return JointPlan({{start, AlphaStowPose()},
                    {start + 8.5, AlphaReachPose()},
                    {start + 9.5, AlphaReachPose()},
                    {start + 12.0, AlphaGraspPose()},
                    {start + 13.5, AlphaGraspPose()},
                    {start + 20.0, AlphaStowPose()}});
}

/// τ_arm(t) along a plan: the RNEA base wrench with the vehicle at its reference (level, at rest),
/// or at rest with a given attitude.
class ArmTask {
 public:
  ArmTask(SerialArm arm, JointPlan plan, ArmHydrodynamics hydro = {})
      : arm_(std::move(arm)), plan_(std::move(plan)), hydro_(hydro) {}

  Wrench WrenchAt(double t) const { return WrenchAt(t, Eigen::Vector3d(0.0, 0.0, hydro_.gravity)); }

  /// The same with the vehicle at rest but tilted: `gravity_body` is g in the body frame,
  /// R(Θ)ᵀ (0, 0, g) = g (−sin θ, cos θ sin φ, cos θ cos φ).
  Wrench WrenchAt(double t, const Eigen::Vector3d& gravity_body) const {
    const JointPlan::Sample s = plan_.At(t);
    return arm_.BaseWrench(s.q, s.velocity, s.acceleration, hydro_, gravity_body);
  }

  const SerialArm& arm() const { return arm_; }
  const JointPlan& plan() const { return plan_; }
  const ArmHydrodynamics& hydrodynamics() const { return hydro_; }

 private:
  SerialArm arm_;
  JointPlan plan_;
  ArmHydrodynamics hydro_;
};

}  // namespace holdfast::models
