// `comanip-sim freqresp`'s measurement (sim_host/runner/freqresp.*) against numbers derived
// without it: the least-squares sine fit on a known sine, and the measured τ_e/(β τ_s) of the
// insertion joint against the linearised loop of tests/sim/linear_loop.hpp (docs/control-law.md's
// equations written as transfer functions), in simulated time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <string>
#include <variant>
#include <vector>

#include "sim_host/runner/freqresp.hpp"
#include "sim_host/runner/scenario_run.hpp"
#include "sim_host/runner/summary_output.hpp"
#include "sim_host/scenario/scenario_file.hpp"
#include "tests/sim/linear_loop.hpp"

namespace comanip::sim {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;

TEST(SineFit, RecoversAKnownSineOnTopOfAnOffsetAndATrend) {
  // y = A sin(ωt + φ) + c + d t/T_w, sampled at 10 kHz over 3 whole periods of 1.5 Hz: the four
  // terms are the model's own, so the fit must return them to rounding.
  const double f = 1.5, A = 0.7, phi = 0.4, c = 2.0, d = 0.3, rate = 1e4, window = 3.0 / f;
  SineFit<2> fit(f, window);
  const long n = std::lround(window * rate);
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / rate;
    fit.add(t, {A * std::sin(kTwoPi * f * t + phi) + c + d * t / window, -0.5 * A * std::cos(kTwoPi * f * t)});
  }
  const auto r = fit.solve();
  EXPECT_NEAR(r[0].amplitude, A, 1e-9);
  EXPECT_NEAR(r[0].phase_rad, phi, 1e-9);
  EXPECT_NEAR(r[0].offset, c, 1e-9);
  EXPECT_NEAR(r[0].residual_rms, 0.0, 1e-6);
  // −cos = sin(ωt − π/2): amplitude 0.35, phase −π/2.
  EXPECT_NEAR(r[1].amplitude, 0.5 * A, 1e-9);
  EXPECT_NEAR(r[1].phase_rad, -0.5 * M_PI, 1e-9);
}

TEST(SineFit, AHarmonicAndNoiseLeaveTheFundamentalAlone) {
  // Over whole periods the 3rd harmonic is orthogonal to sin, cos and the constant (not exactly
  // to the trend: its projection on t is ∫ t sin(3ωt) dt ≠ 0, small). A 3rd harmonic of 20 % and
  // a deterministic "noise" (a 2.37 kHz tone) move the amplitude by less than 0.5 %.
  const double f = 2.0, A = 1.0, rate = 1e4, window = 4.0 / f;
  SineFit<1> fit(f, window);
  const long n = std::lround(window * rate);
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / rate;
    fit.add(t, {A * std::sin(kTwoPi * f * t) + 0.2 * std::sin(3.0 * kTwoPi * f * t) + 0.1 * std::sin(kTwoPi * 2370.0 * t)});
  }
  const auto r = fit.solve();
  EXPECT_NEAR(r[0].amplitude, A, 5e-3);
  EXPECT_NEAR(r[0].phase_rad, 0.0, 5e-3);
  // What is left: the harmonic's and the tone's RMS, √(0.2² + 0.1²)/√2 = 0.158.
  EXPECT_NEAR(r[0].residual_rms, std::sqrt(0.2 * 0.2 + 0.1 * 0.1) / std::sqrt(2.0), 2e-3);
}

