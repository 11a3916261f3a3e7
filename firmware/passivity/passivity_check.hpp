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
// Between the grid's configurations M is bounded by CheckOptions::inertia_error: the verdict is
// taken on `margin_bound`, a lower bound of μ over the whole workspace (docs/passivity.md §3.5).
//
// Bounded work: the grid sizes are limited (kMax*), nothing allocates, nothing throws; the
// report's `work` counts what was evaluated. Runs outside the interrupt (docs/passivity.md §6, on
// the Cortex-M4F in float: 0.69 M instructions for the reference set, ≤ 3.2 M with every point
// solved by the general eigenvalue routine; stack ≈ 5 KB below the caller).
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

  // Through log and exp, not log10 and pow: the same values to a few ulp (the count's 1e-3 of a
  // step absorbs them), and the board's gate then links neither powf nor log10f (≈2.4 KB), which
  // nothing else on the board uses; logf and expf it needs anyway.
  static constexpr S kLn10 = S(2.30258509299404568402);
  int count() const {
    if (!(lo_rad_s > S(0)) || !(hi_rad_s >= lo_rad_s) || per_decade < 1 || per_decade > 100) return 0;
    const S decades = std::log(hi_rad_s / lo_rad_s) / kLn10;
    const S c = std::floor(decades * static_cast<S>(per_decade) + S(1e-3)) + S(1);
    return c > static_cast<S>(kMaxFrequencies) ? kMaxFrequencies + 1 : static_cast<int>(c);
  }
  S at(int k) const {
    return lo_rad_s * std::exp(kLn10 * static_cast<S>(k) / static_cast<S>(per_decade));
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
  // Report the exact minimum of the sweep even where it is above the closed-form limits, and the
  // sweeps that cannot change a verdict (Y_e's once a structural condition fails it) (host).
  // Off, a sweep point is only solved by the general eigenvalue routine if it could lie below both
  // limits, and those sweeps are skipped — the gate's answer is the same, for less work (board).
  bool exact_sweep_minimum = true;
  // Entrywise bound on |M(q) − M̂(q)| over the workspace, where M̂(q) is a convex combination of
  // the inertias at the grid configurations around q (its cell's corners). The check subtracts
  // what such an error can do to the Hermitian part (Weyl: ‖ΔQ‖₂) from the margin found on the
  // grid, which gives `margin_bound`, a lower bound of μ over the whole workspace (at the
  // frequencies checked); the verdict is taken on it. Zero (default): the grid's configurations
  // are taken as the workspace (a constant M, or a caller who accepts grid-point results).
  // rcm_options() derives it from the arm's closed-form M(q) (docs/passivity.md §3.5).
  RealMatrix<n, S> inertia_error = RealMatrix<n, S>::Zero();
  // Skip a point's eigenvalue when a lower bound (Gershgorin) shows it cannot change the result
  // (the same verdicts, margins and places: ShortcutsDoNotChangeTheResult). Off: every point is
  // solved, the worst case of the work (what board/qemu_netduinoplus2's benchmark measures).
  bool prune = true;
  // μ ≥ −tolerance counts as passive (μ = 0 is the lossless boundary).
  S tolerance = S(256) * std::numeric_limits<S>::epsilon();
};

