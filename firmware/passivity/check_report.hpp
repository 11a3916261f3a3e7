#pragma once
// The passivity gate's vocabulary (passivity_check.hpp): what it is asked (the workspace and
// frequency grids, CheckOptions), what it answers (Report: a PortResult per port, the sampled-data
// warning, the 2n-port, the work done) and the codes of both (InputErrorCode, Condition).
#include <array>
#include <cmath>
#include <cstddef>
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

// What to change in the gains when condition `c` binds at port `p`: the direction each term of
// the condition moves the margin in (B adds dissipation; β, K_p, ω_c and K_i take it).
inline const char* remedy(Condition c, Port p) {
  const bool u = p == Port::kSurgeon;
  switch (c) {
    case Condition::kNone: return "";
    case Condition::kIntegratorResidue: return "give every joint ki >= 0";
    case Condition::kHighFrequencyGrowth: return "give the joints the inertia couples the same kp";
    case Condition::kLowFrequencyLimit: return "raise this joint's damping or lower its ki";
    case Condition::kHighFrequencyLimit:
      return u ? "raise this joint's damping, or lower beta, its kp or its filter_cutoff (B >= beta (1 + Kp) wc M)"
               : "raise this joint's damping or lower its ki";
    case Condition::kInteriorFrequency: return "raise this joint's damping, or lower its kp, ki or filter_cutoff";
    case Condition::kAllFrequencies: return "raise this joint's damping or lower its ki";
  }
  return "";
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

}  // namespace comanip::passivity
