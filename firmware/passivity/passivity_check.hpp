#pragma once
// The passivity gate: for a gain set and an inertia M(q) over a grid of the workspace, decides
// whether Y_u (surgeon port) and Y_e (organ port) are positive real, with G(s) in the loop, and
// reports for each the worst normalised margin μ (admittance.hpp), where it occurs (ω, q, joint)
// and which condition binds. Optionally also the sampled-data margin (a warning, not the gate)
// and the 2n-port of both ports together (information: it is never passive, docs/passivity.md).
//
// Positive realness of Y = W⁻¹N (poles of Y_r and G in the open left half-plane since M, B ≻ 0,
// ω_c > 0; the only pole on the axis is the integrator's, at s = 0):
//   1. residue at s = 0, β B⁻¹K_i (Y_u) or B⁻¹K_i (Y_e), Hermitian PSD ⇔ K_i B = B K_i, K_i ⪰ 0;
//   2. Y_e only: M K_p = K_p M, else its Hermitian part has a term jω(M K′ − K′M) that makes it
//      indefinite as ω → ∞ (G removes this term from Y_u);
//   3. P(ω) ⪰ 0 for all ω > 0: the two limits (closed form) and a logarithmic sweep in between,
//      refined by golden-section search around the sweep's minimum.
// Every failure of 1 or 2 is reported as a margin of −∞ (the Hermitian part is unbounded below).
//
// Bounded work: the grid sizes are limited (kMax*), nothing allocates, nothing throws; the
// report's `work` counts what was evaluated. Runs outside the interrupt (docs/passivity.md §6:
// ≈ 2 M instructions for the reference set on the Cortex-M4F, stack ≈ 4.5 KB in float).
#include <array>
#include <cmath>
#include <limits>

#include "firmware/passivity/admittance.hpp"

namespace comanip::passivity {

inline constexpr int kMaxPointsPerJoint = 64;
inline constexpr int kMaxConfigurations = 4096;
inline constexpr int kMaxFrequencies = 512;
inline constexpr int kMaxRefineIterations = 64;
// Halvings of the bracket of a sampled-data crossing (a grid step of 10^(1/6) → 0.05 %).
inline constexpr int kCrossingHalvings = 10;

enum class InputErrorCode : unsigned char {
  kOk = 0,
  kNotFinite,
  kNotSymmetric,
  kNotPositiveDefinite,
  kOutOfRange,
  kBadGrid,
};

struct InputError {
  InputErrorCode code = InputErrorCode::kOk;
  const char* what = "";  // "beta", "kp", "ki", "damping", "filter_cutoff", "inertia", …
  int joint = -1;         // the joint (row) concerned, or −1
  explicit operator bool() const { return code != InputErrorCode::kOk; }
};

inline const char* describe(InputErrorCode c) {
  switch (c) {
    case InputErrorCode::kOk: return "ok";
    case InputErrorCode::kNotFinite: return "not a finite number";
    case InputErrorCode::kNotSymmetric: return "not symmetric";
    case InputErrorCode::kNotPositiveDefinite: return "not positive definite";
    case InputErrorCode::kOutOfRange: return "out of range";
    case InputErrorCode::kBadGrid: return "grid empty or beyond the bounded budget";
  }
  return "unknown";
}

enum class Condition : unsigned char {
  kNone = 0,
  kIntegratorResidue,    // residue at s = 0 not Hermitian PSD (K_i B ≠ B K_i, or K_i ⋡ 0)
  kHighFrequencyGrowth,  // Y_e: M K_p ≠ K_p M
  kLowFrequencyLimit,    // P(0⁺)
  kHighFrequencyLimit,   // P(∞)
  kInteriorFrequency,    // a minimum of the sweep at finite ω
  kAllFrequencies,       // P(ω) constant in ω (Y_e when the commutators vanish)
};

// What the binding condition is, as a formula (K′ = I + K_p, Ω_c = diag(ω_c)).
inline const char* describe(Condition c, Port p) {
  const bool u = p == Port::kSurgeon;
  switch (c) {
    case Condition::kNone: return "none";
    case Condition::kIntegratorResidue:
      return "integrator pole at s = 0: residue B^-1 Ki must be Hermitian PSD (Ki B = B Ki, Ki >= 0)";
    case Condition::kHighFrequencyGrowth:
      return "omega -> inf: M Kp != Kp M, Hermitian part grows like omega and is indefinite";
    case Condition::kLowFrequencyLimit:
      return u ? "omega -> 0+: (I + b K' - b Ki Wc^-1) B + B (..)' - b (Ki M + M Ki) >= 0"
               : "omega -> 0+: (I + Kp) B + B (I + Kp) - Ki M - M Ki >= 0";
    case Condition::kHighFrequencyLimit:
      return u ? "omega -> inf: 2B - b (K' Wc M + M Wc K') >= 0 (the lag of G against the inertia)"
               : "omega -> inf: (I + Kp) B + B (I + Kp) - Ki M - M Ki >= 0";
    case Condition::kInteriorFrequency:
      return "Hermitian part at a finite frequency (sweep minimum)";
    case Condition::kAllFrequencies:
      return u ? "Hermitian part constant in omega" : "every omega: (I + Kp) B + B (I + Kp) - Ki M - M Ki >= 0";
  }
  return "unknown";
}

template <int n, class S>
struct WorkspaceGrid {
  RealVector<n, S> lo = RealVector<n, S>::Zero();
  RealVector<n, S> hi = RealVector<n, S>::Zero();
  std::array<int, static_cast<std::size_t>(n)> count{};  // points per joint; 1 = the midpoint