template <int n, class S>
struct PortResult {
  bool passive = false;  // margin_bound ≥ −tolerance and no structural failure
  S margin = S(0);       // worst μ on the grid; −∞ for a failure of a structural condition
  // A lower bound of μ over the whole workspace: margin less what M can do between the grid's
  // configurations (CheckOptions::inertia_error); equal to margin when that is zero.
  S margin_bound = S(0);
  // Y_e with M K_p ≠ K_p M: the lowest frequency, over the grid, above which its Hermitian part
  // R_e + jω(M K_p − K_p M) is indefinite (0 if R_e itself is not PSD); +∞ otherwise.
  S growth_onset_rad_s = std::numeric_limits<S>::infinity();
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
  long hermitian = 0;       // … of which the smallest eigenvalue was solved by the general routine
  long closed_form = 0;     // … or in closed form (M couples the joints in pairs at most)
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

// ---- the check ---------------------------------------------------------------------------------

namespace detail {

template <class S>
struct Tracker {
  S value = std::numeric_limits<S>::infinity();  // the worst μ at the grid's configurations
  S bound = std::numeric_limits<S>::infinity();  // the worst μ − δ (δ: what M does between them)
  S omega = S(0);
  int config = 0;  // where (index in the workspace grid; M is evaluated again when needed)
  int k = -1;      // index in the frequency grid
  bool nan = false;  // a point gave NaN (overflow): the port is then not passive
  void offer(S v, S delta, S w, int c, int kk) {
    if (!(v == v)) nan = true;
    if (v - delta < bound) bound = v - delta;
    if (v < value) {
      value = v;
      omega = w;
      config = c;
      k = kk;
    }
  }
};

// Golden-section search for the minimum of f over log ω ∈ [log a, log b]. f returns μ and sets
// the δ of that frequency; the tracker takes the best point.
template <class S, class F>
void golden_minimum(S a, S b, int iterations, F&& f, S* best_omega, S* best_value, S* best_bound) {
  const S r = S(0.6180339887498949);
  S x0 = std::log(a), x3 = std::log(b);
  S x1 = x3 - r * (x3 - x0), x2 = x0 + r * (x3 - x0);
  S d1 = S(0), d2 = S(0);
  S f1 = f(std::exp(x1), &d1), f2 = f(std::exp(x2), &d2);
  auto keep = [&](S x, S fx, S dx) {
    if (fx - dx < *best_bound) *best_bound = fx - dx;
    if (fx < *best_value) {
      *best_value = fx;
      *best_omega = std::exp(x);
    }
  };
  keep(x1, f1, d1);
  keep(x2, f2, d2);
  for (int i = 0; i < iterations; ++i) {
    if (f1 < f2) {
      x3 = x2;
      x2 = x1;
      f2 = f1;
      x1 = x3 - r * (x3 - x0);
      f1 = f(std::exp(x1), &d1);
      keep(x1, f1, d1);
    } else {
      x0 = x1;
      x1 = x2;
      f1 = f2;
      x2 = x0 + r * (x3 - x0);
      f2 = f(std::exp(x2), &d2);
      keep(x2, f2, d2);
    }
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

template <int n, class S>
S frobenius(const ComplexMatrix<n, S>& a) {
  S x = S(0);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) x += abs2_of(a(r, c));
  return std::sqrt(x);
}

// ---- the firmware's case: K_p, K_i, B diagonal --------------------------------------------------
//
// Then E = diag(E_i), W = diag(w_i) + jω offdiag(M) with w_i = w̄_i + jωM_ii (w̄_i = B_i, or the
// sampled model's b_e + H D_v (B_i − b_e)), and the normalised Hermitian part Q = ½L⁻¹PL⁻ᵀ
// (normalised_part_diagonal) is affine in M entry by entry, with N_i = 1 + E_i, h_i = 1/√(2B_i):
//   Q_ii = a_i + b_i M_ii,   a_i = 2h_i² Re(conj(N_i) w̄_i),   b_i = 2h_i² ω Im N_i
//   Q_ij = c_ij M_ij,        c_ij = h_i h_j jω (conj(N_j) − N_i)                      (i ≠ j)
// The coefficients depend on the frequency only (computed once per frequency, for every
// configuration), and so does the worst change of Q that an error |ΔM_ij| ≤ e_ij can cause:
//   ‖ΔQ‖₂ ≤ δ = max_i (|b_i| e_ii + Σ_j≠i |c_ij| e_ij)       (ΔQ Hermitian: row sums bound ‖·‖₂).
// The limits ω → 0⁺, ∞ have the same form (their coefficients below, the limits of these).

// Index of the pair (i, j), i > j, in the strictly lower triangle, row by row.
constexpr int pair_index(int i, int j) { return i * (i - 1) / 2 + j; }

// Plain arrays, not std::complex (whose constructor zeroes): these are built a few thousand times.
template <int n, class S>
struct Affine {
  static constexpr std::size_t kPairs = static_cast<std::size_t>(n * (n - 1) / 2 > 0 ? n * (n - 1) / 2 : 1);
  RealVector<n, S> a, b;
  std::array<S, kPairs> c_re, c_im;  // c_ij, i > j
  S delta = S(0);
  std::complex<S> at(int i, int j) const {
    const auto k = static_cast<std::size_t>(pair_index(i, j));
    return {c_re[k], c_im[k]};
  }
  S abs2_at(int i, int j) const {
    const auto k = static_cast<std::size_t>(pair_index(i, j));
    return c_re[k] * c_re[k] + c_im[k] * c_im[k];
  }
  void set(int i, int j, S re, S im) {
    const auto k = static_cast<std::size_t>(pair_index(i, j));
    c_re[k] = re;
    c_im[k] = im;
  }
};

// A diagonal of complex numbers (E_i, w̄_i), as plain arrays.
template <int n, class S>
struct CVector {
  std::array<S, static_cast<std::size_t>(n)> re, im;
  std::complex<S> operator()(int i) const {
    return {re[static_cast<std::size_t>(i)], im[static_cast<std::size_t>(i)]};
  }
  void set(int i, const std::complex<S>& z) {
    re[static_cast<std::size_t>(i)] = z.real();
    im[static_cast<std::size_t>(i)] = z.imag();
  }
};

// The nonzero entries of CheckOptions::inertia_error (for the RCM arm: M11, M13 and, with an
// off-plane cradle COM, M12), so that δ costs a few operations a frequency.
template <int n, class S>
struct ErrorPattern {
  static constexpr int kMax = n * (n + 1) / 2;
  std::array<signed char, static_cast<std::size_t>(kMax)> row, col;  // col ≤ row
  std::array<S, static_cast<std::size_t>(kMax)> e;
  int count = 0;
  explicit ErrorPattern(const RealMatrix<n, S>& m) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j)
        if (m(i, j) > S(0)) {
          const auto k = static_cast<std::size_t>(count++);
          row[k] = static_cast<signed char>(i);
          col[k] = static_cast<signed char>(j);
          e[k] = m(i, j);
        }
  }
};

template <int n, class S>
S affine_delta(const Affine<n, S>& f, const ErrorPattern<n, S>& p) {
  if (p.count == 0) return S(0);
  std::array<S, static_cast<std::size_t>(n)> rows;
  rows.fill(S(0));
  for (int k = 0; k < p.count; ++k) {
    const auto u = static_cast<std::size_t>(k);
    const int i = p.row[u], j = p.col[u];
    if (i == j) {
      rows[static_cast<std::size_t>(i)] += std::fabs(f.b(i)) * p.e[u];
    } else {
      const S d = std::sqrt(f.abs2_at(i, j)) * p.e[u];
      rows[static_cast<std::size_t>(i)] += d;
      rows[static_cast<std::size_t>(j)] += d;
    }
  }
  S worst = S(0);
  for (const S r : rows) worst = max_of(worst, r);
  return worst;
}

// From E_i and w̄_i at ω.
template <int n, class S>
Affine<n, S> affine_at(const CVector<n, S>& E, const CVector<n, S>& wbar, const RealVector<n, S>& h, S omega,
                       const ErrorPattern<n, S>& e) {
  using Cx = std::complex<S>;
  Affine<n, S> f;
  for (int i = 0; i < n; ++i) {
    const Cx Ni(S(1) + E(i).real(), E(i).imag());
    const S hh = S(2) * h(i) * h(i);
    f.a(i) = hh * mul_conj(wbar(i), Ni).real();
    f.b(i) = hh * omega * Ni.imag();
    for (int j = 0; j < i; ++j) {
      // jω h_i h_j (conj(E_j) − E_i)
      const Cx diff(E(j).real() - E(i).real(), -E(j).imag() - E(i).imag());
      const S s = omega * h(i) * h(j);
      f.set(i, j, -s * diff.imag(), s * diff.real());
    }
  }
  f.delta = affine_delta<n, S>(f, e);
  return f;
}

enum class Limit : unsigned char { kLow, kHigh };

// The limits (admittance.hpp's low_frequency_limit, high_frequency_limit) in the same form. For
// Y_e they are its ω-independent part R_e (Y_e's Hermitian part is exactly that when K_p is equal
// on coupled joints; otherwise the commutator term makes Y_e fail anyway).
template <int n, class S>
Affine<n, S> affine_limit(Port port, Limit which, const LoopGains<n, S>& g, const RealVector<n, S>& h,
                          const ErrorPattern<n, S>& e) {
    Affine<n, S> f;
  auto scale = [&](int i) { return S(2) * h(i) * h(i); };
  for (int i = 0; i < n; ++i) {
    const S B = g.damping(i, i), kp = g.kp(i, i), ki = g.ki(i, i), wc = g.cutoff_rad_s(i);
    const S k1 = S(1) + kp;  // K′
    if (port == Port::kOrgan) {
      f.a(i) = scale(i) * B * k1;
      f.b(i) = -scale(i) * ki;
    } else if (which == Limit::kHigh) {
      f.a(i) = scale(i) * B;
      f.b(i) = -scale(i) * g.beta * k1 * wc;
    } else {
      f.a(i) = scale(i) * B * (S(1) + g.beta * k1 - g.beta * ki / wc);
      f.b(i) = -scale(i) * g.beta * ki;
    }
    for (int j = 0; j < i; ++j) {
      const S kpj = g.kp(j, j), kij = g.ki(j, j), wcj = g.cutoff_rad_s(j);
      const S hh = h(i) * h(j);
      S v;
      if (port == Port::kOrgan)
        v = -hh * (ki + kij);
      else if (which == Limit::kHigh)
        v = -hh * g.beta * (k1 * wc + (S(1) + kpj) * wcj);
      else
        v = -hh * g.beta * (ki + kij);
      f.set(i, j, v, S(0));
    }
  }
  f.delta = affine_delta<n, S>(f, e);
  return f;
}

// Which joints M couples at one configuration (its exact zeros: the arm model writes them): the
// connected components of M's off-diagonal pattern, over which Q is block diagonal. With diagonal
// gains Q_ij = c_ij M_ij, so λ_min(Q) is the smallest of the blocks'.
template <int n>
struct Coupling {
  int count = 0;                                                      // components
  std::array<signed char, static_cast<std::size_t>(n)> size;          // joints in component c
  std::array<std::array<signed char, 3>, static_cast<std::size_t>(n)> member;  // its joints (≤ 3)
  bool small = true;  // every component has at most 3 joints (else the full matrix is solved)
  bool pairs_only = true;  // … at most 2: every block in closed form
};

template <int n, class S>
Coupling<n> coupling(const RealMatrix<n, S>& M) {
  std::array<int, static_cast<std::size_t>(n)> root;
  for (int i = 0; i < n; ++i) root[static_cast<std::size_t>(i)] = i;
  auto find = [&root](int i) {
    while (root[static_cast<std::size_t>(i)] != i) i = root[static_cast<std::size_t>(i)];
    return i;
  };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < i; ++j)
      if (M(i, j) != S(0)) {
        const int a = find(i), b = find(j);
        if (a != b) root[static_cast<std::size_t>(a > b ? a : b)] = a < b ? a : b;
      }
  Coupling<n> c;
  std::array<int, static_cast<std::size_t>(n)> index;  // component of each root
  for (int i = 0; i < n; ++i) {
    const int r = find(i);
    int k;
    if (r == i) {
      k = c.count++;
      index[static_cast<std::size_t>(i)] = k;
      c.size[static_cast<std::size_t>(k)] = 0;
    } else {
      k = index[static_cast<std::size_t>(r)];
    }
    auto& sz = c.size[static_cast<std::size_t>(k)];
    if (sz < 3) c.member[static_cast<std::size_t>(k)][static_cast<std::size_t>(sz)] = static_cast<signed char>(i);
    ++sz;
    if (sz > 2) c.pairs_only = false;
    if (sz > 3) c.small = false;
  }
  return c;
}

