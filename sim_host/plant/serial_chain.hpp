#pragma once
// Rigid-body dynamics of a serial chain of revolute and prismatic joints, for the simulator's
// plant: M(q)q̈ + h(q, q̇) = τ_joint + Σ J_kᵀ w_k, with h the Coriolis, centrifugal and gravity
// torques. Written generically (a recursive Newton–Euler pass in world coordinates for h, body
// Jacobians for M) and independently of the controller's closed-form RCM model in firmware/arm/,
// so that the loop tests check the controller against physics it did not write.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

namespace comanip::sim {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

enum class JointType { kRevolute, kPrismatic };

struct ChainJoint {
  JointType type = JointType::kRevolute;
  Mat3 fixed_rotation = Mat3::Identity();  // parent frame → joint frame, before the motion
  Vec3 fixed_offset = Vec3::Zero();        // joint frame origin in the parent frame
  Vec3 axis = Vec3::UnitZ();               // unit, in the joint frame
};

struct ChainBody {
  double mass_kg = 0.0;
  Vec3 com_m = Vec3::Zero();               // in the body frame
  Mat3 inertia_kgm2 = Mat3::Zero();        // about the COM, in the body frame
};

template <int n>
class SerialChain {
  static constexpr std::size_t kN = static_cast<std::size_t>(n);

 public:
  using Vector = Eigen::Matrix<double, n, 1>;
  using Matrix = Eigen::Matrix<double, n, n>;
  using Jacobian = Eigen::Matrix<double, 6, n>;  // [v; ω] of a point

  struct Frames {
    std::array<Mat3, kN> R;       // body frames in the world
    std::array<Vec3, kN> origin;  // body (= joint) origins in the world
    std::array<Vec3, kN> axis;    // joint axes in the world
    // Each body's COM offset from its origin and inertia about its COM, both in world axes
    // (computed once per pose: the inertia matrix and the Newton–Euler pass both need them).
    std::array<Vec3, kN> com_offset;
    std::array<Mat3, kN> inertia_world;
  };

  SerialChain(const std::array<ChainJoint, kN>& joints, const std::array<ChainBody, kN>& bodies, const Vec3& gravity)
      : joints_(joints), bodies_(bodies), gravity_(gravity) {
    for (std::size_t i = 0; i < kN; ++i) fixed_identity_[i] = joints_[i].fixed_rotation.isIdentity(0.0);
  }

  Frames frames(const Vector& q) const {
    Frames f;
    Mat3 R = Mat3::Identity();
    Vec3 o = Vec3::Zero();
    for (int i = 0; i < n; ++i) {
      const ChainJoint& j = joints_[idx(i)];
      o = o + R * j.fixed_offset;
      if (!fixed_identity_[idx(i)]) R = R * j.fixed_rotation;  // most joints have none: skip the product
      const Vec3 z = R * j.axis;
      if (j.type == JointType::kRevolute) {
        R = R * Eigen::AngleAxisd(q(i), j.axis).toRotationMatrix();
      } else {
        o = o + z * q(i);
      }
      f.R[idx(i)] = R;
      f.origin[idx(i)] = o;
      f.axis[idx(i)] = z;
      const ChainBody& b = bodies_[idx(i)];
      f.com_offset[idx(i)] = R * b.com_m;
      f.inertia_world[idx(i)] = R * b.inertia_kgm2 * R.transpose();
    }
    return f;
  }

  // [v; ω] Jacobian of a point fixed on body k (point given in the world). Columns past k are zero.
  Jacobian point_jacobian(const Frames& f, int k, const Vec3& point) const {
    Jacobian J = Jacobian::Zero();
    for (int i = 0; i <= k; ++i) {
      const Vec3& z = f.axis[idx(i)];
      if (joints_[idx(i)].type == JointType::kRevolute) {
        const Vec3 r = point - f.origin[idx(i)];
        J(0, i) = z.y() * r.z() - z.z() * r.y();
        J(1, i) = z.z() * r.x() - z.x() * r.z();
        J(2, i) = z.x() * r.y() - z.y() * r.x();
        J(3, i) = z.x();
        J(4, i) = z.y();
        J(5, i) = z.z();
      } else {
        J(0, i) = z.x();
        J(1, i) = z.y();
        J(2, i) = z.z();
      }
    }
    return J;
  }

