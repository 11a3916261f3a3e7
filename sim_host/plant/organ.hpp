#pragma once
// The organ: a tissue surface the instrument tip presses on (DESIGN.md §5). Contact is along the
// surface normal only, and only while the tip is below the surface: lifting off loses contact and
// pressing again regains it. Two laws:
//   Kelvin–Voigt   F = k δ + λ δ̇                      (k in N/m, λ in N·s/m)
//   Hunt–Crossley  F = k δⁿ + λ δⁿ δ̇                   (k in N/mⁿ, λ in N·s/mⁿ⁺¹, n ≈ 1.5)
// with δ the indentation and δ̇ its rate; F is clamped at zero (tissue pushes, never pulls: a
// Kelvin–Voigt organ would otherwise "stick" during a fast release). Stiffness from 0 (free space)
// to 1e5 N/m (rigid).
#include <Eigen/Core>
#include <cmath>

namespace comanip::sim {

enum class ContactLaw { kKelvinVoigt, kHuntCrossley };

struct OrganParams {
  ContactLaw law = ContactLaw::kKelvinVoigt;
  double stiffness = 500.0;  // k: N/m (Kelvin–Voigt) or N/mⁿ (Hunt–Crossley)
  double damping = 2.0;      // λ: N·s/m or N·s/mⁿ⁺¹
  double exponent = 1.5;     // n of Hunt–Crossley
  Eigen::Vector3d surface_point_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d outward_normal = Eigen::Vector3d::UnitZ();  // unit; out of the tissue
  // Lateral drag of the tissue on the tip while in contact (N·s/m): tissue is not frictionless.
  double lateral_damping = 0.0;
};

struct OrganContact {
  Eigen::Vector3d force_on_instrument_N = Eigen::Vector3d::Zero();
  double indentation_m = 0.0;  // δ > 0 in contact
  bool in_contact = false;
};

inline OrganContact organ_contact(const OrganParams& p, const Eigen::Vector3d& tip_m, const Eigen::Vector3d& tip_velocity) {
  OrganContact c;
  const double delta = (p.surface_point_m - tip_m).dot(p.outward_normal);
  if (delta <= 0.0) return c;
  const double delta_rate = -tip_velocity.dot(p.outward_normal);
  double f = 0.0;
  if (p.law == ContactLaw::kKelvinVoigt) {
    f = p.stiffness * delta + p.damping * delta_rate;
  } else {
    const double dn = std::pow(delta, p.exponent);
    f = p.stiffness * dn + p.damping * dn * delta_rate;
  }
  f = std::fmax(f, 0.0);
  const Eigen::Vector3d lateral_v = tip_velocity - tip_velocity.dot(p.outward_normal) * p.outward_normal;
  c.force_on_instrument_N = f * p.outward_normal - p.lateral_damping * lateral_v;
  c.indentation_m = delta;
  c.in_contact = true;
  return c;
}

}  // namespace comanip::sim