// Q at M from the coefficients (lower triangle and its mirror).
template <int n, class S>
ComplexMatrix<n, S> affine_matrix(const Affine<n, S>& f, const RealMatrix<n, S>& M) {
  ComplexMatrix<n, S> Q;
  for (int i = 0; i < n; ++i) {
    Q(i, i) = std::complex<S>(f.a(i) + f.b(i) * M(i, i), S(0));
    for (int j = 0; j < i; ++j) {
      Q(i, j) = f.at(i, j) * M(i, j);
      Q(j, i) = std::conj(Q(i, j));
    }
  }
  return Q;
}

// λ_min(Q) block by block (Coupling::small): 1×1 blocks a_i + b_i M_ii, 2×2 blocks [[x, z], [z*, y]]
// in closed form, λ_min = (x + y)/2 − √(((x − y)/2)² + |z|²), 3×3 blocks by the general routine,
// bounded first (Gershgorin) and solved only if they could lie below `needed` and below the
// other blocks. Returns the exact λ_min if it is below `needed` (*solved), else a value ≥ needed;
// *general counts the 3×3 blocks solved.
template <int n, class S>
S affine_min_blocks(const Affine<n, S>& f, const RealMatrix<n, S>& M, const Coupling<n>& cp, S needed, bool* solved,
                    long* general, bool prune = true) {
  S lam = std::numeric_limits<S>::infinity();
  for (int k = 0; k < cp.count; ++k) {
    const auto& m = cp.member[static_cast<std::size_t>(k)];
    const int sz = cp.size[static_cast<std::size_t>(k)];
    const int i = m[0];
    const S x = f.a(i) + f.b(i) * M(i, i);
    if (sz == 1) {
      lam = min_of(lam, x);
    } else if (sz == 2) {
      const int j = m[1];  // j > i
      const S y = f.a(j) + f.b(j) * M(j, j);
      const S z2 = f.abs2_at(j, i) * M(j, i) * M(j, i);
      const S half = S(0.5) * (x - y);
      lam = min_of(lam, S(0.5) * (x + y) - std::sqrt(half * half + z2));
    }
  }
  // A 3×3 block is solved as the leading block of an n×n matrix (n ≥ 3 whenever a block of 3
  // exists): the same routine as the full matrices', so the board links one copy of it.
  constexpr int kB = n >= 3 ? n : 3;
  for (int k = 0; k < cp.count; ++k) {
    if (cp.size[static_cast<std::size_t>(k)] != 3) continue;
    const auto& m = cp.member[static_cast<std::size_t>(k)];
    Eigen::Matrix<std::complex<S>, kB, kB> B3;  // the leading 3×3's lower triangle is written and read
    for (int r = 0; r < 3; ++r) {
      const int i = m[static_cast<std::size_t>(r)];
      B3(r, r) = std::complex<S>(f.a(i) + f.b(i) * M(i, i), S(0));
      for (int c = 0; c < r; ++c) {
        const int j = m[static_cast<std::size_t>(c)];  // j < i
        B3(r, c) = f.at(i, j) * M(i, j);
      }
    }
    const S threshold = prune ? min_of(lam, needed) : std::numeric_limits<S>::infinity();
    const S lb = hermitian_eigenvalue_lower_bound(B3, 3);
    if (!(lb < threshold)) {
      lam = min_of(lam, lb);
      continue;
    }
    ++*general;
    lam = min_of(lam, min_hermitian_eigenvalue_leading(B3, 3, threshold));
  }
  *solved = lam < needed;
  return lam;
}