TEST(UnwrapPhases, APureDelayStaysADelayAboveHalfItsInverseFrequency) {
  // τ_e = β τ_s delayed by 40 ms: φ(f) = −360° · f · 0.04 s, each point measured alone in
  // (−180°, 180°], i.e. wrapped from 12.5 Hz up (−216° at 15 Hz reads +144°, a 26.7 ms lead).
  // Unwrapped along the default grid (at most 5 Hz apart) every delay reads 40 ms again. An
  // unresolved point (a garbage phase) is skipped and left as it was.
  constexpr double kDelay_s = 0.04;
  std::vector<FreqRespPoint> points;
  for (const double f : default_frequencies_Hz()) {
    FreqRespPoint p;
    p.frequency_Hz = f;
    for (FreqRespJoint& r : p.joint) {
      const double exact_deg = -360.0 * f * kDelay_s;
      r.phase_deg = exact_deg - 360.0 * std::floor((exact_deg + 180.0) / 360.0);  // into [−180, 180)
      if (r.phase_deg == -180.0) r.phase_deg = 180.0;
      r.delay_ms = -r.phase_deg / (360.0 * f) * 1e3;
      r.resolved = true;
    }
    points.push_back(p);
  }
  std::reverse(points.begin(), points.end());  // the order of the vector does not matter
  FreqRespPoint& twenty = *std::find_if(points.begin(), points.end(), [](const FreqRespPoint& p) { return p.frequency_Hz == 20.0; });
  twenty.joint[2].resolved = false;
  twenty.joint[2].phase_deg = 97.0;
  twenty.joint[2].delay_ms = -13.5;
  const FreqRespPoint& fifteen = *std::find_if(points.begin(), points.end(), [](const FreqRespPoint& p) { return p.frequency_Hz == 15.0; });
  ASSERT_NEAR(fifteen.joint[0].delay_ms, -26.667, 1e-3);  // wrapped: a lead before the unwrap
  unwrap_phases(points);
  for (const FreqRespPoint& p : points) {
    for (std::size_t j = 0; j < 4; ++j) {
      const FreqRespJoint& r = p.joint[j];
      if (!r.resolved) {
        EXPECT_EQ(r.phase_deg, 97.0);
        EXPECT_EQ(r.delay_ms, -13.5);
        continue;
      }
      EXPECT_NEAR(r.phase_deg, -360.0 * p.frequency_Hz * kDelay_s, 1e-9) << p.frequency_Hz << " Hz, joint " << j;
      EXPECT_NEAR(r.delay_ms, kDelay_s * 1e3, 1e-9) << p.frequency_Hz << " Hz, joint " << j;
    }
  }
}

// A tremor-like setup without Coulomb friction (the one nonlinearity the linear model leaves
// out; its effect is docs/feel.md's): the handle pushed 4 mm along the instrument over 2 s, a
// Kelvin–Voigt organ, the stiff hand of scenarios/tremor.toml.
Scenario insertion_scenario() {
  Scenario s;
  s.name = "freqresp_loop";
  for (auto& d : s.plant.drives) d.coulomb_friction = 0.0;
  s.plant.organ.law = ContactLaw::kKelvinVoigt;
  s.plant.organ.damping = 1.0;
  s.plant.organ.tangential_stiffness = 300.0;
  s.plant.organ.friction_coefficient = 2.0;
  s.plant.surgeon.stiffness_N_per_m = 5000.0;
  s.plant.surgeon.damping_Ns_per_m = 20.0;
  s.plant.surgeon.mass_kg = 0.3;
  s.hand_waypoints = {HandWaypointSpec{0.0, Eigen::Vector3d::Zero(), 0.0}, HandWaypointSpec{2.0, Eigen::Vector3d::Zero(), 0.004}};
  return s;
}

// The linear model's figures from the scenario's parameter values (data, not the classes).
test::InsertionLoop model_of(const Scenario& s) {
  const auto& d = s.plant.drives[3];
  const auto& g = s.law.gains;
  return {s.plant.arm.insertion_mass_kg + d.gear_ratio * d.gear_ratio * d.rotor_inertia_kgm2,
          d.viscous_friction,
          d.resistance_ohm,
          d.inductance_H,
          d.torque_constant_NmA,
          d.gear_ratio,
          s.plant.organ.stiffness,
          s.plant.organ.damping,
          static_cast<double>(g.beta),
          static_cast<double>(g.kp[3]),
          static_cast<double>(g.ki_per_s[3]),
          static_cast<double>(g.damping[3]),
          static_cast<double>(g.filter_cutoff_Hz[3]),
          static_cast<double>(s.law.config.velocity_cutoff_Hz),
          1.0 / static_cast<double>(s.law.config.control_rate_Hz)};
}

// Tolerances. What the linear model leaves out, and what it is worth here:
//  - the sensors' noise (0.6 count RMS a gauge) and ADC steps (9.8 mN): white against the sine,
//    the fit over ≥ 3 × 10⁴ samples averages them to ~√(2/n) ≈ 1 % of one sample's, < 0.02 dB;
//  - the encoder's 3.1 µm steps in q̇_est (the sine moves the tip by ≥ 20 counts): a quantisation
//    noise of the same kind;
//  - the other joints: an axial sine leaves yaw and pitch at rest to first order (the Coriolis
//    terms are quadratic in the speeds), and the plant's mass errors change only the constant
//    gravity feedforward;
//  - the law's recursions at z = e^{jωT} are exact; the plant's integration (semi-implicit Euler
//    at 10 kHz) is not in the model, an error of order ωT (1.3 % at 20 Hz) at most.
// Measured agreement (the test prints it) is within 0.06 dB and 0.25 ms (0.04° at 0.5 Hz) at
// every point. The tolerances: 0.12 dB (1.4 %), twice that; in delay 0.3 ms plus 0.25° of phase
// (the noise's share of a phase is about its share of the amplitude, 0.02 dB ≈ 0.13°), i.e.
// 1.7 ms at 0.5 Hz, 0.33 ms at 20 Hz. They still fail a missing physical term: without the drive's
// electrical term E (back-EMF through the lagged q̇_est, the winding's L) the model moves by
// 0.42–0.57 dB at 10–20 Hz and 0.8 ms at 5–10 Hz. The sampled-data details (the hold and delay
// H_d, the velocity filter F_v) move it by under 0.1 dB and 0.14 ms here: the test does not
// resolve them.
constexpr double kGainTolerance_dB = 0.12;
double delay_tolerance_ms(double f_Hz) { return 0.3 + 0.25 / 360.0 / f_Hz * 1e3; }