  int configurations() const {
    long total = 1;
    for (const int c : count) total *= (c < 1 ? 0 : c);
    return total > kMaxConfigurations ? kMaxConfigurations + 1 : static_cast<int>(total);
  }
  S coordinate(int joint, int k) const {
    const auto j = static_cast<std::size_t>(joint);
    if (count[j] == 1) return S(0.5) * (lo(joint) + hi(joint));
    return lo(joint) + (hi(joint) - lo(joint)) * static_cast<S>(k) / static_cast<S>(count[j] - 1);
  }
  // True if every joint of configuration `index` is at an end of its range.
  bool corner(int index) const {
    for (int j = 0; j < n; ++j) {
      const int c = count[static_cast<std::size_t>(j)];
      const int k = index % c;
      if (k != 0 && k != c - 1) return false;
      index /= c;
    }
    return true;
  }
  // Configuration number `index` (mixed radix, joint 0 fastest).
  RealVector<n, S> point(int index) const {
    RealVector<n, S> q;
    for (int j = 0; j < n; ++j) {
      const int c = count[static_cast<std::size_t>(j)];
      q(j) = coordinate(j, index % c);
      index /= c;
    }
    return q;
  }
};

// ω_k = lo · 10^(k/per_decade), k = 0 … while ≤ hi.
template <class S>
struct FrequencyGrid {
  S lo_rad_s = S(1e-2);
  S hi_rad_s = S(1e5);
  int per_decade = 6;

