#pragma once
// What the passivity gate takes as input (passivity_check.hpp), and what it refuses before any
// analysis: NaN, a non-symmetric matrix, B or M(q) not positive definite, β ∉ (0, 1], a grid
// beyond the bounded budget. An error names the field (`what`) and the joint (row) concerned.
#include <cmath>
#include <limits>

#include "firmware/passivity/admittance.hpp"
#include "firmware/passivity/check_report.hpp"

namespace comanip::passivity {

namespace detail {

template <class Mat>
bool all_finite(const Mat& a) {
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!std::isfinite(a.data()[i])) return false;
  return true;
}

template <int n, class S>
S max_abs(const RealMatrix<n, S>& a) {
  return a.cwiseAbs().maxCoeff();
}

// First row where a is not symmetric (relative to its largest entry), or −1.
template <int n, class S>
int asymmetric_row(const RealMatrix<n, S>& a, S rel) {
  const S tol = rel * max_abs<n, S>(a);
  for (int r = 0; r < n; ++r)
    for (int c = r + 1; c < n; ++c)
      if (std::fabs(a(r, c) - a(c, r)) > tol) return r;
  return -1;
}

template <int n, class S>
bool positive_definite(const RealMatrix<n, S>& a) {
  RealMatrix<n, S> L;
  return cholesky<n, S>(a, &L);
}

template <int n, class S>
S symmetry_tolerance() {
  return S(64) * std::sqrt(std::numeric_limits<S>::epsilon());
}

template <int n, class S>
InputError check_symmetric(const RealMatrix<n, S>& a, const char* what) {
  if (!all_finite(a)) return {InputErrorCode::kNotFinite, what, -1};
  const int r = asymmetric_row<n, S>(a, S(64) * std::numeric_limits<S>::epsilon());
  if (r >= 0) return {InputErrorCode::kNotSymmetric, what, r};
  return {};
}


template <int n, class S>
bool is_diagonal(const RealMatrix<n, S>& a) {
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c)
      if (r != c && a(r, c) != S(0)) return false;
  return true;
}

// The row of a with the largest norm (the joint a commutator or residue failure is reported on).
template <int n, class S>
int dominant_row(const RealMatrix<n, S>& a) {
  int r = 0;
  a.rowwise().norm().maxCoeff(&r);
  return r;
}

}  // namespace detail

// Structure, not tuning: NaN, a non-symmetric matrix, B not positive definite, β ∉ (0, 1], a
// non-positive cutoff. (Ranges of the tunable values are the law's GainSpec checks; a negative
// K_p or K_i is analysed and found not passive, not refused here.)
template <int n, class S>
InputError validate(const LoopGains<n, S>& g) {
  if (!std::isfinite(g.beta)) return {InputErrorCode::kNotFinite, "beta", -1};
  if (!(g.beta > S(0)) || g.beta > S(1)) return {InputErrorCode::kOutOfRange, "beta", -1};
  if (const InputError e = detail::check_symmetric<n, S>(g.kp, "kp")) return e;
  if (const InputError e = detail::check_symmetric<n, S>(g.ki, "ki")) return e;
  if (const InputError e = detail::check_symmetric<n, S>(g.damping, "damping")) return e;
  for (int i = 0; i < n; ++i)
    if (!(g.damping(i, i) > S(0))) return {InputErrorCode::kNotPositiveDefinite, "damping", i};
  if (!detail::positive_definite<n, S>(g.damping))
    return {InputErrorCode::kNotPositiveDefinite, "damping", -1};
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(g.cutoff_rad_s(i))) return {InputErrorCode::kNotFinite, "filter_cutoff", i};
    if (!(g.cutoff_rad_s(i) > S(0))) return {InputErrorCode::kOutOfRange, "filter_cutoff", i};
  }
  return {};
}

template <int n, class S>
InputError validate(const SampledLoop<n, S>& sd) {
  if (!std::isfinite(sd.period_s)) return {InputErrorCode::kNotFinite, "period", -1};
  if (!(sd.period_s > S(0)) || sd.period_s > S(0.1)) return {InputErrorCode::kOutOfRange, "period", -1};
  if (sd.delay_periods < 0 || sd.delay_periods > 4) return {InputErrorCode::kOutOfRange, "delay_periods", -1};
  if (!std::isfinite(sd.velocity_alpha)) return {InputErrorCode::kNotFinite, "velocity_alpha", -1};
  if (!(sd.velocity_alpha > S(0)) || sd.velocity_alpha > S(1))
    return {InputErrorCode::kOutOfRange, "velocity_alpha", -1};
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(sd.electrical_damping(i))) return {InputErrorCode::kNotFinite, "electrical_damping", i};
    if (sd.electrical_damping(i) < S(0)) return {InputErrorCode::kOutOfRange, "electrical_damping", i};
  }
  return {};
}

template <int n, class S>
InputError validate(const CheckOptions<n, S>& o) {
  for (int j = 0; j < n; ++j) {
    const int c = o.workspace.count[static_cast<std::size_t>(j)];
    if (c < 1 || c > kMaxPointsPerJoint) return {InputErrorCode::kBadGrid, "workspace", j};
    if (!std::isfinite(o.workspace.lo(j)) || !std::isfinite(o.workspace.hi(j)) ||
        o.workspace.hi(j) < o.workspace.lo(j))
      return {InputErrorCode::kBadGrid, "workspace", j};
  }
  if (o.workspace.configurations() > kMaxConfigurations) return {InputErrorCode::kBadGrid, "workspace", -1};
  const int f = o.frequencies.count();
  if (f < 2 || f > kMaxFrequencies) return {InputErrorCode::kBadGrid, "frequencies", -1};
  if (o.refine_iterations < 0 || o.refine_iterations > kMaxRefineIterations)
    return {InputErrorCode::kBadGrid, "refine_iterations", -1};
  if (!(o.tolerance >= S(0)) || !std::isfinite(o.tolerance)) return {InputErrorCode::kOutOfRange, "tolerance", -1};
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const S e = o.inertia_error(r, c);
      if (!std::isfinite(e)) return {InputErrorCode::kNotFinite, "inertia_error", r};
      if (e < S(0) || e != o.inertia_error(c, r)) return {InputErrorCode::kOutOfRange, "inertia_error", r};
    }
  return {};
}

// M(q) as the analysis needs it: finite, symmetric (to rounding; then symmetrised), ≻ 0.
template <int n, class S>
InputError condition_inertia(RealMatrix<n, S>& M) {
  if (!detail::all_finite(M)) return {InputErrorCode::kNotFinite, "inertia", -1};
  const int r = detail::asymmetric_row<n, S>(M, detail::symmetry_tolerance<n, S>());
  if (r >= 0) return {InputErrorCode::kNotSymmetric, "inertia", r};
  M = S(0.5) * (M + M.transpose()).eval();
  if (!detail::positive_definite<n, S>(M)) return {InputErrorCode::kNotPositiveDefinite, "inertia", -1};
  return {};
}

}  // namespace comanip::passivity