  // M = Σ_k m_k J_v,kᵀ J_v,k + J_ω,kᵀ I_k J_ω,k over the bodies, J at each body's COM; body k
  // moves with joints 0..k only, so its term fills the leading (k+1)×(k+1) block.
  Matrix inertia(const Frames& f) const {
    Matrix M = Matrix::Zero();
    for (int k = 0; k < n; ++k) {
      const ChainBody& b = bodies_[idx(k)];
      const Jacobian J = point_jacobian(f, k, f.origin[idx(k)] + f.com_offset[idx(k)]);
      const Mat3& I = f.inertia_world[idx(k)];
      // I J_ω, column by column.
      Eigen::Matrix<double, 3, n> IJw;
      for (int c = 0; c <= k; ++c) IJw.col(c) = I * J.template block<3, 1>(3, c);
      for (int r = 0; r <= k; ++r) {
        for (int c = r; c <= k; ++c) {
          const double v = b.mass_kg * J.template block<3, 1>(0, r).dot(J.template block<3, 1>(0, c)) +
                           J.template block<3, 1>(3, r).dot(IJw.col(c));
          M(r, c) += v;
          if (c != r) M(c, r) += v;
        }
      }
    }
    return M;
  }

  // Inverse dynamics by recursive Newton–Euler: the joint torques for (q, q̇, q̈), gravity included
  // (as an upward acceleration of the base) when with_gravity.
  Vector inverse_dynamics(const Frames& f, const Vector& qd, const Vector& qdd, bool with_gravity) const {
    std::array<Vec3, kN> w, alpha, a_origin, force, moment;
    Vec3 w_prev = Vec3::Zero(), alpha_prev = Vec3::Zero();
    Vec3 a_prev = with_gravity ? Vec3(-gravity_) : Vec3::Zero();
    Vec3 o_prev = Vec3::Zero();
    for (int i = 0; i < n; ++i) {
      const auto u = idx(i);
      const Vec3& z = f.axis[u];
      const Vec3 d = f.origin[u] - o_prev;
      Vec3 a = a_prev + alpha_prev.cross(d) + w_prev.cross(w_prev.cross(d));
      if (joints_[u].type == JointType::kRevolute) {
        w[u] = w_prev + z * qd(i);
        alpha[u] = alpha_prev + w_prev.cross(z * qd(i)) + z * qdd(i);
      } else {
        w[u] = w_prev;
        alpha[u] = alpha_prev;
        a += 2.0 * w_prev.cross(z * qd(i)) + z * qdd(i);
      }
      a_origin[u] = a;
      w_prev = w[u];
      alpha_prev = alpha[u];
      a_prev = a;
      o_prev = f.origin[u];
    }
    Vector tau;
    Vec3 f_next = Vec3::Zero(), n_next = Vec3::Zero(), o_next = Vec3::Zero();
    for (int i = n - 1; i >= 0; --i) {
      const auto u = idx(i);
      const ChainBody& b = bodies_[u];
      const Vec3& r = f.com_offset[u];
      const Mat3& I = f.inertia_world[u];
      const Vec3 a_com = a_origin[u] + alpha[u].cross(r) + w[u].cross(w[u].cross(r));
      const Vec3 f_body = b.mass_kg * a_com;
      force[u] = f_body + f_next;
      // Moment about this body's origin of everything this joint carries (f_next is zero past the
      // last body, so o_next's start value does not matter).
      moment[u] = I * alpha[u] + w[u].cross(I * w[u]) + r.cross(f_body) + n_next +
                  (o_next - f.origin[u]).cross(f_next);
      tau(i) = joints_[u].type == JointType::kRevolute ? f.axis[u].dot(moment[u]) : f.axis[u].dot(force[u]);
      f_next = force[u];
      n_next = moment[u];
      o_next = f.origin[u];
    }
    return tau;
  }

  // q̈ from M q̈ = τ − h(q, q̇).
  Vector forward_dynamics(const Frames& f, const Vector& qd, const Vector& tau) const {
    const Vector h = inverse_dynamics(f, qd, Vector::Zero(), true);
    return inertia(f).llt().solve(tau - h);
  }

  double kinetic_energy(const Frames& f, const Vector& qd) const { return 0.5 * qd.dot(inertia(f) * qd); }
  double potential_energy(const Frames& f) const {
    double U = 0.0;
    for (int k = 0; k < n; ++k) {
      const ChainBody& b = bodies_[idx(k)];
      U -= b.mass_kg * gravity_.dot(f.origin[idx(k)] + f.com_offset[idx(k)]);
    }
    return U;
  }

  const std::array<ChainBody, kN>& bodies() const { return bodies_; }

 private:
  static constexpr std::size_t idx(int i) { return static_cast<std::size_t>(i); }
  std::array<ChainJoint, kN> joints_;
  std::array<ChainBody, kN> bodies_;
  Vec3 gravity_;
  std::array<bool, kN> fixed_identity_{};
};

}  // namespace comanip::sim