// The joint with the largest component in the least dissipative direction of Q (Coupling::small):
// that of the block with the smallest eigenvalue — a 1×1 block's joint; in a 2×2 block
// [[x, z], [z*, y]] the eigenvector of λ_min has |v_i|² ∝ y − λ, |v_j|² ∝ x − λ, so i if y ≥ x;
// a 3×3 block's by Jacobi.
template <int n, class S>
int affine_direction(const Affine<n, S>& f, const RealMatrix<n, S>& M, const Coupling<n>& cp) {
  int joint = -1;
  if (!cp.small) {
    Eigen::Matrix<std::complex<S>, n, 1> v;
    (void)min_hermitian_eigenpair(affine_matrix<n, S>(f, M), &v);
    v.cwiseAbs().maxCoeff(&joint);
    return joint;
  }
  S best = std::numeric_limits<S>::infinity();
  for (int k = 0; k < cp.count; ++k) {
    const auto& m = cp.member[static_cast<std::size_t>(k)];
    const int sz = cp.size[static_cast<std::size_t>(k)];
    Eigen::Matrix<std::complex<S>, 3, 3> B3;
    for (int r = 0; r < sz; ++r) {
      const int i = m[static_cast<std::size_t>(r)];
      B3(r, r) = std::complex<S>(f.a(i) + f.b(i) * M(i, i), S(0));
      for (int c = 0; c < r; ++c) {
        const int j = m[static_cast<std::size_t>(c)];
        B3(r, c) = f.at(i, j) * M(i, j);
        B3(c, r) = std::conj(B3(r, c));
      }
    }
    S lam;
    int jk;
    if (sz == 1) {
      lam = B3(0, 0).real();
      jk = m[0];
    } else if (sz == 2) {
      const S x = B3(0, 0).real(), y = B3(1, 1).real(), half = S(0.5) * (x - y);
      lam = S(0.5) * (x + y) - std::sqrt(half * half + abs2_of(B3(1, 0)));
      jk = y >= x ? m[0] : m[1];
    } else {
      Eigen::Matrix<std::complex<S>, 3, 1> v;
      lam = min_hermitian_eigenpair(B3, &v);
      int r = 0;
      v.cwiseAbs().maxCoeff(&r);
      jk = m[static_cast<std::size_t>(r)];
    }
    if (lam < best) {
      best = lam;
      joint = jk;
    }
  }
  return joint;
}

// Y_e with A = M K_p − K_p M ≠ 0: its Hermitian part, normalised, is Q_R + ω Q_A with Q_R from
// R_e and Q_A from jA (A real antisymmetric: jA is Hermitian). With Q_R = L_R L_Rᵀ ≻ 0 it is PSD
// iff ω λ_max(L_R⁻¹ Q_A L_R⁻ᵀ) ≤ 1 (Normaliser(½Q_R) applies exactly L_R⁻¹ · L_R⁻ᵀ). Returns the
// frequency above which it is indefinite: 0 if Q_R is not positive definite. Out of line: the
// check's own frame stays small.
template <int n, class S>
[[gnu::noinline]] S growth_onset(const LoopGains<n, S>& g, const Normaliser<n, S>& norm, const RealMatrix<n, S>& M,
                                 const RealMatrix<n, S>& A, WorkCount* work) {
  const RealMatrix<n, S> QR = norm.apply(low_frequency_limit(Port::kOrgan, g, M));
  ++work->real_symmetric;
  RealMatrix<n, S> L;
  if (!cholesky<n, S>(QR, &L)) return S(0);
  ComplexMatrix<n, S> jA;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) jA(r, c) = std::complex<S>(S(0), A(r, c));
  const Normaliser<n, S> by_r(S(0.5) * QR);
  const ComplexMatrix<n, S> minus_X = -by_r.apply(norm.apply(jA));
  ++work->hermitian;
  const S lam_max = -min_hermitian_eigenvalue(minus_X);
  return lam_max > S(0) ? S(1) / lam_max : std::numeric_limits<S>::infinity();
}

// ω‖E(jω)‖_F of the continuous model (the general path's δ is that times 2‖√½L⁻¹‖²‖e‖_∞).
template <int n, class S>
[[gnu::noinline]] S delta_factor(const LoopGains<n, S>& g, Port port, S w) {
  return w * frobenius<n, S>(continuous_e<n, S>(port, g, w));
}

// The general path's point: ½L⁻¹[(W + Wᴴ) + EWᴴ + (EWᴴ)ᴴ]L⁻ᵀ, continuous or sampled, into *Q
// (out of line, with its temporaries).
template <int n, class S>
[[gnu::noinline]] void general_q(const LoopGains<n, S>& g, const Normaliser<n, S>& norm, const RealMatrix<n, S>& M,
                                 Port port, S w, const SampledLoop<n, S>* sampled, S* delta_factor,
                                 ComplexMatrix<n, S>* Q) {
  const bool diagonal = is_diagonal<n, S>(g.kp) && is_diagonal<n, S>(g.ki);
  if (sampled) {
    const SampledFrequency<n, S> f = sampled_frequency<n, S>(g, *sampled, w);
    const ComplexMatrix<n, S>& E = port == Port::kSurgeon ? f.e_surgeon : f.e_organ;
    if (delta_factor) *delta_factor = w * frobenius<n, S>(E);
    *Q = norm.apply(hermitian_part<n, S>(sampled_w<n, S>(M, g.damping, *sampled, f), E, diagonal));
    return;
  }
  const ComplexMatrix<n, S> E = continuous_e<n, S>(port, g, w);
  if (delta_factor) *delta_factor = w * frobenius<n, S>(E);
  *Q = norm.apply(hermitian_part<n, S>(continuous_w<n, S>(M, g.damping, w), E, diagonal));
}

// μ at one point by the general path and the joint that dominates its least dissipative direction
// (cyclic Jacobi): for the report, a few calls per check.
template <int n, class S>
[[gnu::noinline]] S general_direction(const LoopGains<n, S>& g, const Normaliser<n, S>& norm,
                                      const RealMatrix<n, S>& M, Port port, S w, const SampledLoop<n, S>* sampled,
                                      int* joint) {
  ComplexMatrix<n, S> Q;
  general_q<n, S>(g, norm, M, port, w, sampled, nullptr, &Q);
  Eigen::Matrix<std::complex<S>, n, 1> v;
  const S lam = min_hermitian_eigenpair(Q, &v);
  v.cwiseAbs().maxCoeff(joint);
  return lam;
}

}  // namespace detail

