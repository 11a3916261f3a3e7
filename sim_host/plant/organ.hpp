#pragma once
// The organ: a tissue surface the instrument tip presses on (docs/simulation.md). Contact is along the
// surface normal only, and only while the tip is below the surface: lifting off loses contact and
// pressing again regains it. Two laws:
//   Kelvin–Voigt   F = k δ + λ δ̇                      (k in N/m, λ in N·s/m)
//   Hunt–Crossley  F = k δⁿ + λ δⁿ δ̇                   (k in N/mⁿ, λ in N·s/mⁿ⁺¹, n ≈ 1.5)
// with δ the indentation and δ̇ its rate; F is clamped at zero (tissue pushes, never pulls: a
// Kelvin–Voigt organ would otherwise "stick" during a fast release). Stiffness from 0 (free space)
// to 1e5 N/m (rigid).
//
// Tangentially the tissue holds the point where contact began (it deforms with the tip): a spring
// of `tangential_stiffness` to that anchor, with Coulomb slip when the tangential force would exceed
// μ times the normal one (the anchor is dragged along). Without it a lateral push would slide the
// tip for ever and no equilibrium would exist.
#include <Eigen/Core>
#include <cmath>

namespace comanip::sim {

// |v| > limit, the same answer as v.norm() > limit bit for bit, without the square root when
// |v|² is clearly below limit² (the common case: the tissue holds). The margin covers the
// roundings of both squares and of the square root: below it the rounded norm is below limit.
inline bool norm_exceeds(const Eigen::Vector3d& v, double limit) {
  if (v.squaredNorm() < (limit * limit) * (1.0 - 1e-14)) return false;
  return v.norm() > limit;
}

enum class ContactLaw { kKelvinVoigt, kHuntCrossley };

struct OrganParams {
  ContactLaw law = ContactLaw::kKelvinVoigt;
  double stiffness = 500.0;  // k: N/m (Kelvin–Voigt) or N/mⁿ (Hunt–Crossley)
  double damping = 2.0;      // λ: N·s/m or N·s/mⁿ⁺¹
  double exponent = 1.5;     // n of Hunt–Crossley
  Eigen::Vector3d surface_point_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d outward_normal = Eigen::Vector3d::UnitZ();  // unit; out of the tissue
  double tangential_stiffness = 0.0;  // N/m, to the contact's anchor point
  double friction_coefficient = 1.0;  // μ: slip beyond μ F_normal
  double lateral_damping = 0.0;       // N·s/m on the tangential velocity while in contact
};

struct OrganContact {
  Eigen::Vector3d force_on_instrument_N = Eigen::Vector3d::Zero();
  double indentation_m = 0.0;  // δ > 0 in contact
  bool in_contact = false;
};

// The contact force for the tip at `tip_m` moving at `tip_velocity`, given the tangential anchor
// (where contact began, possibly dragged by slip). Pure: the anchor is advanced by Organ below.
inline OrganContact organ_contact(const OrganParams& p, const Eigen::Vector3d& tip_m, const Eigen::Vector3d& tip_velocity,
                                  const Eigen::Vector3d* anchor_m = nullptr) {
  OrganContact c;
  const Eigen::Vector3d& n = p.outward_normal;
  const double delta = (p.surface_point_m - tip_m).dot(n);
  if (delta <= 0.0) return c;
  const double delta_rate = -tip_velocity.dot(n);
  double f = 0.0;
  if (p.law == ContactLaw::kKelvinVoigt) {
    f = p.stiffness * delta + p.damping * delta_rate;
  } else {
    const double dn = std::pow(delta, p.exponent);
    f = p.stiffness * dn + p.damping * dn * delta_rate;
  }
  f = std::fmax(f, 0.0);
  const Eigen::Vector3d v_t = tip_velocity - tip_velocity.dot(n) * n;
  Eigen::Vector3d f_t = -p.lateral_damping * v_t;
  if (anchor_m != nullptr && p.tangential_stiffness > 0.0) {
    const Eigen::Vector3d d = tip_m - *anchor_m;
    Eigen::Vector3d spring = -p.tangential_stiffness * (d - d.dot(n) * n);
    const double limit = p.friction_coefficient * f;
    if (norm_exceeds(spring, limit)) spring *= limit / spring.norm();
    f_t += spring;
  }
  c.force_on_instrument_N = f * n + f_t;
  c.indentation_m = delta;
  c.in_contact = true;
  return c;
}

// The organ with its contact state: the tangential anchor is set where contact begins, dragged
// along when the tip slips, and forgotten when contact is lost.
class Organ {
 public:
  explicit Organ(const OrganParams& p) : p_(p) {}
  OrganContact contact(const Eigen::Vector3d& tip_m, const Eigen::Vector3d& tip_velocity) const {
    return organ_contact(p_, tip_m, tip_velocity, has_anchor_ ? &anchor_ : nullptr);
  }
  // After an integration step at the new tip position.
  void advance(const Eigen::Vector3d& tip_m) {
    const Eigen::Vector3d& n = p_.outward_normal;
    const double delta = (p_.surface_point_m - tip_m).dot(n);
    if (delta <= 0.0) {
      has_anchor_ = false;
      return;
    }
    if (!has_anchor_) {
      anchor_ = tip_m;
      has_anchor_ = true;
      return;
    }
    if (p_.tangential_stiffness <= 0.0) return;
    const double f_n = p_.law == ContactLaw::kKelvinVoigt ? p_.stiffness * delta : p_.stiffness * std::pow(delta, p_.exponent);
    Eigen::Vector3d d = tip_m - anchor_;
    d -= d.dot(n) * n;
    const double max_stretch = p_.friction_coefficient * f_n / p_.tangential_stiffness;
    if (norm_exceeds(d, max_stretch)) anchor_ += d * (1.0 - max_stretch / d.norm());  // slip
  }
  OrganParams& params() { return p_; }
  const OrganParams& params() const { return p_; }

 private:
  OrganParams p_;
  Eigen::Vector3d anchor_ = Eigen::Vector3d::Zero();
  bool has_anchor_ = false;
};

}  // namespace comanip::sim
