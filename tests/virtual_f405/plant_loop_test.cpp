// The paper's setup through the board's own code (board_io.cpp on the virtual STM32F405, with the
// plant wired to its pins by F405Rig, f405_rig.hpp) against the same scenario through the
// law-level BoardRig (sim_host/lockstep/board_rig.hpp): the same application, the same plant,
// the same noise; the two differ only where the board's hardware path does (docs/virtual-board.md,
// "Agreement with the law-level rig"):
//   - the duties: each leg's compare is an integer of ARR = 4200, so the duty across a motor,
//     leg A − leg B, is off the law's by at most 2/4200 (each leg's compare within one count,
//     TheApplicationsDutiesLandOnTheLegsOfEachBridge); at 24 V that is 11 mV across a winding;
//   - the sample: none (each count is put on its pin as the voltage the ADC converts back to the
//     same count); its instant is the same (the update event, one per period) and so is the one
//     period of delay of the duties (preloaded compares);
//   - homing: by the index marks (AppConfig::index_position) instead of the law-level rig's
//     absolute pose, within one count of the plant's counter per joint.
// And a wiring error on the plant's side (an encoder's channels swapped, a motor's leads
// swapped) makes the loop visibly wrong. Each test in its own process (the board's state is static).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <vector>

#include "sim_host/lockstep/board_rig.hpp"
#include "sim_host/runner/plant_setup.hpp"
#include "sim_host/scenario/scenario_file.hpp"
#include "sim_host/board_f405/f405_rig.hpp"

namespace {

using namespace comanip::sim;
namespace app = comanip::app;
namespace law = comanip::law;

constexpr double kBringUp_s = 0.5;  // scenario_run.cpp's: the board comes up before t = 0

// The paper's scenario (scenarios/paper_beta_switch.toml) shortened: contact and the push over
// the first 2 s (the file's waypoints), β = 1, then 0.5 at 3 s, to 5 s. The encoders as the
// board's counters are: TIM2/TIM5 32 bits, TIM3/TIM4 16 (board/joint_ctrl_f405/README.md).
Scenario paper_short() {
  auto loaded = load_scenario_file(COMANIP_SCENARIO_DIR "/paper_beta_switch.toml");
  Scenario s = std::get<Scenario>(loaded);
  s.duration_s = 5.0;
  s.beta = BetaSchedule(1.0, {BetaChange{3.0, 0.5, 0.0, 0.0}});
  const std::array<std::uint8_t, 4> bits{32, 16, 16, 32};
  for (std::size_t j = 0; j < 4; ++j) s.law.config.encoders[j].counter_bits = bits[j];
  return s;
}

struct RunResult {
  bool up = false;
  std::string why;
  std::vector<std::array<float, 4>> duty;  // the duty applied each period
  std::vector<Eigen::Vector3d> tip;        // the tip's position each period
  // Means over the last 0.5 s of each β phase: |τ_e| / |τ_s| and the organ's force (N).
  std::array<double, 2> tau_ratio{}, organ_force_N{};
  std::uint32_t faults = 0;
  std::string state;
};

template <class Rig>
RunResult run(Rig& rig, const Scenario& s, const PlantSetup& setup) {
  RunResult r;
  r.up = rig.bring_up(0.0);
  r.why = rig.why();
  if (!r.up) return r;
  const double rate = static_cast<double>(s.law.config.control_rate_Hz);
  const long steps = std::lround(s.duration_s * rate);
  const double change_s = s.beta.changes().front().t_s;
  std::array<double, 2> ratio_sum{}, force_sum{};
  std::array<long, 2> n{};
  law::RcmParams staged = s.law;
  bool changed = false;
  for (long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) / rate;
    if (!changed && t >= change_s && !rig.commit_pending()) {
      staged.gains.beta = 0.5f;
      EXPECT_FALSE(rig.configure(staged));
      changed = true;
    }
    apply_organ_motion(s, setup, t, rig.plant());
    const std::size_t phase = t < change_s ? 0 : 1;
    const double phase_end = phase == 0 ? change_s : s.duration_s;
    if (t >= phase_end - 0.5) {
      const PlantTruth truth = rig.plant().truth();
      ratio_sum[phase] += truth.tau_e.norm() / std::max(1e-9, truth.tau_s.norm());
      force_sum[phase] += truth.organ_force_N.norm();
      ++n[phase];
    }
    rig.step();
    r.duty.push_back(rig.applied_duty());
    r.tip.push_back(rig.plant().tip_m());
  }
  for (std::size_t p = 0; p < 2; ++p) {
    r.tau_ratio[p] = ratio_sum[p] / static_cast<double>(std::max(1L, n[p]));
    r.organ_force_N[p] = force_sum[p] / static_cast<double>(std::max(1L, n[p]));
  }
  r.faults = rig.app().faults();
  r.state = app::state_name(rig.app().state());
  return r;
}

RunResult law_level(const Scenario& s) {
  PlantSetup setup = resolve_plant(s);
  setup.params.start_time_s = -kBringUp_s;
  BoardRig rig(s.law, RcmPlant(setup.params, s.initial_q));
  return run(rig, s, setup);
}

RunResult board_level(const Scenario& s, const F405Wiring& wiring = {}) {
  PlantSetup setup = resolve_plant(s);
  setup.params.start_time_s = -kBringUp_s;
  F405Rig rig(s.law, RcmPlant(setup.params, s.initial_q), wiring);
  RunResult r = run(rig, s, setup);
  EXPECT_TRUE(rig.mcu().violations().empty()) << rig.mcu().violations().front();
  return r;
}

