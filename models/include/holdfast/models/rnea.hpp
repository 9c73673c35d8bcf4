#pragma once
/// @file
/// Recursive Newton–Euler for a serial manipulator on a vehicle, with per-link hydrostatics and
/// hydrodynamics (domain.md §2.2): the wrench the arm exerts on the vehicle for given joint
/// positions, velocities and accelerations, the vehicle held at rest (its reference).
///
/// Frames: frame 0 is the vehicle body frame (FRD, origin at the body origin). Joint i connects
/// frame i−1 to frame i: p_i (origin of frame i in frame i−1), R_i = R_fixed,i · Rot(a_i, q_i)
/// (a_i the joint axis in frame i; fixed joints have no motion). Link i lives in frame i.
///
/// Per link, in its frame, the force and moment (about its origin) the parent must supply:
///   inertia     F = m a_c,   N = I_c ω̇ + ω × I_c ω + c × F          (a_c: CoM acceleration)
///   weight      −m g_i at the CoM c,        buoyancy  +ρ V g_i at the CoB b   (g_i: gravity in frame i)
///   added mass  Kirchhoff's equations at the cylinder centre h (body axes, ideal fluid at rest):
///               F = M_t (v̇_h) + ω × M_t v_h,  N_h = M_r ω̇ + ω × M_r ω + v_h × M_t v_h
///               with v̇_h the derivative of v_h's link-frame components; M_t = diag(0.1 m, ρπr²L, ρπr²L),
///               M_r = diag(0, ρπr²L³/12, ρπr²L³/12) in the cylinder axes (x along the cylinder)
///   drag        normal drag only, dF = −½ρ C_d (2r) |v_n| v_n ds along the cylinder (Gauss–Legendre, 4 points)
/// Backward: f_i = F_i + R_{i+1} f_{i+1},  n_i = N_i + R_{i+1} n_{i+1} + p_{i+1} × R_{i+1} f_{i+1}; the
/// arm's wrench on the vehicle is τ_arm = −[f_0; n_0] (force and moment about the body origin).
///
/// Double only: the wrench is a known input (the MPC's preview and the plant's disturbance),
/// never differentiated.

#include <array>
#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace holdfast::models {

/// A link's inertial, hydrostatic and hydrodynamic data, in its own frame.
struct ArmLink {
  const char* name = "";
  double mass = 0.0;                                              ///< [kg]
  Eigen::Vector3d center_of_mass = Eigen::Vector3d::Zero();       ///< c [m]
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();              ///< I_c about the CoM [kg m²]
  double volume = 0.0;                                            ///< displaced volume [m³]
  Eigen::Vector3d center_of_buoyancy = Eigen::Vector3d::Zero();   ///< b [m]
  // The cylinder that carries the added mass and the drag (radius 0: none).
  Eigen::Vector3d cylinder_center = Eigen::Vector3d::Zero();      ///< h [m]
  Eigen::Vector3d cylinder_axis = Eigen::Vector3d::UnitX();       ///< unit
  double cylinder_radius = 0.0;                                   ///< r [m]
  double cylinder_length = 0.0;                                   ///< L [m]
};

/// The joint in front of a link.
struct ArmJoint {
  const char* name = "";
  bool fixed = false;                                             ///< true: no motion (q ignored)
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();               ///< p_i in the parent frame [m]
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();         ///< R_fixed,i (parent ← joint frame at q = 0)
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();                ///< a_i in frame i (unit)
  double lower = 0.0, upper = 0.0;                                ///< joint limits [rad]
  double max_speed = 0.0;                                         ///< [rad/s]
};

/// Which link terms the wrench includes, and the fluid.
struct ArmHydrodynamics {
  bool buoyancy = true;
  bool added_mass = true;
  bool drag = true;
  double drag_coefficient = 1.1;  ///< C_d of the normal drag (domain.md §6: 1.0–1.2)
  double density = 1000.0;        ///< ρ [kg/m³]
  double gravity = 9.82;          ///< g [m/s²]
};

using Wrench = Eigen::Matrix<double, 6, 1>;  ///< [X Y Z K M N]: force [N], moment [N m]

/// Pose and motion of every link, in the vehicle frame (frame 0), as the forward recursion finds them.
struct LinkState {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< R_0i
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< origin of frame i [m]
};

