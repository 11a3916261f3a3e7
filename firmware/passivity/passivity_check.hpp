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
//
// The pieces, one concept a file: check_report.hpp (the options and the report),
// check_inputs.hpp (what is refused before any analysis), affine_form.hpp (the closed forms of
// the diagonal case), general_form.hpp (the full-matrix path), frequency_search.hpp (the search
// in ω) and check_phases.hpp (the phases below, each a function of its own).
#include <type_traits>

#include "firmware/passivity/admittance.hpp"
#include "firmware/passivity/check_inputs.hpp"
#include "firmware/passivity/check_phases.hpp"
#include "firmware/passivity/check_report.hpp"

namespace comanip::passivity {

// kFullMatrices: compile the path for full (non-diagonal) K_p, K_i, B and the 2n-port (host). The
// board's gains are diagonal (rcm_passivity.hpp's check_rcm passes false): without that path the
// check is ~40 % smaller in flash, and a full set or a two-port request is refused as input.
// kDiagnostics: compile what the report says beyond the verdict, the sampled-data warning (§5 of
// docs/passivity.md: a warning, never the gate) and the joint of each least dissipative
// direction. Without it (the board's gate, which acts on the verdict and reports what binds) the
// report's verdicts, margins, bounds, bindings and frequencies are the same, `sampled_*` stay
// unevaluated and the `joint` of a passing port is −1; a refused port names its joint, one
// eigenvector at the binding configuration (tests/unit/passivity/rcm_passivity_test.cpp compares
// both forms).
template <int n, class S, bool kFullMatrices = true, bool kDiagnostics = true, class InertiaFn>
Report<n, S> check(const LoopGains<n, S>& g, InertiaFn&& inertia, const CheckOptions<n, S>& opt,
                   const SampledLoop<n, S>* sampled = nullptr) {
  Report<n, S> rep;
  if ((rep.error = validate(g))) return rep;
  if ((rep.error = validate(opt))) return rep;
  // A malformed sampled model is an input error with or without the diagnostics: the same sets
  // are refused either way.
  if (opt.sampled && sampled != nullptr && (rep.error = validate(*sampled))) return rep;
  const bool do_sampled = kDiagnostics && opt.sampled && sampled != nullptr;
  const Normaliser<n, S> norm(g.damping);

  // 1. The integrator's residue.
  const detail::Residue residue = detail::integrator_residue<n, S>(g, norm, &rep.work);

  // The path: the affine closed forms for diagonal K_p, K_i, B; else the general one (host).
  const bool fast = detail::is_diagonal<n, S>(g.kp) && detail::is_diagonal<n, S>(g.ki) &&
                    detail::is_diagonal<n, S>(g.damping);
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
  using Eval = detail::Evaluator<n, S, kFullMatrices, std::remove_reference_t<InertiaFn>>;
  const Eval ev(inertia, g, opt, sampled, do_sampled, norm, fast, &rep.work);

  detail::SweepState<n, S> st;
  st.organ_flat = residue.ok;
  // 2–3. Block by block over the workspace grid: the configurations, then the sweeps there.
  const int configs = opt.workspace.configurations();
  detail::ConfigBlock<n, S> block;
  for (block.first = 0; block.first < configs; block.first += block.kBlock) {
    block.count = configs - block.first < block.kBlock ? configs - block.first : block.kBlock;
    if (const InputError e = detail::visit_configurations(ev, residue, block, st)) {
      rep.error = e;
      return rep;
    }
    detail::sweep_continuous(ev, residue, block, st);
    if (do_sampled) detail::sweep_sampled(ev, block, st);
  }

  // 4. The sweeps' interior minima.
  detail::refine_minima(ev, do_sampled, st);

  // 5. The verdicts (Y_e's limits are one: its ω-independent part R_e).
  detail::port_verdict<kDiagnostics>(ev, residue, st, Port::kSurgeon, st.lf_u, st.hf_u, st.sw_u, rep.surgeon);
  detail::port_verdict<kDiagnostics>(ev, residue, st, Port::kOrgan, st.lf_e, st.lf_e, st.sw_e, rep.organ);
  if (do_sampled) {
    detail::sampled_verdict(ev, Port::kSurgeon, st.sd_u, st.cross_u, rep.sampled_surgeon);
    detail::sampled_verdict(ev, Port::kOrgan, st.sd_e, st.cross_e, rep.sampled_organ);
  }
  if (opt.two_port) {
    rep.two_port.evaluated = true;
    rep.two_port.margin = st.tp.value;
    rep.two_port.omega_rad_s = st.tp.omega;
    rep.two_port.q = opt.workspace.point(st.tp.config);
  }
  return rep;
}

}  // namespace comanip::passivity