  int count() const {
    if (!(lo_rad_s > S(0)) || !(hi_rad_s >= lo_rad_s) || per_decade < 1 || per_decade > 100) return 0;
    const S decades = std::log10(hi_rad_s / lo_rad_s);
    const S c = std::floor(decades * static_cast<S>(per_decade) + S(1e-3)) + S(1);
    return c > static_cast<S>(kMaxFrequencies) ? kMaxFrequencies + 1 : static_cast<int>(c);
  }
  S at(int k) const {
    return lo_rad_s * std::pow(S(10), static_cast<S>(k) / static_cast<S>(per_decade));
  }
};

template <int n, class S>
struct CheckOptions {
  WorkspaceGrid<n, S> workspace{};
  FrequencyGrid<S> frequencies{};
  bool sampled = true;    // also the sampled-data margin (needs a SampledLoop)
  // The sampled-data warning only at the grid's corner configurations (every joint at an end of
  // its range). P is affine in M there too, so μ is concave in M and its minimum over the hull of
  // the inertias lies at extreme ones; it is a warning, not the gate.
  bool sampled_corners_only = false;
  bool two_port = false;  // also the 2n-port (host: it costs 2n×2n eigenvalues)
  int refine_iterations = 16;
  // Report the exact minimum of the sweep even where it is above the closed-form limits (host).
  // Off, a sweep point is only solved if it could lie below both limits — the gate's answer is
  // the same, for less work (board).
  bool exact_sweep_minimum = true;
  // μ ≥ −tolerance counts as passive (μ = 0 is the lossless boundary).
  S tolerance = S(256) * std::numeric_limits<S>::epsilon();
};

template <int n, class S>
struct PortResult {
  bool passive = false;
  S margin = S(0);       // worst μ; −∞ for a failure of a structural condition
  S omega_rad_s = S(0);  // where: 0 for the ω → 0⁺ limit, +∞ for ω → ∞
  RealVector<n, S> q = RealVector<n, S>::Zero();
  int joint = -1;        // largest component of the least dissipative direction
  Condition binding = Condition::kNone;
  // The parts, each the worst over the grid (+∞ if not evaluated).
  S low_limit = std::numeric_limits<S>::infinity();
  S high_limit = std::numeric_limits<S>::infinity();
  S sweep_min = std::numeric_limits<S>::infinity();
  S sweep_omega_rad_s = S(0);
};

template <int n, class S>
struct SampledResult {
  bool evaluated = false;
  S margin = std::numeric_limits<S>::infinity();
  S omega_rad_s = S(0);
  RealVector<n, S> q = RealVector<n, S>::Zero();
  int joint = -1;
  // The lowest frequency, over the grid of q, at which μ first turns negative (Nyquist if never).
  S passive_below_rad_s = S(0);
  S nyquist_rad_s = S(0);
};

template <int n, class S>
struct TwoPortResult {
  bool evaluated = false;
  S margin = std::numeric_limits<S>::infinity();
  S omega_rad_s = S(0);
  RealVector<n, S> q = RealVector<n, S>::Zero();
};

struct WorkCount {
  long inertia = 0;         // M(q) evaluations
  long points = 0;          // n×n complex Hermitian matrices formed and bounded (Gershgorin)
  long hermitian = 0;       // … of which the smallest eigenvalue was solved
  long hermitian_2n = 0;    // 2n×2n (two-port)
  long real_symmetric = 0;  // n×n real symmetric (limits, residue)
};

template <int n, class S>
struct Report {
  InputError error{};
  PortResult<n, S> surgeon{};  // Y_u
  PortResult<n, S> organ{};    // Y_e
  SampledResult<n, S> sampled_surgeon{}, sampled_organ{};
  TwoPortResult<n, S> two_port{};
  WorkCount work{};
  bool passive() const { return !error && surgeon.passive && organ.passive; }
};

// ---- input checks ------------------------------------------------------------------------------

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

// ---- the check ---------------------------------------------------------------------------------

namespace detail {

template <int n, class S>
struct Tracker {
  S value = std::numeric_limits<S>::infinity();
  S omega = S(0);
  RealVector<n, S> q = RealVector<n, S>::Zero();
  RealMatrix<n, S> M = RealMatrix<n, S>::Identity();
  int k = -1;  // index in the frequency grid
  void offer(S v, S w, const RealVector<n, S>& qq, const RealMatrix<n, S>& MM, int kk) {
    if (v < value) {
      value = v;
      omega = w;
      q = qq;
      M = MM;
      k = kk;
    }
  }
};

// Golden-section search for the minimum of f over log ω ∈ [log a, log b].
template <class S, class F>
void golden_minimum(S a, S b, int iterations, F&& f, S* best_omega, S* best_value) {
  const S r = S(0.6180339887498949);
  S x0 = std::log(a), x3 = std::log(b);
  S x1 = x3 - r * (x3 - x0), x2 = x0 + r * (x3 - x0);
  S f1 = f(std::exp(x1)), f2 = f(std::exp(x2));
  for (int i = 0; i < iterations; ++i) {
    if (f1 < f2) {
      x3 = x2;
      x2 = x1;
      f2 = f1;
      x1 = x3 - r * (x3 - x0);
      f1 = f(std::exp(x1));
    } else {
      x0 = x1;
      x1 = x2;
      f1 = f2;
      x2 = x0 + r * (x3 - x0);
      f2 = f(std::exp(x2));
    }
  }
  const S xm = f1 < f2 ? x1 : x2;
  const S fm = f1 < f2 ? f1 : f2;
  if (fm < *best_value) {
    *best_value = fm;
    *best_omega = std::exp(xm);
  }
}

// Bisection in log ω for the first sign change of f (f(a) ≥ −tol, f(b) < −tol).
template <class S, class F>
S crossing(S a, S b, S tol, int iterations, F&& f) {
  S la = std::log(a), lb = std::log(b);
  for (int i = 0; i < iterations; ++i) {
    const S m = S(0.5) * (la + lb);
    if (f(std::exp(m)) < -tol)
      lb = m;
    else
      la = m;
  }
  return std::exp(la);
}

template <int n, class S>
bool is_diagonal(const RealMatrix<n, S>& a) {
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c)
      if (r != c && a(r, c) != S(0)) return false;
  return true;
}

template <int n, class S>
int dominant_row(const RealMatrix<n, S>& a) {
  int r = 0;
  a.rowwise().norm().maxCoeff(&r);
  return r;
}

}  // namespace detail