void expect_matches_linear_loop(double stiffness, double beta, double cutoff_Hz) {
  FreqRespGrid grid;
  grid.stiffness = {stiffness};
  grid.beta = {beta};
  grid.cutoff_Hz = {cutoff_Hz};
  grid.direction = SineDirection::kAxial;
  std::string error;
  auto cases = freqresp_cases(insertion_scenario(), grid, false, &error);
  ASSERT_TRUE(error.empty()) << error;
  ASSERT_EQ(cases.size(), 1u);
  ASSERT_FALSE(cases[0].refused) << "the gate refuses the reference gains at beta " << beta;
  const test::InsertionLoop model = model_of(cases[0].scenario);
  for (const double f : {0.5, 1.5, 5.0, 10.0, 20.0}) {
    const FreqRespPoint p = measure_frequency(cases[0].scenario, grid, f, cases[0].push_scale);
    ASSERT_TRUE(p.error.empty()) << p.error;
    const FreqRespJoint& r = p.joint[3];
    ASSERT_TRUE(r.resolved) << f << " Hz";
    const std::complex<double> h = test::organ_over_surgeon(model, f) / beta;
    const double model_dB = 20.0 * std::log10(std::abs(h));
    const double model_delay_ms = -std::arg(h) / (kTwoPi * f) * 1e3;
    std::printf("k %g beta %g fc %g, %5.1f Hz: measured %+7.3f dB %+8.3f ms, linear loop %+7.3f dB %+8.3f ms\n", stiffness,
                beta, cutoff_Hz, f, r.gain_dB, r.delay_ms, model_dB, model_delay_ms);
    EXPECT_NEAR(r.gain_dB, model_dB, kGainTolerance_dB) << f << " Hz";
    EXPECT_NEAR(r.delay_ms, model_delay_ms, delay_tolerance_ms(f)) << f << " Hz";
  }
}

TEST(FreqRespLoop, SoftOrganBetaOneMatchesTheLinearisedLoop) { expect_matches_linear_loop(800.0, 1.0, 2.5); }

TEST(FreqRespLoop, StiffOrganBetaLowMatchesTheLinearisedLoop) { expect_matches_linear_loop(1e4, 0.3, 2.0); }

// `comanip-sim run`'s summary (RunSummary::feel) on a run with the motion and tremor of issue 16
// (0.5 Hz and 1.5 Hz of 0.5 and 0.3 mm along the instrument on a 4 mm push, 10 Hz tremor of
// 0.1 mm RMS): the worst transparency error over the motion's two peaks and the 8–12 Hz
// attenuation against the linearised loop at those frequencies. The tolerances add to the loop
// test's the summary's own approximations: the Hann window's leakage between the two peaks, 1 Hz
// apart in a 10 s window (side lobes below −50 dB there: < 0.03 dB), and the waypoints' straight
// segments every 10 ms (the sine's harmonics at 100 Hz and up, outside both bands).
Scenario feel_scenario(double stiffness, double push_m) {
  Scenario s = insertion_scenario();
  s.duration_s = 20.0;
  s.plant.organ.stiffness = stiffness;
  s.law.gains.filter_cutoff_Hz.fill(2.5f);
  s.plant.surgeon.tremor_rms_m = 1e-4;
  s.plant.surgeon.tremor_frequency_Hz = 10.0;
  s.tremor_along_instrument = true;
  s.hand_waypoints = {HandWaypointSpec{0.0, Eigen::Vector3d::Zero(), 0.0}, HandWaypointSpec{2.0, Eigen::Vector3d::Zero(), push_m}};
  for (double t = 3.0; t <= s.duration_s + 1e-9; t += 0.01) {
    const double u = t - 3.0;
    s.hand_waypoints.push_back(HandWaypointSpec{
        t, Eigen::Vector3d::Zero(), push_m + 5e-4 * std::sin(kTwoPi * 0.5 * u) + 3e-4 * std::sin(kTwoPi * 1.5 * u)});
  }
  return s;
}