/// A serial arm: joints[i] is in front of links[i]. `Nq` moving joints are driven by q in order;
/// fixed joints consume no coordinate.
class SerialArm {
 public:
  SerialArm(std::vector<ArmJoint> joints, std::vector<ArmLink> links) : joints_(std::move(joints)), links_(std::move(links)) {
    for (const ArmJoint& j : joints_) num_coordinates_ += j.fixed ? 0 : 1;
  }

  int num_coordinates() const { return num_coordinates_; }
  const std::vector<ArmJoint>& joints() const { return joints_; }
  const std::vector<ArmLink>& links() const { return links_; }

  /// Rotation and origin of each link's frame in the vehicle frame at joint positions q.
  std::vector<LinkState> Poses(const Eigen::VectorXd& q) const {
    std::vector<LinkState> poses(links_.size());
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    int k = 0;
    for (size_t i = 0; i < joints_.size(); ++i) {
      const ArmJoint& j = joints_[i];
      p = p + r * j.origin;
      r = r * JointRotation(j, j.fixed ? 0.0 : q(k));
      if (!j.fixed) ++k;
      poses[i] = {r, p};
    }
    return poses;
  }

  /// τ_arm: the wrench the arm exerts on the vehicle at its body origin (body frame), for joint
  /// positions, velocities and accelerations q, q̇, q̈ (num_coordinates() each), the vehicle at
  /// rest with gravity `gravity_body` (body frame; (0, 0, g) when level).
  /// `joint_torques`, if given, receives the torque each moving joint must apply.
  Wrench BaseWrench(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
                    const ArmHydrodynamics& hydro, const Eigen::Vector3d& gravity_body,
                    Eigen::VectorXd* joint_torques = nullptr) const {
    const size_t n = links_.size();
    std::vector<Eigen::Matrix3d> rotation(n);   // R_{i-1,i}
    std::vector<Eigen::Vector3d> omega(n), omega_dot(n), velocity(n), acceleration(n), gravity(n);
    Eigen::Vector3d w_prev = Eigen::Vector3d::Zero(), wd_prev = Eigen::Vector3d::Zero();
    Eigen::Vector3d v_prev = Eigen::Vector3d::Zero(), a_prev = Eigen::Vector3d::Zero(), g_prev = gravity_body;
    int k = 0;
    for (size_t i = 0; i < n; ++i) {
      const ArmJoint& j = joints_[i];
      const double qi = j.fixed ? 0.0 : q(k), qdi = j.fixed ? 0.0 : qd(k), qddi = j.fixed ? 0.0 : qdd(k);
      if (!j.fixed) ++k;
      rotation[i] = JointRotation(j, qi);
      const Eigen::Matrix3d rt = rotation[i].transpose();
      const Eigen::Vector3d w_parent = rt * w_prev;
      omega[i] = w_parent + qdi * j.axis;
      omega_dot[i] = rt * wd_prev + qddi * j.axis + w_parent.cross(qdi * j.axis);
      velocity[i] = rt * (v_prev + w_prev.cross(j.origin));
      acceleration[i] = rt * (a_prev + wd_prev.cross(j.origin) + w_prev.cross(w_prev.cross(j.origin)));
      gravity[i] = rt * g_prev;
      w_prev = omega[i];
      wd_prev = omega_dot[i];
      v_prev = velocity[i];
      a_prev = acceleration[i];
      g_prev = gravity[i];
    }
    Eigen::Vector3d f_next = Eigen::Vector3d::Zero(), n_next = Eigen::Vector3d::Zero();
    if (joint_torques) joint_torques->setZero(num_coordinates_);
    k = num_coordinates_;
    for (size_t idx = n; idx-- > 0;) {
      const ArmLink& l = links_[idx];
      const Eigen::Vector3d& w = omega[idx];
      const Eigen::Vector3d& wd = omega_dot[idx];
      Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
      // Rigid body, true accelerations; weight applied separately at the CoM.
      const Eigen::Vector3d a_com = acceleration[idx] + wd.cross(l.center_of_mass) + w.cross(w.cross(l.center_of_mass));
      const Eigen::Vector3d inertial = l.mass * a_com - l.mass * gravity[idx];
      force += inertial;
      moment += l.inertia * wd + w.cross(l.inertia * w) + l.center_of_mass.cross(inertial);
      if (hydro.buoyancy && l.volume > 0.0) {
        const Eigen::Vector3d lift = -hydro.density * l.volume * gravity[idx];  // applied upward force
        force -= lift;
        moment -= l.center_of_buoyancy.cross(lift);
      }
      if (l.cylinder_radius > 0.0 && (hydro.added_mass || hydro.drag)) {
        const Eigen::Matrix3d axes = CylinderAxes(l.cylinder_axis);  // columns: cylinder x, y, z in the link frame
        const Eigen::Vector3d& h = l.cylinder_center;
        const Eigen::Vector3d v_h = velocity[idx] + w.cross(h);
        if (hydro.added_mass) {
          const double area = 3.14159265358979323846 * l.cylinder_radius * l.cylinder_radius;
          const double transverse = hydro.density * area * l.cylinder_length;
          const Eigen::Matrix3d m_t = axes * Eigen::Vector3d(0.1 * l.mass, transverse, transverse).asDiagonal() * axes.transpose();
          const double rotational = transverse * l.cylinder_length * l.cylinder_length / 12.0;
          const Eigen::Matrix3d m_r = axes * Eigen::Vector3d(0.0, rotational, rotational).asDiagonal() * axes.transpose();
          // Derivative of v_h's link-frame components: true acceleration minus ω × v_h.
          const Eigen::Vector3d a_h = acceleration[idx] + wd.cross(h) + w.cross(w.cross(h));
          const Eigen::Vector3d v_h_dot = a_h - w.cross(v_h);
          const Eigen::Vector3d p_t = m_t * v_h;
          const Eigen::Vector3d f_a = m_t * v_h_dot + w.cross(p_t);
          const Eigen::Vector3d n_a = m_r * wd + w.cross(m_r * w) + v_h.cross(p_t);
          force += f_a;
          moment += n_a + h.cross(f_a);
        }
        if (hydro.drag) {
          // Gauss–Legendre on s ∈ [−L/2, L/2], 4 nodes.
          static constexpr std::array<double, 4> kNode{-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                                                       0.8611363115940526};
          static constexpr std::array<double, 4> kWeight{0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                                                         0.3478548451374538};
          const Eigen::Vector3d a = axes.col(0);
          const double half = 0.5 * l.cylinder_length;
          const double coefficient = 0.5 * hydro.density * hydro.drag_coefficient * 2.0 * l.cylinder_radius;
          for (size_t g = 0; g < kNode.size(); ++g) {
            const double s = half * kNode[g];
            const Eigen::Vector3d point = h + s * a;
            const Eigen::Vector3d v = velocity[idx] + w.cross(point);
            const Eigen::Vector3d v_n = v - a.dot(v) * a;
            const Eigen::Vector3d resisting = -coefficient * v_n.norm() * v_n * (half * kWeight[g]);  // drag on the link
            force -= resisting;
            moment -= point.cross(resisting);
          }
        }
      }
      // Add the child's wrench.
      if (idx + 1 < n) {
        const Eigen::Vector3d f_child = rotation[idx + 1] * f_next;
        force += f_child;
        moment += rotation[idx + 1] * n_next + joints_[idx + 1].origin.cross(f_child);
      }
      if (!joints_[idx].fixed) {
        --k;
        if (joint_torques) (*joint_torques)(k) = moment.dot(joints_[idx].axis);
      }
      f_next = force;
      n_next = moment;
    }
    const Eigen::Vector3d f_base = rotation[0] * f_next;
    const Eigen::Vector3d n_base = rotation[0] * n_next + joints_[0].origin.cross(f_base);
    Wrench tau;
    tau << -f_base, -n_base;
    return tau;
  }

  static Eigen::Matrix3d JointRotation(const ArmJoint& j, double q) {
    return j.fixed ? j.rotation : Eigen::Matrix3d(j.rotation * Eigen::AngleAxisd(q, j.axis).toRotationMatrix());
  }

  /// An orthonormal frame whose first column is `axis`.
  static Eigen::Matrix3d CylinderAxes(const Eigen::Vector3d& axis) {
    const Eigen::Vector3d x = axis.normalized();
    const Eigen::Vector3d helper = std::abs(x(0)) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d y = x.cross(helper).normalized();
    Eigen::Matrix3d axes;
    axes << x, y, x.cross(y);
    return axes;
  }

 private:
  std::vector<ArmJoint> joints_;
  std::vector<ArmLink> links_;
  int num_coordinates_ = 0;
};

}  // namespace holdfast::models