// kFullMatrices: compile the path for full (non-diagonal) K_p, K_i, B and the 2n-port (host). The
// board's gains are diagonal (rcm_passivity.hpp's check_rcm passes false): without that path the
// check is ~40 % smaller in flash, and a full set or a two-port request is refused as input.
// kDiagnostics: compile what the report says beyond the verdict, the sampled-data warning (§5 of
// docs/passivity.md: a warning, never the gate) and the joint of each least dissipative
// direction. Without it (the board's gate, which acts on passive() alone) the report's verdicts,
// margins, bounds, bindings and frequencies are the same, `sampled_*` stay unevaluated and every
// `joint` of a port is −1 (tests/unit/passivity/rcm_passivity_test.cpp compares both forms).
template <int n, class S, bool kFullMatrices = true, bool kDiagnostics = true, class InertiaFn>
Report<n, S> check(const LoopGains<n, S>& g, InertiaFn&& inertia, const CheckOptions<n, S>& opt,
                   const SampledLoop<n, S>* sampled = nullptr) {
  using detail::Affine;
  using detail::Tracker;
  using Cx = std::complex<S>;
  using CVec = detail::CVector<n, S>;
  const S inf = std::numeric_limits<S>::infinity();
  const S eps = std::numeric_limits<S>::epsilon();
  Report<n, S> rep;
  if ((rep.error = validate(g))) return rep;
  if ((rep.error = validate(opt))) return rep;
  // A malformed sampled model is an input error with or without the diagnostics: the same sets
  // are refused either way.
  if (opt.sampled && sampled != nullptr && (rep.error = validate(*sampled))) return rep;
  const bool do_sampled = kDiagnostics && opt.sampled && sampled != nullptr;

  const Normaliser<n, S> norm(g.damping);
  const S flat_tol = S(16) * std::sqrt(eps);
  const int configs = opt.workspace.configurations();
  const int freqs = opt.frequencies.count();
  const bool board = !opt.exact_sweep_minimum;
  const RealMatrix<n, S>& e_M = opt.inertia_error;
  const detail::ErrorPattern<n, S> e_pattern(e_M);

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

  // 2. Y_e's high-frequency commutator M K_p − K_p M, worst over q (relative size), and the
  // frequency above which it makes Y_e's Hermitian part indefinite.
  S growth_worst = S(0);
  RealVector<n, S> growth_q = RealVector<n, S>::Zero();
  int growth_joint = -1;
  S growth_onset = inf;

  Tracker<S> lf_u, hf_u, lf_e, sw_u, sw_e, sd_u, sd_e, tp;
  S cross_u = inf, cross_e = inf;
  const S nyquist = do_sampled ? S(3.14159265358979323846) / sampled->period_s : S(0);

  // The firmware's case (diagonal K_p, K_i, B) takes the affine form of Q (detail::Affine); with
  // M coupling the joints in pairs at most (the RCM arm: yaw and roll) every point is solved in
  // closed form. Otherwise Q is formed in full, bounded below (Gershgorin), and its eigenvalue
  // solved only if it could lower the worst margin (or bound) found so far.
  const bool diagonal_gains = detail::is_diagonal<n, S>(g.kp) && detail::is_diagonal<n, S>(g.ki);
  const bool fast = diagonal_gains && detail::is_diagonal<n, S>(g.damping);
  if constexpr (!kFullMatrices) {
    if (!fast) {
      rep.error = {InputErrorCode::kOutOfRange, "gains (full matrices: this build takes diagonal ones)", -1};
      return rep;
    }
    if (opt.two_port) {
      rep.error = {InputErrorCode::kOutOfRange, "two_port (not in this build)", -1};
      return rep;
    }
  }
  RealVector<n, S> h;  // 1/√(2B_ii) for the fast path
  for (int i = 0; i < n; ++i) h(i) = S(1) / std::sqrt(S(2) * g.damping(i, i));
  // The general path's δ: ‖ΔQ‖₂ ≤ ‖√½L⁻¹‖² ‖ΔP‖₂ and ‖ΔM‖₂ ≤ max_i Σ_j e_ij.
  S e_norm = S(0);
  for (int i = 0; i < n; ++i) e_norm = detail::max_of(e_norm, e_M.row(i).sum());
  const S linv2 = norm.half_inverse_factor().squaredNorm();
  const S general_delta_scale = S(2) * linv2 * e_norm;  // times ‖∂E‖-like factors below
  auto frob_real = [](const RealMatrix<n, S>& a) { return a.norm(); };
  const RealMatrix<n, S> I = RealMatrix<n, S>::Identity();
  // Limits in the general path: ΔP = −β(K′Ω_cΔM + ΔMΩ_cK′), −β(K_iΔM + ΔMK_i), −(K_iΔM + ΔMK_i).
  const S delta_hf_u = general_delta_scale * g.beta * frob_real((I + g.kp) * g.cutoff_rad_s.asDiagonal());
  const S delta_lf_u = general_delta_scale * g.beta * frob_real(g.ki);
  const S delta_e = general_delta_scale * frob_real(g.ki);
  Affine<n, S> aff_lf_u, aff_hf_u, aff_e;
  if (fast) {
    aff_lf_u = detail::affine_limit<n, S>(Port::kSurgeon, detail::Limit::kLow, g, h, e_pattern);
    aff_hf_u = detail::affine_limit<n, S>(Port::kSurgeon, detail::Limit::kHigh, g, h, e_pattern);
    aff_e = detail::affine_limit<n, S>(Port::kOrgan, detail::Limit::kLow, g, h, e_pattern);
  }
  // The sampled model's filter coefficients (independent of ω).
  RealVector<n, S> alpha_G;
  for (int i = 0; i < n; ++i)
    alpha_G(i) = do_sampled ? S(1) - std::exp(-g.cutoff_rad_s(i) * sampled->period_s) : S(1);

  constexpr int kBlock = 8;  // configurations per block (stack: 8 inertias)
  std::array<RealMatrix<n, S>, kBlock> Ms;
  std::array<detail::Coupling<n>, kBlock> cps;
  std::array<bool, kBlock> crossed_u{}, crossed_e{};

  // M at a tracked configuration, again (the grid's M were checked during the sweep).
  auto inertia_at = [&](int config) {
    RealMatrix<n, S> M = inertia(opt.workspace.point(config));
    (void)condition_inertia<n, S>(M);
    return M;
  };
  // μ if it is below `needed` (*solved = true), else a value ≥ needed (general routine).
  auto solve = [&](const ComplexMatrix<n, S>& Q, S needed, bool* solved) {
    if (!opt.prune) needed = inf;
    const S lb = hermitian_eigenvalue_lower_bound(Q);
    *solved = false;
    if (!(lb < needed)) return lb;
    ++rep.work.hermitian;
    const S mu = min_hermitian_eigenvalue(Q, needed);
    *solved = mu < needed;
    return mu;
  };
  // One point of the fast path: closed form if M couples in pairs at most, else the full Q.
  auto fast_point = [&](const Affine<n, S>& f, const RealMatrix<n, S>& M, const detail::Coupling<n>& cp, S needed,
                        bool* solved) {
    ++rep.work.points;
    if (cp.small) {
      if (cp.pairs_only) ++rep.work.closed_form;
      return detail::affine_min_blocks<n, S>(f, M, cp, opt.prune ? needed : inf, solved, &rep.work.hermitian,
                                             opt.prune);
    }
    return solve(detail::affine_matrix<n, S>(f, M), needed, solved);
  };
  // The general path at (M, ω) for a port; *delta_factor = ω‖E‖_F (for δ).
  auto general_point = [&](const RealMatrix<n, S>& M, Port port, S w, bool is_sampled, S needed, bool* solved,
                           S* delta_factor) -> S {
    if constexpr (kFullMatrices) {
      ++rep.work.points;
      ComplexMatrix<n, S> Q;
      detail::general_q<n, S>(g, norm, M, port, w, is_sampled ? sampled : nullptr, delta_factor, &Q);
      return solve(Q, needed, solved);
    } else {  // not reached: every set here takes the fast path
      (void)M, (void)port, (void)w, (void)is_sampled, (void)needed, (void)delta_factor;
      *solved = false;
      return inf;
    }
  };
  // E_i of the continuous model at ω (fast path).
  auto continuous_diag = [&](Port port, S w) {
    CVec E;
    for (int i = 0; i < n; ++i) {
      const Cx C(g.kp(i, i), -g.ki(i, i) / w);  // K_p + K_i/(jω)
      if (port == Port::kOrgan) {
        E.set(i, C);
      } else {
        const S wc = g.cutoff_rad_s(i);
        const S d = wc * wc + w * w;
        const Cx G(wc * wc / d, -wc * w / d);
        E.set(i, g.beta * detail::mul(Cx(S(1) + C.real(), C.imag()), G));
      }
    }
    return E;
  };
  CVec wbar_continuous;
  for (int i = 0; i < n; ++i) wbar_continuous.set(i, Cx(g.damping(i, i), S(0)));
  auto continuous_affine = [&](Port port, S w) {
    return detail::affine_at<n, S>(continuous_diag(port, w), wbar_continuous, h, w, e_pattern);
  };
  // The sampled model at ω (fast path): E_i and w̄_i = b_e + H D_v (B_i − b_e), for either port
  // or both (null: not wanted). A warning at the grid's configurations: no δ.
  const detail::ErrorPattern<n, S> no_error(RealMatrix<n, S>::Zero());
  auto sampled_affines = [&](S w, Affine<n, S>* fu, Affine<n, S>* fe) {
    const detail::SampledScalars<S> sc = detail::sampled_scalars(*sampled, w);
    const Cx hv = detail::mul(sc.hold, sc.velocity);
    CVec Eu, Ee, wbar;
    for (int i = 0; i < n; ++i) {
      const S be = sampled->electrical_damping(i);
      wbar.set(i, Cx(be, S(0)) + hv * (g.damping(i, i) - be));
      const Cx C = Cx(g.kp(i, i), S(0)) + g.ki(i, i) * sc.integrator;  // C_d
      Ee.set(i, detail::mul(sc.hold, C));
      const S a = alpha_G(i);
      const Cx G = a * detail::cinv(Cx(S(1), S(0)) - (S(1) - a) * sc.z_inv);
      Eu.set(i, detail::mul(detail::mul(g.beta * sc.hold, G), Cx(S(1) + C.real(), C.imag())));
    }
    if (fu) *fu = detail::affine_at<n, S>(Eu, wbar, h, w, no_error);
    if (fe) *fe = detail::affine_at<n, S>(Ee, wbar, h, w, no_error);
  };
  auto sampled_affine = [&](Port port, S w) {
    Affine<n, S> f;
    sampled_affines(w, port == Port::kSurgeon ? &f : nullptr, port == Port::kOrgan ? &f : nullptr);
    return f;
  };

  // Y_e's Hermitian part is constant in ω once K_i B = B K_i and M K_p = K_p M (it is then
  // R_e = (I+K_p)B + B(I+K_p) − K_iM − MK_i exactly): no sweep needed. Known only after the
  // grid (M varies), so the sweep runs until a commutator shows up.
  bool organ_flat = residue_ok;
  // What a point of the general routine must be below to be solved: the worst so far, and unless
  // the exact sweep minimum is wanted, also below both limits (less a slack, so a tie stays with
  // the limit). Returned for the value and for the bound.
  auto seed = [&](const Tracker<S>& t, const Tracker<S>& lf, const Tracker<S>& hf, S delta) {
    S v = t.value, b = t.bound;
    if (board && residue_ok) {
      const S lim = lf.value < hf.value ? lf.value : hf.value;
      const S limb = lf.bound < hf.bound ? lf.bound : hf.bound;
      v = detail::min_of(v, lim - flat_tol * detail::max_of(S(1), std::fabs(lim)));
      b = detail::min_of(b, limb - flat_tol * detail::max_of(S(1), std::fabs(limb)));
    }
    return detail::max_of(v, b + delta);
  };
  const bool sweep_any = !(board && !residue_ok);  // with a failed residue both ports are −∞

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
      Ms[ub] = M;
      cps[ub] = detail::coupling<n, S>(M);
      crossed_u[ub] = false;
      crossed_e[ub] = false;
      const RealMatrix<n, S> comm = M * g.kp - g.kp * M;
      const S scale = detail::max_abs<n, S>(M) * detail::max_abs<n, S>(g.kp);
      const S rel = scale > S(0) ? detail::max_abs<n, S>(comm) / scale : S(0);
      if (rel > S(64) * eps) {
        if (rel > growth_worst) {
          growth_worst = rel;
          growth_q = q;
          growth_joint = detail::dominant_row<n, S>(comm);
        }
        growth_onset = detail::min_of(growth_onset, detail::growth_onset<n, S>(g, norm, M, comm, &rep.work));
      }
      if (growth_joint >= 0) organ_flat = false;
      if (residue_ok) {
        if (fast) {
          auto lim = [&](const Affine<n, S>& f) {
            bool solved = false;
            return fast_point(f, M, cps[ub], inf, &solved);
          };
          lf_u.offer(lim(aff_lf_u), aff_lf_u.delta, S(0), c0 + b, -1);
          hf_u.offer(lim(aff_hf_u), aff_hf_u.delta, inf, c0 + b, -1);
          lf_e.offer(lim(aff_e), aff_e.delta, S(0), c0 + b, -1);
        } else {
          lf_u.offer(min_eigenvalue(norm.apply(low_frequency_limit(Port::kSurgeon, g, M))), delta_lf_u, S(0), c0 + b, -1);
          hf_u.offer(min_eigenvalue(norm.apply(high_frequency_limit(Port::kSurgeon, g, M))), delta_hf_u, inf, c0 + b, -1);
          lf_e.offer(min_eigenvalue(norm.apply(low_frequency_limit(Port::kOrgan, g, M))), delta_e, S(0), c0 + b, -1);
          rep.work.real_symmetric += 3;
        }
      }
    }
    // Y_e's sweep informs only once a structural condition has failed it (flat: nothing to sweep).
    const bool sweep_organ = !organ_flat && !(board && (growth_joint >= 0 || !residue_ok));
    for (int k = 0; sweep_any && k < freqs; ++k) {
      const S w = opt.frequencies.at(k);
      if (fast) {
        const Affine<n, S> fu = continuous_affine(Port::kSurgeon, w);
        Affine<n, S> fe;
        if (sweep_organ) fe = continuous_affine(Port::kOrgan, w);
        for (int b = 0; b < nb; ++b) {
          const auto ub = static_cast<std::size_t>(b);
          bool solved = false;
          const S mu = fast_point(fu, Ms[ub], cps[ub], seed(sw_u, lf_u, hf_u, fu.delta), &solved);
          if (solved) sw_u.offer(mu, fu.delta, w, c0 + b, k);
          if (sweep_organ) {
            const S me = fast_point(fe, Ms[ub], cps[ub], seed(sw_e, lf_e, lf_e, fe.delta), &solved);
            if (solved) sw_e.offer(me, fe.delta, w, c0 + b, k);
          }
        }
      } else if constexpr (kFullMatrices) {
        // δ depends on ω only: ω‖E‖_F (E does not depend on M).
        const S du = general_delta_scale * detail::delta_factor<n, S>(g, Port::kSurgeon, w);
        const S de = general_delta_scale * detail::delta_factor<n, S>(g, Port::kOrgan, w);
        for (int b = 0; b < nb; ++b) {
          const auto ub = static_cast<std::size_t>(b);
          bool solved = false;
          const S mu = general_point(Ms[ub], Port::kSurgeon, w, false, seed(sw_u, lf_u, hf_u, du), &solved, nullptr);
          if (solved) sw_u.offer(mu, du, w, c0 + b, k);
          if (sweep_organ) {
            const S me = general_point(Ms[ub], Port::kOrgan, w, false, seed(sw_e, lf_e, lf_e, de), &solved, nullptr);
            if (solved) sw_e.offer(me, de, w, c0 + b, k);
          }
        }
      }
      if (kFullMatrices && opt.two_port) {
        for (int b = 0; b < nb; ++b) {
          const auto ub = static_cast<std::size_t>(b);
          if constexpr (kFullMatrices) tp.offer(two_port_margin(g, norm, Ms[ub], w), S(0), w, c0 + b, k);
          ++rep.work.hermitian_2n;
        }
      }
    }
    if (do_sampled) {
      // The same grid up to the Nyquist frequency, then the Nyquist frequency itself. A warning at
      // the grid's configurations (no δ).
      S prev_w = S(0);
      for (int k = 0; k <= freqs; ++k) {
        S w = k < freqs ? opt.frequencies.at(k) : nyquist;
        if (w > nyquist) w = nyquist;
        if (!(w > prev_w)) break;
        Affine<n, S> fu, fe;
        if (fast) sampled_affines(w, &fu, &fe);
        for (int b = 0; b < nb; ++b) {
          const auto ub = static_cast<std::size_t>(b);
          if (opt.sampled_corners_only && !opt.workspace.corner(c0 + b)) continue;
          auto at = [&](Port port, S x, S needed, bool* solved) {
            if (fast) return fast_point(sampled_affine(port, x), Ms[ub], cps[ub], needed, solved);
            return general_point(Ms[ub], port, x, true, needed, solved, nullptr);
          };
          auto one = [&](Port port, Tracker<S>& t, bool& crossed, S& cross) {
            const S needed = crossed ? t.value : detail::max_of(t.value, -opt.tolerance);
            bool solved = false;
            S m;
            if (fast)
              m = fast_point(port == Port::kSurgeon ? fu : fe, Ms[ub], cps[ub], needed, &solved);
            else
              m = general_point(Ms[ub], port, w, true, needed, &solved, nullptr);
            if (!solved) return;
            t.offer(m, S(0), w, c0 + b, k);
            if (crossed || !(m < -opt.tolerance)) return;
            crossed = true;
            // The crossing lies in (prev_w, w]: bisect only if that can lower the best one.
            if (!(prev_w < cross)) return;
            S x_at = w;
            if (prev_w > S(0)) {
              x_at = detail::crossing(prev_w, w, opt.tolerance, kCrossingHalvings, [&](S x) {
                bool s2 = false;
                return at(port, x, -opt.tolerance, &s2);
              });
            }
            if (x_at < cross) cross = x_at;
          };
          one(Port::kSurgeon, sd_u, crossed_u[ub], cross_u);
          one(Port::kOrgan, sd_e, crossed_e[ub], cross_e);
        }
        prev_w = w;
      }
    }
  }

  // 4. Refine the interior minima of the sweeps (golden section between the grid neighbours;
  // the sampled sweeps end at the Nyquist frequency), at the configuration where they occur.
  auto refine = [&](Tracker<S>& t, S top, auto&& eval) {
    if (t.k <= 0 || !(t.omega < top) || opt.refine_iterations == 0) return;
    if (t.k >= freqs - 1 && !(top < inf)) return;
    const S a = opt.frequencies.at(t.k - 1);
    S b = t.k + 1 < freqs ? opt.frequencies.at(t.k + 1) : top;
    if (b > top) b = top;
    detail::golden_minimum(a, b, opt.refine_iterations, eval, &t.omega, &t.value, &t.bound);
  };
  auto continuous_refine = [&](Port port, const Tracker<S>& t) {
    const RealMatrix<n, S> M = inertia_at(t.config);
    const detail::Coupling<n> cp = detail::coupling<n, S>(M);
    return [&, port, cp, M](S w, S* delta) {
      if (fast) {
        const Affine<n, S> f = continuous_affine(port, w);
        *delta = f.delta;
        bool solved = false;
        return fast_point(f, M, cp, inf, &solved);
      }
      bool solved = false;
      const S mu = general_point(M, port, w, false, inf, &solved, delta);
      *delta *= general_delta_scale;
      return mu;
    };
  };
  auto sampled_refine = [&](Port port, const Tracker<S>& t) {
    const RealMatrix<n, S> M = inertia_at(t.config);
    const detail::Coupling<n> cp = detail::coupling<n, S>(M);
    return [&, port, cp, M](S w, S* delta) {
      *delta = S(0);
      bool solved = false;
      if (fast) return fast_point(sampled_affine(port, w), M, cp, inf, &solved);
      return general_point(M, port, w, true, inf, &solved, nullptr);
    };
  };
  refine(sw_u, inf, continuous_refine(Port::kSurgeon, sw_u));
  refine(sw_e, inf, continuous_refine(Port::kOrgan, sw_e));
  if (do_sampled) {
    refine(sd_u, nyquist, sampled_refine(Port::kSurgeon, sd_u));
    refine(sd_e, nyquist, sampled_refine(Port::kOrgan, sd_e));
  }

  // 5. Verdicts. The joint reported is the largest component of the least dissipative direction
  // (cyclic Jacobi on the general form, once per port).
  auto assemble = [&](Port port, PortResult<n, S>& r, const Tracker<S>& lf, const Tracker<S>& hf,
                      const Tracker<S>& sw) {
    r.low_limit = lf.value;
    r.high_limit = hf.value;
    r.sweep_min = sw.value;
    r.sweep_omega_rad_s = sw.omega;
    if (!residue_ok) {
      r.passive = false;
      r.margin = r.margin_bound = -inf;
      r.omega_rad_s = S(0);
      r.q = opt.workspace.point(0);
      r.joint = residue_joint;
      r.binding = Condition::kIntegratorResidue;
      return;
    }
    if (port == Port::kOrgan && growth_joint >= 0) {
      r.passive = false;
      r.margin = r.margin_bound = -inf;
      r.omega_rad_s = inf;
      r.q = growth_q;
      r.joint = growth_joint;
      r.binding = Condition::kHighFrequencyGrowth;
      r.growth_onset_rad_s = growth_onset;
      return;
    }
    const S lim = lf.value < hf.value ? lf.value : hf.value;
    const S m = lim < sw.value ? lim : sw.value;
    const S slack = flat_tol * detail::max_of(S(1), std::fabs(m));
    S bound = lf.bound < hf.bound ? lf.bound : hf.bound;
    bound = bound < sw.bound ? bound : sw.bound;
    r.margin = m;
    r.margin_bound = bound;
    r.passive = bound >= -opt.tolerance && !(lf.nan || hf.nan || sw.nan);
    int joint = -1;
    // The joint of the least dissipative direction: from the affine form (fast path), else by
    // Jacobi on the general form.
    auto direction = [&](int config, const Affine<n, S>& f, auto&& general) {
      if constexpr (!kDiagnostics) {
        (void)config, (void)f, (void)general;
        return -1;
      }
      const RealMatrix<n, S> M = inertia_at(config);
      const detail::Coupling<n> cp = detail::coupling<n, S>(M);
      const int j = fast ? detail::affine_direction<n, S>(f, M, cp) : -1;
      if (j >= 0) return j;
      int jg = -1;
      general(M, &jg);
      return jg;
    };
    if (port == Port::kOrgan && organ_flat) {
      // P_e constant in ω (the sweep was skipped): every frequency binds alike.
      r.binding = Condition::kAllFrequencies;
      r.margin = lf.value;
      r.margin_bound = lf.bound;
      r.passive = lf.bound >= -opt.tolerance && !lf.nan;
      r.omega_rad_s = lf.omega;
      r.q = opt.workspace.point(lf.config);
      r.sweep_min = lf.value;
      r.sweep_omega_rad_s = opt.frequencies.at(0);
      joint = direction(lf.config, aff_e, [&](const RealMatrix<n, S>& M, int* j) {
        min_eigenvalue(norm.apply(low_frequency_limit(port, g, M)), j);
      });
    } else if (sw.value < lim - slack) {
      r.binding = Condition::kInteriorFrequency;
      r.omega_rad_s = sw.omega;
      r.q = opt.workspace.point(sw.config);
      joint = direction(sw.config, fast ? continuous_affine(port, sw.omega) : aff_e, [&](const RealMatrix<n, S>& M, int* j) {
        if constexpr (kFullMatrices) (void)detail::general_direction<n, S>(g, norm, M, port, sw.omega, nullptr, j);
        else (void)M, (void)j;
      });
    } else if (lf.value <= hf.value) {
      r.binding = Condition::kLowFrequencyLimit;
      r.omega_rad_s = S(0);
      r.q = opt.workspace.point(lf.config);
      joint = direction(lf.config, port == Port::kSurgeon ? aff_lf_u : aff_e, [&](const RealMatrix<n, S>& M, int* j) {
        min_eigenvalue(norm.apply(low_frequency_limit(port, g, M)), j);
      });
    } else {
      r.binding = Condition::kHighFrequencyLimit;
      r.omega_rad_s = inf;
      r.q = opt.workspace.point(hf.config);
      joint = direction(hf.config, aff_hf_u, [&](const RealMatrix<n, S>& M, int* j) {
        min_eigenvalue(norm.apply(high_frequency_limit(port, g, M)), j);
      });
    }
    if constexpr (kDiagnostics) ++rep.work.real_symmetric;
    r.joint = joint;
  };
  assemble(Port::kSurgeon, rep.surgeon, lf_u, hf_u, sw_u);
  assemble(Port::kOrgan, rep.organ, lf_e, lf_e, sw_e);

  if (do_sampled) {
    auto fill = [&](Port port, SampledResult<n, S>& r, const Tracker<S>& t, S cross) {
      const RealMatrix<n, S> M = inertia_at(t.config);
      // Negative only at the refined minimum, between grid points: its crossing lies between the
      // lower grid neighbour (non-negative) and it.
      if (t.value < -opt.tolerance && !(cross < t.omega) && t.k >= 1) {
        const S a = opt.frequencies.at(t.k - 1);
        if (a < t.omega) {
          const detail::Coupling<n> cp = detail::coupling<n, S>(M);
          cross = detail::crossing(a, t.omega, opt.tolerance, kCrossingHalvings, [&](S x) {
            bool solved = false;
            if (fast) return fast_point(sampled_affine(port, x), M, cp, -opt.tolerance, &solved);
            return general_point(M, port, x, true, -opt.tolerance, &solved, nullptr);
          });
        }
      }
      r.evaluated = true;
      r.margin = t.value;
      r.omega_rad_s = t.omega;
      r.q = opt.workspace.point(t.config);
      r.nyquist_rad_s = nyquist;
      r.passive_below_rad_s = cross < nyquist ? cross : nyquist;
      int joint = -1;
      const detail::Coupling<n> cpm = detail::coupling<n, S>(M);
      if (fast) joint = detail::affine_direction<n, S>(sampled_affine(port, t.omega), M, cpm);
      if constexpr (kFullMatrices)
        if (joint < 0) (void)detail::general_direction<n, S>(g, norm, M, port, t.omega, sampled, &joint);
      r.joint = joint;
    };
    fill(Port::kSurgeon, rep.sampled_surgeon, sd_u, cross_u);
    fill(Port::kOrgan, rep.sampled_organ, sd_e, cross_e);
  }
  if (opt.two_port) {
    rep.two_port.evaluated = true;
    rep.two_port.margin = tp.value;
    rep.two_port.omega_rad_s = tp.omega;
    rep.two_port.q = opt.workspace.point(tp.config);
  }
  return rep;
}

}  // namespace comanip::passivity
