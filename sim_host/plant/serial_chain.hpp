#pragma once
// Rigid-body dynamics of a serial chain of revolute and prismatic joints, for the simulator's
// plant: M(q)q̈ + h(q, q̇) = τ_joint + Σ J_kᵀ w_k, with h the Coriolis, centrifugal and gravity
// torques. Written generically (a recursive Newton–Euler pass in world coordinates for h, the
// composite-rigid-body algorithm for M, cross-checked in the tests against M from the bodies'
// Jacobians) and independently of the controller's closed-form RCM model in firmware/arm/, so that
// the loop tests check the controller against physics it did not write.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>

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
    // What is structurally zero or simple, found once: the per-step code skips those terms (the
    // RCM arm: three revolute joints through the fulcrum about coordinate axes, no offsets,
    // diagonal inertias, a massless first body). Exact tests: a skipped term is exactly zero.
    bool at_base = true;
    for (std::size_t i = 0; i < kN; ++i) {
      const ChainJoint& j = joints_[i];
      const ChainBody& b = bodies_[i];
      fixed_identity_[i] = j.fixed_rotation.isIdentity(0.0);
      has_offset_[i] = !j.fixed_offset.isZero(0.0);
      coordinate_axis_[i] = -1;
      for (int c = 0; c < 3; ++c)
        if (j.axis == Vec3::Unit(c)) coordinate_axis_[i] = c;
      const Mat3& I = b.inertia_kgm2;
      diagonal_inertia_[i] = I(0, 1) == 0.0 && I(0, 2) == 0.0 && I(1, 2) == 0.0 && I(1, 0) == 0.0 && I(2, 0) == 0.0 &&
                             I(2, 1) == 0.0;
      has_com_[i] = !b.com_m.isZero(0.0);
      // A diagonal inertia symmetric about the body's z axis (I_xx = I_yy: a cylinder, a rod,
      // the RCM arm's roll and insertion bodies, the massless yaw body's I_zz alone).
      axisymmetric_inertia_[i] = diagonal_inertia_[i] && I(0, 0) == I(1, 1);
      com_axis_[i] = -1;
      for (int c = 0; c < 3; ++c)
        if (b.com_m((c + 1) % 3) == 0.0 && b.com_m((c + 2) % 3) == 0.0) com_axis_[i] = c;
      // Body i's origin is body i−1's (the world origin for i = 0) when the joint is revolute
      // without an offset; a prismatic joint moves it.
      same_origin_[i] = j.type == JointType::kRevolute && !has_offset_[i];
      at_base = at_base && same_origin_[i];
      origin_at_base_[i] = at_base;
    }
  }

  Frames frames(const Vector& q) const {
    Frames f;
    frames(q, f);
    return f;
  }
  // The same, into `f` (the plant keeps its frames: no copy per step).
  void frames(const Vector& q, Frames& f) const {
    Mat3 R = Mat3::Identity();
    Vec3 o = Vec3::Zero();
    for (int i = 0; i < n; ++i) {
      const auto u = idx(i);
      const ChainJoint& j = joints_[u];
      if (has_offset_[u]) o = o + R * j.fixed_offset;
      if (!fixed_identity_[u]) R = R * j.fixed_rotation;  // most joints have none: skip the product
      // The axis in the world, before the joint's own motion (a rotation about it leaves it).
      const Vec3 z = coordinate_axis_[u] >= 0 ? Vec3(R.col(coordinate_axis_[u])) : Vec3(R * j.axis);
      if (j.type == JointType::kRevolute) {
        rotate_about_joint_axis(R, u, q(i));
      } else {
        o = o + z * q(i);
      }
      f.R[u] = R;
      f.origin[u] = o;
      f.axis[u] = z;
      const ChainBody& b = bodies_[u];
      // R c for a COM on a coordinate axis is that column of R scaled: the same products as the
      // full R c but for the exact zeros.
      if (!has_com_[u]) {
        f.com_offset[u] = Vec3::Zero();
      } else if (com_axis_[u] >= 0) {
        f.com_offset[u] = R.col(com_axis_[u]) * b.com_m(com_axis_[u]);
      } else {
        f.com_offset[u] = R * b.com_m;
      }
      if (axisymmetric_inertia_[u]) {
        // R diag(a, a, c) Rᵀ = a R Rᵀ + (c − a) e eᵀ = a 1 + (c − a) e eᵀ with e = R e_z (R is a
        // rotation): 9 products instead of 36. Equal to the product below to rounding (R's
        // columns are orthonormal to ~1e-16: the tests compare to 1e-15).
        const double a = b.inertia_kgm2(0, 0), dc = b.inertia_kgm2(2, 2) - a;
        const Vec3 ez = R.col(2);
        const Vec3 dz = dc * ez;
        Mat3& I = f.inertia_world[u];
        for (int r = 0; r < 3; ++r) {
          for (int c = r; c < 3; ++c) {
            I(r, c) = dz(r) * ez(c) + (r == c ? a : 0.0);
            I(c, r) = I(r, c);
          }
        }
      } else if (diagonal_inertia_[u]) {
        // R diag(d) Rᵀ = (R diag(d)) Rᵀ: the columns of R scaled, then the upper triangle of the
        // product, mirrored (27 products instead of 54).
        const Vec3& d = b.inertia_kgm2.diagonal();
        const Mat3 RD = R * d.asDiagonal();
        Mat3& I = f.inertia_world[u];
        for (int r = 0; r < 3; ++r) {
          for (int c = r; c < 3; ++c) {
            I(r, c) = RD(r, 0) * R(c, 0) + RD(r, 1) * R(c, 1) + RD(r, 2) * R(c, 2);
            I(c, r) = I(r, c);
          }
        }
      } else {
        f.inertia_world[u] = R * b.inertia_kgm2 * R.transpose();
      }
    }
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

  // The linear-velocity rows only, J_v of a point on body k: what a force applied there needs.
  Eigen::Matrix<double, 3, n> point_velocity_jacobian(const Frames& f, int k, const Vec3& point) const {
    Eigen::Matrix<double, 3, n> J = Eigen::Matrix<double, 3, n>::Zero();
    for (int i = 0; i <= k; ++i) {
      const Vec3& z = f.axis[idx(i)];
      if (joints_[idx(i)].type == JointType::kRevolute) {
        const Vec3 r = point - f.origin[idx(i)];
        J(0, i) = z.y() * r.z() - z.z() * r.y();
        J(1, i) = z.z() * r.x() - z.x() * r.z();
        J(2, i) = z.x() * r.y() - z.y() * r.x();
      } else {
        J.col(i) = z;
      }
    }
    return J;
  }

  // M(q) by the composite-rigid-body algorithm (Walker & Orin 1982; Featherstone, "Rigid Body
  // Dynamics Algorithms", 2008, §6.2), in world coordinates. For i ≤ j, M_ij is the generalised
  // force at joint i of the momentum of the composite body C_j = bodies j..n−1 when joint j alone
  // moves at unit speed (C_j then moves rigidly): M_ij = s_iᵀ I^c_j s_j. With the composite's mass m,
  // first moment h = Σ m_k p_k and rotational inertia I_O = Σ I_k + m_k(|p_k|² 1 − p_k p_kᵀ), all
  // about the world origin O (p_k the bodies' COMs), a motion (ω, v_O) has linear momentum
  // P = m v_O + ω × h and angular momentum about O L = I_O ω + h × v_O; joint j gives
  // (ω, v_O) = (z_j, o_j × z_j) if revolute, (0, z_j) if prismatic; and joint i takes
  // z_i · (L − o_i × P) (revolute) or z_i · P (prismatic). O(n²), against the Jacobian sum's O(n³).
  Matrix inertia(const Frames& f) const {
    Matrix M;
    double m = 0.0;
    Vec3 h = Vec3::Zero();
    Mat3 I_O = Mat3::Zero();
    for (int j = n - 1; j >= 0; --j) {
      const auto u = idx(j);
      const ChainBody& b = bodies_[u];
      const Vec3 p = f.origin[u] + f.com_offset[u];
      m += b.mass_kg;
      h += b.mass_kg * p;
      // Parallel axis (Steiner) to O: m (|p|² 1 − p pᵀ), symmetric: the upper triangle, mirrored.
      const Mat3& Ik = f.inertia_world[u];
      const double mp2 = b.mass_kg * p.squaredNorm();
      for (int r = 0; r < 3; ++r) {
        for (int c = r; c < 3; ++c) {
          I_O(r, c) += Ik(r, c) - b.mass_kg * p(r) * p(c) + (r == c ? mp2 : 0.0);
          I_O(c, r) = I_O(r, c);
        }
      }
      const Vec3& z = f.axis[u];
      Vec3 P, L;
      if (joints_[u].type == JointType::kRevolute) {
        if (origin_at_base_[u]) {  // an axis through O: v_O = 0
          P = z.cross(h);
          L = I_O * z;
        } else {
          const Vec3 v_O = f.origin[u].cross(z);
          P = m * v_O + z.cross(h);
          L = I_O * z + h.cross(v_O);
        }
      } else {
        P = m * z;
        L = h.cross(z);
      }
      for (int i = 0; i <= j; ++i) {
        const auto w = idx(i);
        double v;
        if (joints_[w].type == JointType::kPrismatic) {
          v = f.axis[w].dot(P);
        } else if (origin_at_base_[w]) {
          v = f.axis[w].dot(L);
        } else {
          v = f.axis[w].dot(L - f.origin[w].cross(P));
        }
        M(i, j) = v;
        M(j, i) = v;
      }
    }
    return M;
  }

  // M = Σ_k m_k J_v,kᵀ J_v,k + J_ω,kᵀ I_k J_ω,k over the bodies, J at each body's COM; body k
  // moves with joints 0..k only, so its term fills the leading (k+1)×(k+1) block. The definition,
  // kept as the independent check of inertia() (tests/sim/serial_chain_test.cpp).
  Matrix inertia_from_jacobians(const Frames& f) const {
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
    std::array<Vec3, kN> w, alpha, a_origin;
    Vec3 w_prev = Vec3::Zero(), alpha_prev = Vec3::Zero();
    Vec3 a_prev = with_gravity ? Vec3(-gravity_) : Vec3::Zero();
    Vec3 o_prev = Vec3::Zero();
    for (int i = 0; i < n; ++i) {
      const auto u = idx(i);
      const Vec3& z = f.axis[u];
      // The origin's acceleration carried from the previous one (none if they coincide).
      Vec3 a = a_prev;
      if (!same_origin_[u]) {
        const Vec3 d = f.origin[u] - o_prev;
        a += alpha_prev.cross(d) + w_prev.cross(w_prev.cross(d));
      }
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
    Vec3 f_next = Vec3::Zero(), n_next = Vec3::Zero();
    for (int i = n - 1; i >= 0; --i) {
      const auto u = idx(i);
      const ChainBody& b = bodies_[u];
      const Vec3& r = f.com_offset[u];
      const Mat3& I = f.inertia_world[u];
      Vec3 a_com = a_origin[u];
      if (has_com_[u]) a_com += alpha[u].cross(r) + w[u].cross(w[u].cross(r));
      const Vec3 f_body = b.mass_kg * a_com;
      const Vec3 force = f_body + f_next;
      // Moment about this body's origin of everything this joint carries; the next body's force
      // acts at the next origin (no lever when it is this one, or past the last body).
      Vec3 moment = I * alpha[u] + w[u].cross(I * w[u]) + n_next;
      if (has_com_[u]) moment += r.cross(f_body);
      if (i + 1 < n && !same_origin_[u + 1]) moment += (f.origin[u + 1] - f.origin[u]).cross(f_next);
      tau(i) = joints_[u].type == JointType::kRevolute ? f.axis[u].dot(moment) : f.axis[u].dot(force);
      f_next = force;
      n_next = moment;
    }
    return tau;
  }

  // q̈ from M q̈ = τ − h(q, q̇).
  Vector forward_dynamics(const Frames& f, const Vector& qd, const Vector& tau) const {
    const Vector h = inverse_dynamics(f, qd, Vector::Zero(), true);
    return solve_spd(inertia(f), tau - h);
  }

  // x from A x = b, A symmetric positive definite (an inertia matrix), by the square-root-free
  // Cholesky factorisation A = L D Lᵀ (Golub & Van Loan, "Matrix Computations", 4th ed., §4.1.2),
  // written out for the fixed size: no pivoting (A is SPD), no square root, n divisions (D's
  // reciprocals, reused by the D solve), inlined (Eigen's LLT for 4×4 was an out-of-line call
  // costing a tenth of the plant).
  static Vector solve_spd(const Matrix& A, const Vector& b) {
    Matrix L = Matrix::Zero();  // unit lower triangular below the diagonal
    Vector d, inv_d, x = b;
    for (int j = 0; j < n; ++j) {
      double dj = A(j, j);
      for (int k = 0; k < j; ++k) dj -= L(j, k) * L(j, k) * d(k);
      d(j) = dj;
      inv_d(j) = 1.0 / dj;
      for (int i = j + 1; i < n; ++i) {
        double v = A(i, j);
        for (int k = 0; k < j; ++k) v -= L(i, k) * L(j, k) * d(k);
        L(i, j) = v * inv_d(j);
      }
    }
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < i; ++k) x(i) -= L(i, k) * x(k);  // L y = b
    for (int i = 0; i < n; ++i) x(i) *= inv_d(i);          // D z = y
    for (int i = n - 1; i >= 0; --i)
      for (int k = i + 1; k < n; ++k) x(i) -= L(k, i) * x(k);  // Lᵀ x = z
    return x;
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
  // R ← R Rot(axis_u, θ). About a coordinate axis (every joint of the RCM arm) that is two columns
  // mixed by (cos θ, sin θ): 12 products instead of building the matrix and a 3×3 product.
  void rotate_about_joint_axis(Mat3& R, std::size_t u, double theta) const {
    const int a = coordinate_axis_[u];
    if (a < 0) {
      R = R * Eigen::AngleAxisd(theta, joints_[u].axis).toRotationMatrix();
      return;
    }
    const double c = std::cos(theta), s = std::sin(theta);
    // Rot about e_a maps e_b → c e_b + s e_c and e_c → −s e_b + c e_c, (a, b, c) cyclic.
    const int bi = (a + 1) % 3, ci = (a + 2) % 3;
    const Vec3 rb = R.col(bi), rc = R.col(ci);
    R.col(bi) = c * rb + s * rc;
    R.col(ci) = c * rc - s * rb;
  }
  std::array<ChainJoint, kN> joints_;
  std::array<ChainBody, kN> bodies_;
  Vec3 gravity_;
  std::array<bool, kN> fixed_identity_{};
  std::array<bool, kN> has_offset_{};
  std::array<int, kN> coordinate_axis_{};    // 0, 1, 2 for x, y, z; −1 for any other axis
  std::array<bool, kN> diagonal_inertia_{};  // the body's inertia is diagonal in its frame
  std::array<bool, kN> has_com_{};           // the body's COM is off its origin
  std::array<bool, kN> axisymmetric_inertia_{};  // diagonal with I_xx = I_yy
  std::array<int, kN> com_axis_{};           // the COM on this coordinate axis of the body; −1: not
  std::array<bool, kN> same_origin_{};       // body i's origin is always body i−1's (world's for 0)
  std::array<bool, kN> origin_at_base_{};    // body i's origin is always the world origin
};

}  // namespace comanip::sim