// The duties' RMS difference over the run, all motors.
double duty_rms_difference(const RunResult& a, const RunResult& b) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < std::min(a.duty.size(), b.duty.size()); ++k) {
    for (std::size_t j = 0; j < 4; ++j) {
      const double d = static_cast<double>(a.duty[k][j]) - static_cast<double>(b.duty[k][j]);
      sum += d * d;
      ++n;
    }
  }
  return n == 0 ? 1e9 : std::sqrt(sum / static_cast<double>(n));
}

double duty_rms(const RunResult& a) {
  double sum = 0.0;
  for (const auto& d : a.duty) {
    for (const float x : d) sum += static_cast<double>(x) * static_cast<double>(x);
  }
  return a.duty.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(4 * a.duty.size()));
}

double max_tip_difference_m(const RunResult& a, const RunResult& b) {
  double m = 0.0;
  for (std::size_t k = 0; k < std::min(a.tip.size(), b.tip.size()); ++k) m = std::max(m, (a.tip[k] - b.tip[k]).norm());
  return m;
}

TEST(VirtualPlantLoop, ThePapersScenarioThroughTheBoardAgreesWithTheLawLevelRig) {
  const Scenario s = paper_short();
  const RunResult ref = law_level(s);
  ASSERT_TRUE(ref.up) << ref.why;
  const std::clock_t c0 = std::clock();
  const RunResult f405 = board_level(s);
  const double cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  ASSERT_TRUE(f405.up) << f405.why;
  ASSERT_EQ(f405.duty.size(), ref.duty.size());
  EXPECT_EQ(f405.faults, 0u);
  EXPECT_EQ(f405.state, "armed");
  const double duty_diff = duty_rms_difference(f405, ref);
  const double tip = max_tip_difference_m(f405, ref);
  std::printf("duty RMS difference %.3g (duty RMS %.3g); max tip difference %.3g m; board-level run %.2f s CPU\n",
              duty_diff, duty_rms(ref), tip, cpu_s);
  for (std::size_t p = 0; p < 2; ++p) {
    std::printf("phase %zu: |tau_e|/|tau_s| %.5f (law level %.5f); organ force %.5f N (law level %.5f N)\n", p,
                f405.tau_ratio[p], ref.tau_ratio[p], f405.organ_force_N[p], ref.organ_force_N[p]);
  }
  // Tolerances (docs/virtual-board.md, "Agreement"): the duty across a motor is off by at most
  // 1/4200 in each period (two legs each rounded to half a count, compare_for_duty); allowing the
  // loop's response to it as much again, the duties' RMS difference is within 2/4200. That
  // worst-case 1/4200 relative to the run's duty RMS (about 0.064) is a 0.4% error of the drive
  // voltage; the organ's force and the torque ratio are allowed 1%, and the tip the organ's
  // compliance times 1% of its force (600 N/m, 3 N: 50 µm).
  constexpr double kDutyCount = 1.0 / 4200.0;
  EXPECT_LT(duty_diff, 2.0 * kDutyCount);
  EXPECT_LT(tip, 50e-6);
  for (std::size_t p = 0; p < 2; ++p) {
    EXPECT_NEAR(f405.organ_force_N[p], ref.organ_force_N[p], 0.01 * ref.organ_force_N[p]) << "phase " << p;
    EXPECT_NEAR(f405.tau_ratio[p], ref.tau_ratio[p], 0.01 * ref.tau_ratio[p]) << "phase " << p;
    EXPECT_GT(f405.organ_force_N[p], 1.0) << "phase " << p << ": in contact, pushed";
  }
  // The paper's eq. (7): the organ's torque is β times the surgeon's (within the 5% the plant's
  // deliberate model error leaves, docs/simulation.md).
  EXPECT_NEAR(f405.tau_ratio[0], 1.0, 0.05);
  EXPECT_NEAR(f405.tau_ratio[1], 0.5, 0.025);
}

// A wiring error on the plant's side, the board's code and tables unchanged: the run is compared
// with the law-level one and must differ far beyond the agreement's tolerances (or the board
// must latch a fault).
void expect_visibly_wrong(const F405Wiring& wiring, const char* what) {
  const Scenario s = paper_short();
  const RunResult ref = law_level(s);
  ASSERT_TRUE(ref.up) << ref.why;
  const RunResult bad = board_level(s, wiring);
  const double tip = bad.up ? max_tip_difference_m(bad, ref) : 0.0;
  std::printf("%s: up %d (%s), faults 0x%x, state %s, max tip difference %.3g m, organ force %.3g / %.3g N\n", what,
              bad.up, bad.why.c_str(), bad.faults, bad.state.c_str(), tip, bad.organ_force_N[1], ref.organ_force_N[1]);
  const bool faulted = !bad.up || bad.faults != 0u;
  EXPECT_TRUE(faulted || tip > 20.0 * 50e-6) << what << ": the loop looks right";
}

TEST(VirtualPlantLoop, AnInvertedEncoderMakesTheLoopVisiblyWrong) {
  F405Wiring w;
  w.encoder_sign[1] = -1;  // joint 2's A and B swapped
  expect_visibly_wrong(w, "joint 2 encoder inverted");
}

TEST(VirtualPlantLoop, SwappedMotorLeadsMakeTheLoopVisiblyWrong) {
  F405Wiring w;
  w.motor_leads_swapped[0] = true;  // motor 1 turns the other way
  expect_visibly_wrong(w, "motor 1 leads swapped");
}

}  // namespace