void expect_feel_matches_linear_loop(const Scenario& s) {
  const double stiffness = s.plant.organ.stiffness;
  const RunResult r = run_scenario(s);
  ASSERT_TRUE(r.error.empty()) << r.error;
  const FeelSummary& f = r.summary.feel;
  ASSERT_TRUE(f.present) << f.why_not;
  const FeelJoint& j4 = f.joint[3];
  ASSERT_TRUE(j4.motion);
  ASSERT_TRUE(j4.tremor);
  EXPECT_EQ(j4.peaks, 2);
  const test::InsertionLoop model = model_of(s);
  double worst_dB = 0.0, worst_ms = 0.0;
  for (const double fr : {0.5, 1.5}) {
    const std::complex<double> h = test::organ_over_surgeon(model, fr);
    const double dB = 20.0 * std::log10(std::abs(h)), ms = -std::arg(h) / (kTwoPi * fr) * 1e3;
    if (std::fabs(dB) > std::fabs(worst_dB)) worst_dB = dB;
    if (std::fabs(ms) > std::fabs(worst_ms)) worst_ms = ms;
  }
  const double attenuation_dB = -20.0 * std::log10(std::abs(test::organ_over_surgeon(model, 10.0)));
  std::printf("k %g: run summary: worst %+.3f dB (at %.2f Hz), worst delay %+.2f ms (at %.2f Hz), 8-12 Hz %.2f dB below; "
              "linear loop: %+.3f dB, %+.2f ms, %.2f dB\n",
              stiffness, j4.worst_gain_dB, j4.worst_gain_at_Hz, j4.worst_delay_ms, j4.worst_delay_at_Hz, j4.attenuation_dB, worst_dB,
              worst_ms, attenuation_dB);
  EXPECT_NEAR(j4.worst_gain_dB, worst_dB, 0.15);
  EXPECT_NEAR(j4.worst_delay_ms, worst_ms, delay_tolerance_ms(j4.worst_delay_at_Hz));
  EXPECT_NEAR(j4.attenuation_dB, attenuation_dB, 0.15);
}

TEST(FeelSummary, RunFiguresMatchTheLinearisedLoop) { expect_feel_matches_linear_loop(feel_scenario(800.0, 0.004)); }

// The same motion on a push of 0.2 mm: the motion's 0.8 mm of peak pulls the hand back past the
// organ's surface, so the tip lifts off each cycle and τ_e is zero there. The summary then gives no
// ratio (it would be −∞ dB at the lift-offs' samples) and says why, in the text and the JSON.
TEST(FeelSummary, ARunWhoseTipLiftsOffReportsNoFeelAndSaysWhy) {
  const RunResult r = run_scenario(feel_scenario(800.0, 0.0002));
  ASSERT_TRUE(r.error.empty()) << r.error;
  const FeelSummary& f = r.summary.feel;
  EXPECT_TRUE(f.wanted);
  EXPECT_FALSE(f.present);
  EXPECT_NE(f.why_not.find("the tip is off the organ in "), std::string::npos) << f.why_not;
  EXPECT_NE(summary_table(r.summary).find("feel under motion: not measured: the tip is off the organ"), std::string::npos);
}

// The design range's soft end (issue targets: organs of 1e2 to 1e5 N/m): the shipped scenario
// tremor_motion_soft_organ.toml as it is, but for the drives' Coulomb friction (the one
// nonlinearity the linear model leaves out): the summary's figures still follow the linearised
// loop, with the scenario's own hand.
TEST(FeelSummary, TheShippedSoftOrganMatchesTheLinearisedLoop) {
  for (const char* file : {"tremor_motion_soft_organ.toml"}) {
    const ScenarioOrError loaded = load_scenario_file(std::string(COMANIP_SCENARIO_DIR) + "/" + file);
    ASSERT_TRUE(std::holds_alternative<Scenario>(loaded)) << std::get<ScenarioError>(loaded).text();
    Scenario s = std::get<Scenario>(loaded);
    for (auto& d : s.plant.drives) d.coulomb_friction = 0.0;
    std::printf("%s\n", file);
    expect_feel_matches_linear_loop(s);
  }
}

}  // namespace
}  // namespace comanip::sim