template <int n, class S, class InertiaFn>
Report<n, S> check(const LoopGains<n, S>& g, InertiaFn&& inertia, const CheckOptions<n, S>& opt,
                   const SampledLoop<n, S>* sampled = nullptr) {
  using detail::Tracker;
  const S inf = std::numeric_limits<S>::infinity();
  const S eps = std::numeric_limits<S>::epsilon();
  Report<n, S> rep;
  if ((rep.error = validate(g))) return rep;
  if ((rep.error = validate(opt))) return rep;
  const bool do_sampled = opt.sampled && sampled != nullptr;
  if (do_sampled && (rep.error = validate(*sampled))) return rep;

  const Normaliser<n, S> norm(g.damping);
  const S flat_tol = S(16) * std::sqrt(eps);
  const int configs = opt.workspace.configurations();
  const int freqs = opt.frequencies.count();

  // 1. The integrator's residue (independent of q): K_i B = B K_i and K_i ⪰ 0 (B ≻ 0).
  const RealMatrix<n, S> comm_ki = g.ki * g.damping - g.damping * g.ki;
  const S ki_scale = detail::max_abs<n, S>(g.ki) * detail::max_abs<n, S>(g.damping);
  bool residue_ok = detail::max_abs<n, S>(comm_ki) <= S(64) * eps * ki_scale;
  int residue_joint = residue_ok ? -1 : detail::dominant_row<n, S>(comm_ki);
  if (residue_ok && ki_scale > S(0)) {
    int j = -1;
    const S lam = min_eigenvalue(norm.apply(g.ki), &j);
    ++rep.work.real_symmetric;
    const S scale = detail::max_abs<n, S>(norm.apply(g.ki));
    if (lam < -S(64) * eps * scale) {
      residue_ok = false;
      residue_joint = j;
    }
  }

  // 2. Y_e's high-frequency commutator M K_p − K_p M, worst over q (relative size).
  S growth_worst = S(0);
  RealVector<n, S> growth_q = RealVector<n, S>::Zero();
  int growth_joint = -1;

  Tracker<n, S> lf_u, hf_u, lf_e, sw_u, sw_e, sd_u, sd_e, tp;
  S cross_u = inf, cross_e = inf;
  const S nyquist = do_sampled ? S(3.14159265358979323846) / sampled->period_s : S(0);

  // 3. The sweeps. Configurations go in blocks, so that what depends on ω only (E, the sampled
  // model's hold and velocity terms) is computed once per frequency and block. Every Hermitian
  // matrix is first bounded below (Gershgorin); its eigenvalue is solved only if it could lower
  // the worst margin found so far or, in the sampled sweep, be negative where no crossing is
  // known yet — which leaves the result exactly what solving them all gives.
  const bool diagonal_gains = detail::is_diagonal<n, S>(g.kp) && detail::is_diagonal<n, S>(g.ki);
  const bool fast = diagonal_gains && detail::is_diagonal<n, S>(g.damping);
  RealVector<n, S> h;  // 1/√(2B_ii) for the fast path
  for (int i = 0; i < n; ++i) h(i) = S(1) / std::sqrt(S(2) * g.damping(i, i));
  constexpr int kBlock = 8;  // configurations per block (stack: 8 inertias)
  std::array<RealMatrix<n, S>, kBlock> Ms;
  std::array<RealVector<n, S>, kBlock> qs;
  std::array<bool, kBlock> crossed_u{}, crossed_e{};
  // μ if it is below `needed` (*solved = true), else a value ≥ needed.
  auto solve = [&](const ComplexMatrix<n, S>& Q, S needed, bool* solved) {
    ++rep.work.points;
    const S lb = hermitian_eigenvalue_lower_bound(Q);
    *solved = false;
    if (!(lb < needed)) return lb;
    ++rep.work.hermitian;
    const S mu = min_hermitian_eigenvalue(Q, needed);
    *solved = mu < needed;
    return mu;
  };
  using CVec = Eigen::Matrix<std::complex<S>, n, 1>;
  // The point (M, ω) of a port. Fast path: from W's diagonal only; else from W.
  auto evaluate_fast = [&](const RealMatrix<n, S>& M, S w, const CVec& wdiag, const ComplexMatrix<n, S>& E,
                           S needed, bool* solved) {
    return solve(normalised_part_diagonal<n, S>(M, w, wdiag, E, h), needed, solved);
  };
  auto evaluate_full = [&](const ComplexMatrix<n, S>& W, const ComplexMatrix<n, S>& E, S needed, bool* solved) {
    return solve(norm.apply(hermitian_part<n, S>(W, E, diagonal_gains)), needed, solved);
  };
  auto continuous_point = [&](const RealMatrix<n, S>& M, S w, const ComplexMatrix<n, S>& E, S needed, bool* solved) {
    if (fast) {
      CVec d;
      for (int i = 0; i < n; ++i) d(i) = std::complex<S>(g.damping(i, i), w * M(i, i));
      return evaluate_fast(M, w, d, E, needed, solved);
    }
    return evaluate_full(continuous_w<n, S>(M, g.damping, w), E, needed, solved);
  };
  auto sampled_point = [&](const RealMatrix<n, S>& M, const SampledFrequency<n, S>& f, const ComplexMatrix<n, S>& E,
                           S needed, bool* solved) {
    if (fast) {
      CVec d;
      for (int i = 0; i < n; ++i) {
        const S be = sampled->electrical_damping(i);
        d(i) = std::complex<S>(be, f.omega * M(i, i)) + f.hold_velocity * (g.damping(i, i) - be);
      }
      return evaluate_fast(M, f.omega, d, E, needed, solved);
    }
    return evaluate_full(sampled_w<n, S>(M, g.damping, *sampled, f), E, needed, solved);
  };

  // Y_e's Hermitian part is constant in ω once K_i B = B K_i and M K_p = K_p M (it is then
  // R_e = (I+K_p)B + B(I+K_p) − K_iM − MK_i exactly): no sweep needed. Known only after the
  // grid (M varies), so the sweep runs until a commutator shows up.
  bool organ_flat = residue_ok;
  // What a sweep point must be below to be solved: the worst so far, and unless the exact sweep
  // minimum is wanted, also below both limits (less a slack, so a tie stays with the limit).
  auto seed = [&](const Tracker<n, S>& t, const Tracker<n, S>& lf, const Tracker<n, S>& hf) {
    if (opt.exact_sweep_minimum || !residue_ok) return t.value;
    const S lim = lf.value < hf.value ? lf.value : hf.value;
    const S cut = lim - flat_tol * std::fmax(S(1), std::fabs(lim));
    return cut < t.value ? cut : t.value;
  };

  for (int c0 = 0; c0 < configs; c0 += kBlock) {
    const int nb = configs - c0 < kBlock ? configs - c0 : kBlock;
    for (int b = 0; b < nb; ++b) {
      const auto ub = static_cast<std::size_t>(b);
      const RealVector<n, S> q = opt.workspace.point(c0 + b);
      RealMatrix<n, S> M = inertia(q);
      ++rep.work.inertia;
      if (const InputError e = condition_inertia<n, S>(M)) {
        rep.error = e;
        return rep;
      }
      qs[ub] = q;
      Ms[ub] = M;
      crossed_u[ub] = false;
      crossed_e[ub] = false;
      const RealMatrix<n, S> comm = M * g.kp - g.kp * M;
      const S scale = detail::max_abs<n, S>(M) * detail::max_abs<n, S>(g.kp);
      const S rel = scale > S(0) ? detail::max_abs<n, S>(comm) / scale : S(0);
      if (rel > S(64) * eps && rel > growth_worst) {
        growth_worst = rel;
        growth_q = q;
        growth_joint = detail::dominant_row<n, S>(comm);
      }
      if (growth_joint >= 0) organ_flat = false;
      if (residue_ok) {
        lf_u.offer(min_eigenvalue(norm.apply(low_frequency_limit(Port::kSurgeon, g, M))), S(0), q, M, -1);
        hf_u.offer(min_eigenvalue(norm.apply(high_frequency_limit(Port::kSurgeon, g, M))), inf, q, M, -1);
        lf_e.offer(min_eigenvalue(norm.apply(low_frequency_limit(Port::kOrgan, g, M))), S(0), q, M, -1);
        rep.work.real_symmetric += 3;
      }
    }
    for (int k = 0; k < freqs; ++k) {
      const S w = opt.frequencies.at(k);
      const ComplexMatrix<n, S> Eu = continuous_e<n, S>(Port::kSurgeon, g, w);
      const ComplexMatrix<n, S> Ee = continuous_e<n, S>(Port::kOrgan, g, w);
      for (int b = 0; b < nb; ++b) {
        const auto ub = static_cast<std::size_t>(b);
        bool solved = false;
        const S mu = continuous_point(Ms[ub], w, Eu, seed(sw_u, lf_u, hf_u), &solved);
        if (solved) sw_u.offer(mu, w, qs[ub], Ms[ub], k);
        if (!organ_flat) {
          const S me = continuous_point(Ms[ub], w, Ee, seed(sw_e, lf_e, lf_e), &solved);
          if (solved) sw_e.offer(me, w, qs[ub], Ms[ub], k);
        }
        if (opt.two_port) {
          tp.offer(two_port_margin(g, norm, Ms[ub], w), w, qs[ub], Ms[ub], k);
          ++rep.work.hermitian_2n;
        }
      }
    }
    if (do_sampled) {
      // The same grid up to the Nyquist frequency, then the Nyquist frequency itself.
      S prev_w = S(0);
      for (int k = 0; k <= freqs; ++k) {
        S w = k < freqs ? opt.frequencies.at(k) : nyquist;
        if (w > nyquist) w = nyquist;
        if (!(w > prev_w)) break;
        const SampledFrequency<n, S> f = sampled_frequency<n, S>(g, *sampled, w);
        for (int b = 0; b < nb; ++b) {
          const auto ub = static_cast<std::size_t>(b);
          if (opt.sampled_corners_only && !opt.workspace.corner(c0 + b)) continue;
          auto one = [&](Port port, const ComplexMatrix<n, S>& E, Tracker<n, S>& t, bool& crossed, S& cross) {
            const S needed = crossed ? t.value : std::fmax(t.value, -opt.tolerance);
            bool solved = false;
            const S m = sampled_point(Ms[ub], f, E, needed, &solved);
            if (!solved) return;
            t.offer(m, w, qs[ub], Ms[ub], k);
            if (crossed || !(m < -opt.tolerance)) return;
            crossed = true;
            // The crossing lies in (prev_w, w]: bisect only if that can lower the best one.
            if (!(prev_w < cross)) return;
            S at = w;
            if (prev_w > S(0)) {
              at = detail::crossing(prev_w, w, opt.tolerance, kCrossingHalvings, [&](S x) {
                const SampledFrequency<n, S> fx = sampled_frequency<n, S>(g, *sampled, x);
                bool s2 = false;
                return sampled_point(Ms[ub], fx, port == Port::kSurgeon ? fx.e_surgeon : fx.e_organ, -opt.tolerance, &s2);
              });
            }
            if (at < cross) cross = at;
          };
          one(Port::kSurgeon, f.e_surgeon, sd_u, crossed_u[ub], cross_u);
          one(Port::kOrgan, f.e_organ, sd_e, crossed_e[ub], cross_e);
        }
        prev_w = w;
      }
    }
  }

  // 4. Refine the interior minima of the sweeps (golden section between the grid neighbours;
  // the sampled sweeps end at the Nyquist frequency).
  auto refine = [&](Tracker<n, S>& t, S top, auto&& eval) {
    if (t.k <= 0 || !(t.omega < top) || opt.refine_iterations == 0) return;
    if (t.k >= freqs - 1 && !(top < inf)) return;
    const S a = opt.frequencies.at(t.k - 1);
    S b = t.k + 1 < freqs ? opt.frequencies.at(t.k + 1) : top;
    if (b > top) b = top;
    detail::golden_minimum(a, b, opt.refine_iterations, eval, &t.omega, &t.value);
  };
  refine(sw_u, inf, [&](S w) {
    ++rep.work.points;
    ++rep.work.hermitian;
    return continuous_margin(Port::kSurgeon, g, norm, sw_u.M, w);
  });
  refine(sw_e, inf, [&](S w) {
    ++rep.work.points;
    ++rep.work.hermitian;
    return continuous_margin(Port::kOrgan, g, norm, sw_e.M, w);
  });
  if (do_sampled) {
    refine(sd_u, nyquist, [&](S w) {
      ++rep.work.points;
      ++rep.work.hermitian;
      return sampled_margin(Port::kSurgeon, g, *sampled, norm, sd_u.M, w);
    });
    refine(sd_e, nyquist, [&](S w) {
      ++rep.work.points;
      ++rep.work.hermitian;
      return sampled_margin(Port::kOrgan, g, *sampled, norm, sd_e.M, w);
    });
  }

  // 5. Verdicts.
  auto assemble = [&](Port port, PortResult<n, S>& r, const Tracker<n, S>& lf, const Tracker<n, S>& hf,
                      const Tracker<n, S>& sw) {
    r.low_limit = lf.value;
    r.high_limit = hf.value;
    r.sweep_min = sw.value;
    r.sweep_omega_rad_s = sw.omega;
    if (!residue_ok) {
      r.passive = false;
      r.margin = -inf;
      r.omega_rad_s = S(0);
      r.q = opt.workspace.point(0);
      r.joint = residue_joint;
      r.binding = Condition::kIntegratorResidue;
      return;
    }
    if (port == Port::kOrgan && growth_joint >= 0) {
      r.passive = false;
      r.margin = -inf;
      r.omega_rad_s = inf;
      r.q = growth_q;
      r.joint = growth_joint;
      r.binding = Condition::kHighFrequencyGrowth;
      return;
    }
    const S lim = lf.value < hf.value ? lf.value : hf.value;
    const S m = lim < sw.value ? lim : sw.value;
    const S slack = flat_tol * std::fmax(S(1), std::fabs(m));
    r.margin = m;
    r.passive = m >= -opt.tolerance;
    int joint = -1;
    if (port == Port::kOrgan && organ_flat) {
      // P_e constant in ω (the sweep was skipped): every frequency binds alike.
      r.binding = Condition::kAllFrequencies;
      r.margin = lf.value;
      r.passive = lf.value >= -opt.tolerance;
      r.omega_rad_s = lf.omega;
      r.q = lf.q;
      r.sweep_min = lf.value;
      r.sweep_omega_rad_s = opt.frequencies.at(0);
      min_eigenvalue(norm.apply(low_frequency_limit(port, g, lf.M)), &joint);
    } else if (sw.value < lim - slack) {
      r.binding = Condition::kInteriorFrequency;
      r.omega_rad_s = sw.omega;
      r.q = sw.q;
      const ComplexMatrix<n, S> P =
          hermitian_part<n, S>(continuous_w<n, S>(sw.M, g.damping, sw.omega), continuous_e<n, S>(port, g, sw.omega));
      min_eigenvalue(norm.apply(P), &joint);
      ++rep.work.points;
      ++rep.work.hermitian;
    } else if (lf.value <= hf.value) {
      r.binding = Condition::kLowFrequencyLimit;
      r.omega_rad_s = S(0);
      r.q = lf.q;
      min_eigenvalue(norm.apply(low_frequency_limit(port, g, lf.M)), &joint);
    } else {
      r.binding = Condition::kHighFrequencyLimit;
      r.omega_rad_s = inf;
      r.q = hf.q;
      min_eigenvalue(norm.apply(high_frequency_limit(port, g, hf.M)), &joint);
    }
    ++rep.work.real_symmetric;
    r.joint = joint;
  };
  assemble(Port::kSurgeon, rep.surgeon, lf_u, hf_u, sw_u);
  assemble(Port::kOrgan, rep.organ, lf_e, lf_e, sw_e);

  if (do_sampled) {
    auto fill = [&](Port port, SampledResult<n, S>& r, const Tracker<n, S>& t, S cross) {
      // Negative only at the refined minimum, between grid points: its crossing lies between the
      // lower grid neighbour (non-negative) and it.
      if (t.value < -opt.tolerance && !(cross < t.omega) && t.k >= 1) {
        const S a = opt.frequencies.at(t.k - 1);
        if (a < t.omega) {
          cross = detail::crossing(a, t.omega, opt.tolerance, kCrossingHalvings, [&](S x) {
            ++rep.work.points;
            ++rep.work.hermitian;
            return sampled_margin(port, g, *sampled, norm, t.M, x);
          });
        }
      }
      r.evaluated = true;
      r.margin = t.value;
      r.omega_rad_s = t.omega;
      r.q = t.q;
      r.nyquist_rad_s = nyquist;
      r.passive_below_rad_s = cross < nyquist ? cross : nyquist;
      int joint = -1;
      sampled_margin(port, g, *sampled, norm, t.M, t.omega, &joint);
      ++rep.work.points;
      ++rep.work.hermitian;
      r.joint = joint;
    };
    fill(Port::kSurgeon, rep.sampled_surgeon, sd_u, cross_u);
    fill(Port::kOrgan, rep.sampled_organ, sd_e, cross_e);
  }
  if (opt.two_port) {
    rep.two_port.evaluated = true;
    rep.two_port.margin = tp.value;
    rep.two_port.omega_rad_s = tp.omega;
    rep.two_port.q = tp.q;
  }
  return rep;
}

}  // namespace comanip::passivity
