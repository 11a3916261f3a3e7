// comanip-passivity: the passivity gate of firmware/passivity/ on a gain set, from the command line.
// Exit 0: Y_u and Y_e positive real (the gate passes); 1: not; 2: bad input. See README.md.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "comanip_build_id.h"
#include "firmware/law/rcm_law.hpp"
#include "firmware/passivity/rcm_passivity.hpp"
#include "host_tools/passivity/gains_file.hpp"

namespace {

using namespace comanip;
using passivity::Condition;
using passivity::Port;

constexpr const char* kJointNames[4] = {"yaw", "pitch", "roll", "insertion"};
constexpr double kTwoPi = 6.28318530717958647692;

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string list(const std::array<float, 4>& a) {
  std::string s = "[";
  for (std::size_t j = 0; j < 4; ++j) s += (j ? " " : "") + fmt("%g", static_cast<double>(a[j]));
  return s + "]";
}

template <class V>
std::string qstr(const V& q) {
  std::string s = "q = [";
  for (int j = 0; j < 4; ++j) s += (j ? " " : "") + fmt("%.3f", static_cast<double>(q(j)));
  return s + "]";
}

std::string omega_str(double w) {
  if (w == 0.0) return "omega -> 0+";
  if (std::isinf(w)) return "omega -> inf";
  return "omega = " + fmt("%.4g", w) + " rad/s (" + fmt("%.4g", w / kTwoPi) + " Hz)";
}

std::string margin_str(double m) { return std::isinf(m) ? (m < 0 ? "-inf" : "+inf") : fmt("%.4g", m); }

template <class R>
void print_port(const char* title, Port port, const R& r) {
  std::printf("%-22s %s  worst margin %s at ", title, r.passive ? "PASSIVE    " : "NOT PASSIVE",
              margin_str(static_cast<double>(r.margin)).c_str());
  if (r.binding == Condition::kAllFrequencies) {
    std::printf("every omega");
  } else if (r.binding == Condition::kIntegratorResidue) {
    std::printf("s = 0");
  } else {
    std::printf("%s", omega_str(static_cast<double>(r.omega_rad_s)).c_str());
  }
  if (r.binding != Condition::kIntegratorResidue) std::printf(", %s", qstr(r.q).c_str());
  if (r.joint >= 0) std::printf(", joint %d (%s)", r.joint + 1, kJointNames[r.joint]);
  std::printf("\n%-22s binding: %s\n", "", passivity::describe(r.binding, port));
  if (r.binding == Condition::kHighFrequencyGrowth) {
    const double onset = static_cast<double>(r.growth_onset_rad_s);
    std::printf("%-22s (K_p differs on joints that M couples; the Hermitian part is indefinite above %s:\n"
                "%-22s  no such set is positive real, give coupled joints, e.g. yaw and roll, the same K_p)\n",
                "", std::isinf(onset) ? "no finite omega" : omega_str(onset).c_str(), "");
  } else if (r.binding != Condition::kIntegratorResidue) {
    std::printf("%-22s certified: margin >= %s over the whole workspace (the grid's, less what M(q) can do\n"
                "%-22s  between its configurations); the verdict is taken on this bound\n",
                "", margin_str(static_cast<double>(r.margin_bound)).c_str(), "");
  }
  std::printf("%-22s parts: omega -> 0+ %s, omega -> inf %s, sweep min %s at %s\n", "",
              margin_str(static_cast<double>(r.low_limit)).c_str(),
              margin_str(static_cast<double>(r.high_limit)).c_str(),
              margin_str(static_cast<double>(r.sweep_min)).c_str(),
              omega_str(static_cast<double>(r.sweep_omega_rad_s)).c_str());
}

template <class R>
void print_sampled(const char* title, const R& r, bool continuous_passive, double lowest_rad_s) {
  const bool ok = r.margin >= 0;
  std::printf("  %-21s %s, margin %s at %s, %s", title, ok ? "passive" : "not passive",
              margin_str(static_cast<double>(r.margin)).c_str(), omega_str(static_cast<double>(r.omega_rad_s)).c_str(),
              qstr(r.q).c_str());
  if (r.joint >= 0) std::printf(", joint %d (%s)", r.joint + 1, kJointNames[r.joint]);
  if (ok)
    std::printf("; passive up to Nyquist (%.4g Hz)\n", static_cast<double>(r.nyquist_rad_s) / kTwoPi);
  else if (static_cast<double>(r.passive_below_rad_s) <= lowest_rad_s)
    std::printf("; not passive down to the lowest frequency checked (%.4g Hz)%s\n", lowest_rad_s / kTwoPi,
                continuous_passive ? "" : ", like the continuous check");
  else
    std::printf("; passive below %.4g Hz%s\n", static_cast<double>(r.passive_below_rad_s) / kTwoPi,
                continuous_passive ? "" : " (the continuous check fails too)");
}

template <class S>
int run(const host::PassivityInput& in, passivity::GridPreset preset, bool two_port, bool sampled, bool verbose,
        int delay) {
  passivity::CheckOptions<4, S> opt = passivity::rcm_options<S>(in.params.config.arm, preset);
  opt.two_port = two_port;
  opt.sampled = sampled;
  opt.exact_sweep_minimum = true;  // show the sweep's own minimum too (same verdict and margin)
  passivity::LoopGains<4, S> g;
  {
    const passivity::LoopGains<4, double> gd = in.loop_gains();
    g.beta = static_cast<S>(gd.beta);
    g.kp = gd.kp.cast<S>();
    g.ki = gd.ki.cast<S>();
    g.damping = gd.damping.cast<S>();
    g.cutoff_rad_s = gd.cutoff_rad_s.cast<S>();
  }
  passivity::SampledLoop<4, S> sd = passivity::sampled_loop<4, S>(in.params.config);
  sd.delay_periods = delay;
  if (const passivity::InputError e = passivity::joint_range_input_error(in.params.config.arm)) {
    std::fprintf(stderr, "comanip-passivity: %s[%d]: %s\n", e.what, e.joint, passivity::describe(e.code));
    return 2;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const passivity::Report<4, S> rep = passivity::check<4, S>(g, passivity::RcmInertia<S>(in.params), opt, &sd);
  const auto t1 = std::chrono::steady_clock::now();
  if (rep.error) {
    std::fprintf(stderr, "comanip-passivity: %s%s%s: %s\n", rep.error.what, rep.error.joint >= 0 ? " row " : "",
                 rep.error.joint >= 0 ? std::to_string(rep.error.joint + 1).c_str() : "",
                 passivity::describe(rep.error.code));
    return 2;
  }
  // The verdict first: it is the gate's (Y_u and Y_e); what follows explains it, then the
  // information that is not part of it.
  const bool passive = rep.passive();
  std::printf("verdict: %s\n", passive ? "PASSIVE (Y_u and Y_e positive real with G(s)): the gate accepts this set"
                                       : "NOT PASSIVE: the gate refuses this set");
  const auto& w = opt.workspace;
  std::printf("grid: %d configurations (q1 %d, q2 %d, q3 %d, q4 %d points) x %d frequencies %.3g..%.3g rad/s; "
              "M(q) + N^2 J_rotor\n",
              w.configurations(), w.count[0], w.count[1], w.count[2], w.count[3], opt.frequencies.count(),
              static_cast<double>(opt.frequencies.lo_rad_s), static_cast<double>(opt.frequencies.hi_rad_s));
  std::printf("margin: lambda_min of (Y + Y^H) relative to (Y_r + Y_r^H), Y_r = (Ms + B)^-1: "
              "1 = the damped robot alone, 0 = lossless, < 0 = generates energy\n");
  print_port("Y_u (surgeon port):", Port::kSurgeon, rep.surgeon);
  print_port("Y_e (organ port):", Port::kOrgan, rep.organ);
  if (rep.two_port.evaluated || rep.sampled_surgeon.evaluated)
    std::printf("information (not part of the gate's verdict):\n");
  if (rep.two_port.evaluated) {
    std::printf("  %-21s %s, margin %s at %s, %s\n", "2-port [Yu Ye; Yu Ye]:",
                rep.two_port.margin >= -opt.tolerance ? "passive" : "not passive",
                margin_str(static_cast<double>(rep.two_port.margin)).c_str(),
                omega_str(static_cast<double>(rep.two_port.omega_rad_s)).c_str(), qstr(rep.two_port.q).c_str());
    std::printf("  %-21s (both ports share q-dot; for beta > 0 this 2n-port is passive at no omega > 0, and\n"
                "  %-21s  with Kp > 0 unbounded below as omega -> inf; docs/passivity.md §4)\n", "", "");
  }
  if (rep.sampled_surgeon.evaluated) {
    std::printf("  sampled data: T = %.4g us, %d period delay, zero-order hold, q-dot filter %.4g Hz, back-EMF "
                "b_e = [%.3g %.3g %.3g %.3g]\n",
                static_cast<double>(sd.period_s) * 1e6, sd.delay_periods,
                static_cast<double>(in.params.config.velocity_cutoff_Hz),
                static_cast<double>(sd.electrical_damping(0)), static_cast<double>(sd.electrical_damping(1)),
                static_cast<double>(sd.electrical_damping(2)), static_cast<double>(sd.electrical_damping(3)));
    const double lowest = static_cast<double>(opt.frequencies.lo_rad_s);
    print_sampled("Y_u sampled:", rep.sampled_surgeon, rep.surgeon.passive, lowest);
    print_sampled("Y_e sampled:", rep.sampled_organ, rep.organ.passive, lowest);
  }
  if (verbose) {
    std::printf("work: %ld M(q), %ld Hermitian 4x4 formed (%ld in closed form, %ld by the general eigenvalue routine), "
                "%ld Hermitian 8x8, %ld real symmetric 4x4; %.3f ms on this host (%s)\n",
                rep.work.inertia, rep.work.points, rep.work.closed_form, rep.work.hermitian, rep.work.hermitian_2n,
                rep.work.real_symmetric,
                std::chrono::duration<double, std::milli>(t1 - t0).count(), sizeof(S) == 4 ? "float" : "double");
  }
  return passive ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"comanip-passivity: is a gain set of the comanipulation law passive (Y_u and Y_e positive real,\n"
               "with the low-pass G(s) in the loop), over the reference arm's workspace? Defaults: reference_rcm_params().\n"
               "Exit 0 passive, 1 not passive, 2 bad input."};
  // The program, the project's version (CMake's project(... VERSION)) and the git state built.
  app.set_version_flag("--version", std::string("comanip-passivity ") + COMANIP_VERSION + " (git " + COMANIP_GIT_DESCRIBE + ")",
                       "print the program, its version and git commit, and exit");
  std::string gains_file, kp, ki, damping, cutoff, grid = "board", scalar = "double";
  double beta = std::nan(""), rate = std::nan(""), vcut = std::nan("");
  bool no_two_port = false, no_sampled = false, verbose = false;
  int delay = 1;
  app.add_option("--gains", gains_file, "TOML gains file ([gains], [controller]; a scenario or a board configuration file too: see docs/scenarios.md)");
  app.add_option("--beta", beta, "force scale beta, (0, 1]");
  app.add_option("--kp", kp, "K_p: one value or 4 comma-separated (diagonal)");
  app.add_option("--ki", ki, "K_i in 1/s: one value or 4");
  app.add_option("--damping", damping, "B in N.m.s/rad x3, N.s/m: one value or 4");
  app.add_option("--cutoff", cutoff, "G's cutoff in Hz: one value or 4");
  app.add_option("--rate", rate, "control rate in Hz (sampled-data model)");
  app.add_option("--velocity-cutoff", vcut, "q-dot estimate's low-pass cutoff in Hz (sampled-data model)");
  app.add_option("--grid", grid, "board (what the board runs) or fine (host cross-check)")
      ->check(CLI::IsMember({"board", "fine"}));
  app.add_option("--scalar", scalar, "double (host) or float (as on the board)")->check(CLI::IsMember({"double", "float"}));
  app.add_option("--delay", delay, "sampled-data model: periods from sample to applied duty (board: 1)")
      ->check(CLI::Range(0, 4));
  app.add_flag("--no-two-port", no_two_port, "skip the 2n-port information lines");
  app.add_flag("--no-sampled", no_sampled, "skip the sampled-data information lines");
  app.add_flag("-v,--verbose", verbose, "print the work done and the run time");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  host::PassivityInput in{law::reference_rcm_params(), {}, {}, {}};
  if (!gains_file.empty()) {
    const std::string err = host::load_gains_file(gains_file, in);
    if (!err.empty()) {
      std::fprintf(stderr, "comanip-passivity: %s\n", err.c_str());
      return 2;
    }
  }
  auto& g = in.params.gains;
  auto bad = [](const std::string& m) {
    std::fprintf(stderr, "comanip-passivity: %s\n", m.c_str());
    return 2;
  };
  if (!std::isnan(beta)) g.beta = static_cast<float>(beta);
  if (!kp.empty()) {
    if (auto e = host::parse_joint_list(kp, "kp", g.kp); !e.empty()) return bad(e);
    in.kp_full.reset();
  }
  if (!ki.empty()) {
    if (auto e = host::parse_joint_list(ki, "ki", g.ki_per_s); !e.empty()) return bad(e);
    in.ki_full.reset();
  }
  if (!damping.empty()) {
    if (auto e = host::parse_joint_list(damping, "damping", g.damping); !e.empty()) return bad(e);
    in.damping_full.reset();
  }
  if (!cutoff.empty())
    if (auto e = host::parse_joint_list(cutoff, "cutoff", g.filter_cutoff_Hz); !e.empty()) return bad(e);
  if (!std::isnan(rate)) {
    in.params.config.control_rate_Hz = static_cast<float>(rate);
    in.params.config.tick_rate_Hz = static_cast<float>(rate);
  }
  if (!std::isnan(vcut)) in.params.config.velocity_cutoff_Hz = static_cast<float>(vcut);
  if (const std::string e = host::check_ranges(in); !e.empty()) return bad(e);

  std::printf("gain set: beta = %g, kp = %s%s, ki = %s%s 1/s, damping = %s%s, cutoff = %s Hz; rate %g Hz, "
              "q-dot filter %g Hz\n",
              static_cast<double>(g.beta), list(g.kp).c_str(), in.kp_full ? " (full matrix)" : "",
              list(g.ki_per_s).c_str(), in.ki_full ? " (full matrix)" : "", list(g.damping).c_str(),
              in.damping_full ? " (full matrix)" : "", list(g.filter_cutoff_Hz).c_str(),
              static_cast<double>(in.params.config.control_rate_Hz),
              static_cast<double>(in.params.config.velocity_cutoff_Hz));
  const auto preset = grid == "fine" ? passivity::GridPreset::kFine : passivity::GridPreset::kBoard;
  if (scalar == "float") return run<float>(in, preset, !no_two_port, !no_sampled, verbose, delay);
  return run<double>(in, preset, !no_two_port, !no_sampled, verbose, delay);
}
