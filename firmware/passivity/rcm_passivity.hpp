#pragma once
// The passivity gate for the firmware's parameter set of the 4-joint RCM arm: what the
// parameter-staging path calls (outside the interrupt) and what host_tools/comanip-passivity runs.
//
//   const auto rep = comanip::passivity::check_rcm<float>(params);        // board grid
//   if (rep.error)        → refuse: the set is malformed for the analysis (rep.error.what/joint)
//   if (!rep.passive())   → refuse: Y_u or Y_e not positive real (rep.surgeon / rep.organ say
//                           where and why)
//   rep.sampled_*         → warning only (sampling, delay, velocity-estimate lag, back-EMF)
//
// M(q) is the controller's model (arm/rcm_arm.hpp) plus the reflected rotor inertia N² J_r.
#include <array>
#include <cmath>

#include "firmware/arm/rcm_arm.hpp"
#include "firmware/law/law_params.hpp"
#include "firmware/passivity/passivity_check.hpp"
#include "firmware/passivity/reflected_inertia.hpp"

namespace comanip::passivity {

using RcmLawParams = law::LawParams<4, arm::RcmArmParams<float>>;

// The reference arm's joint ranges (rad ×3, m). M(q) of this structure depends on q2 and q4
// only (q1 turns everything about the fixed yaw axis; the bodies that q3 rolls are
// axisymmetric): tests/unit/passivity check that, which is why the board grid takes one point
// in q1 and q3 and the fine grid several.
template <class S>
WorkspaceGrid<4, S> rcm_workspace(const std::array<int, 4>& counts) {
  WorkspaceGrid<4, S> w;
  w.lo << S(-0.6), S(-0.3), S(-3.14159265358979323846), S(0.02);
  w.hi << S(0.6), S(0.9), S(3.14159265358979323846), S(0.2);
  w.count = counts;
  return w;
}

enum class GridPreset : unsigned char {
  // On the board, per parameter write: 1×5×1×3 = 15 configurations; 43 frequencies (6 a decade,
  // 0.01 to 1e5 rad/s); the sampled-data warning at the 4 corner configurations, on the same
  // frequencies up to Nyquist. See docs/passivity.md §6.
  kBoard,
  // Host cross-check: 3×13×5×7 = 1365 configurations, 24 a decade from 1e-3 to 1e6 rad/s.
  kFine,
};

template <class S>
CheckOptions<4, S> rcm_options(GridPreset preset) {
  CheckOptions<4, S> o;
  if (preset == GridPreset::kBoard) {
    o.workspace = rcm_workspace<S>({1, 5, 1, 3});
    o.frequencies = FrequencyGrid<S>{S(1e-2), S(1e5), 6};
    o.refine_iterations = 16;
    o.sampled_corners_only = true;   // the warning at the 4 corners of (q2, q4)
    o.exact_sweep_minimum = false;   // solve a sweep point only if it could be below the limits
  } else {
    o.workspace = rcm_workspace<S>({3, 13, 5, 7});
    o.frequencies = FrequencyGrid<S>{S(1e-3), S(1e6), 24};
    o.refine_iterations = 30;
  }
  return o;
}

// The firmware's diagonal gains as matrices; G's cutoff in rad/s.
template <int n, class S>
LoopGains<n, S> loop_gains(const law::Gains<n>& g) {
  LoopGains<n, S> l;
  l.beta = static_cast<S>(g.beta);
  l.kp.setZero();
  l.ki.setZero();
  l.damping.setZero();
  for (int j = 0; j < n; ++j) {
    const auto i = static_cast<std::size_t>(j);
    l.kp(j, j) = static_cast<S>(g.kp[i]);
    l.ki(j, j) = static_cast<S>(g.ki_per_s[i]);
    l.damping(j, j) = static_cast<S>(g.damping[i]);
    l.cutoff_rad_s(j) = S(6.28318530717958647692) * static_cast<S>(g.filter_cutoff_Hz[i]);
  }
  return l;
}

// The sampled-data model of the loop as comanip_law.hpp runs it: one period from sample to
// applied duty, the q̇ estimate's low-pass, and the motors' back-EMF cancelled through it.
template <int n, class S, class ArmParams>
SampledLoop<n, S> sampled_loop(const law::LawConfig<n, ArmParams>& c) {
  SampledLoop<n, S> sd;
  sd.period_s = S(1) / static_cast<S>(c.control_rate_Hz);
  sd.delay_periods = 1;
  sd.velocity_alpha =
      S(1) - std::exp(-S(6.28318530717958647692) * static_cast<S>(c.velocity_cutoff_Hz) * sd.period_s);
  sd.electrical_damping = electrical_damping<S>(c.motors);
  return sd;
}

// M(q) + diag(N² J_r).
template <class S>
class RcmInertia {
 public:
  explicit RcmInertia(const RcmLawParams& p)
      : arm_(arm::cast_params<S>(p.config.arm)), rotor_(reflected_rotor_inertia<S>(p.config.motors)) {}
  RealMatrix<4, S> operator()(const RealVector<4, S>& q) const {
    RealMatrix<4, S> M = arm_.inertia(q);
    M.diagonal() += rotor_;
    return M;
  }

 private:
  arm::RcmArm4<S> arm_;
  RealVector<4, S> rotor_;
};

template <class S>
Report<4, S> check_rcm(const RcmLawParams& p, const CheckOptions<4, S>& opt) {
  const LoopGains<4, S> g = loop_gains<4, S>(p.gains);
  const SampledLoop<4, S> sd = sampled_loop<4, S>(p.config);
  return check<4, S>(g, RcmInertia<S>(p), opt, &sd);
}

template <class S>
Report<4, S> check_rcm(const RcmLawParams& p, GridPreset preset = GridPreset::kBoard) {
  return check_rcm<S>(p, rcm_options<S>(preset));
}

}  // namespace comanip::passivity
