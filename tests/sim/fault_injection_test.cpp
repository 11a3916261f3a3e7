// Fault injection in closed loop (docs/safety.md, the catalogue): each kind of [[faults]] event is
// injected into the simulated plant, sensors, encoders or inputs (sim_host/runner/
// fault_injection.hpp) while the board's application code (firmware/app JointController) runs
// armed on the plant in lockstep, in simulated time, as `comanip-sim run` does. For each kind:
//   (a) detected within the time docs/safety.md states for it;
//   (b) the safe state from that step on (bridges braking, brake engaged, state fault);
//   (c) the catalogue's fault bit latched, and still latched at the end, after the cause is gone;
//   (d) the force at the surgeon's hand and on the organ during the reaction within a bound
//       derived from the plant's physics (see `ReactionBound` below), not from a run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "sim_host/lockstep/board_rig.hpp"
#include "sim_host/runner/plant_setup.hpp"
#include "sim_host/scenario/scenario.hpp"
#include "sim_host/scenario/scenario_file.hpp"

using namespace comanip;
using namespace comanip::sim;

namespace {

constexpr double kInject_s = 0.5;  // the arm has settled on the organ by then (grasp at t = 0)
constexpr double kCause_s = 0.1;   // how long a lasting cause is present
constexpr double kRate_Hz = 10000.0;
constexpr double kPeriod_s = 1.0 / kRate_Hz;

// The test's world: the tip resting 2 mm deep in an organ of stiffness K_o, the surgeon's hand a
// spring K_h holding the handle still with a 1 N push along the instrument. Neither has damping or
// mass, and the organ no tangential spring or friction, so that the two forces are exactly
//   F_hand  = push + K_h (x_target − x_handle),      F_organ = K_o δ n (δ > 0)
// and a bound on the handle's and the tip's displacement is a bound on the forces.
constexpr double kHandStiffness = 3000.0;  // N/m
constexpr double kOrganStiffness = 1000.0; // N/m

Scenario base_scenario(double duration_s) {
  Scenario s;
  s.name = "fault_injection_test";
  s.duration_s = duration_s;
  s.seed = 7;
  s.organ_placement.initial_indentation_m = 0.002;
  s.plant.organ.stiffness = kOrganStiffness;
  s.plant.organ.damping = 0.0;
  s.plant.organ.tangential_stiffness = 0.0;
  s.plant.organ.friction_coefficient = 0.0;
  s.plant.organ.lateral_damping = 0.0;
  s.plant.surgeon.stiffness_N_per_m = kHandStiffness;
  s.plant.surgeon.damping_Ns_per_m = 0.0;
  s.plant.surgeon.mass_kg = 0.0;
  s.push_axial_N = 1.0;
  return s;
}

struct StepRecord {
  double t = 0.0;
  app::BoardOutputs out;
  bool plant_brake = false;
  Eigen::Vector3d hand_N, organ_N;
  Eigen::Vector4d q, current_A;
  Eigen::Vector3d tip_m, handle_m;
  double kinetic_J = 0.0;
};

struct Trace {
  std::vector<StepRecord> steps;
  std::vector<FaultReport> reports;
  double last_host_frame_before_s = -1.0;  // the modelled host's last frame before the silence
  RcmPlantParams plant;
  Eigen::Vector4d external_load = Eigen::Vector4d::Zero();  // the largest joint_push load
  std::uint32_t faults_at_end = 0;
  app::State state_at_end = app::State::kBoot;
  std::uint32_t first_fault = 0;
};

// As run_scenario (sim_host/runner/scenario_run.cpp): the plant resolved from the scenario, the
// board brought up from t = −0.5 s, then stepped; every step recorded with the plant's truth.
// The organ is brought to the tip once the board has tared (0.5 mm clear of it until then): the
// tare is taken with nothing touching, so the sensors' zero is the true one (a tare under the
// organ's 2 N would leave sensor 1 reading 2 N short, a wrong sensor that sensor_residual catches).
// The organ's place for the bring-up (0.5 mm clear of the tip): the surface it moves to after.
Eigen::Vector3d organ_clear_for_the_tare(const Scenario& s, PlantSetup& setup) {
  const Eigen::Vector3d surface = setup.params.organ.surface_point_m;
  setup.params.organ.surface_point_m =
      surface - (s.organ_placement.initial_indentation_m + 0.0005) * setup.organ_normal;
  return surface;
}

Trace run(Scenario s, const app::AppConfig& config = app::AppConfig{}) {
  PlantSetup setup = resolve_plant(s);
  setup.params.start_time_s = -0.5;
  const Eigen::Vector3d surface = organ_clear_for_the_tare(s, setup);
  BoardRig rig(s.law, RcmPlant(setup.params, s.initial_q), config);
  rig.set_faults(s.faults);
  Trace tr;
  EXPECT_TRUE(rig.bring_up(0.0)) << rig.why();
  rig.plant().organ().params().surface_point_m = surface;
  const long steps = std::lround(s.duration_s * kRate_Hz);
  for (long k = 0; k < steps; ++k) {
    StepRecord r;
    r.t = static_cast<double>(k) / kRate_Hz;
    const RcmPlant& p = rig.plant();
    const PlantTruth truth = p.truth();  // at the sample's instant, as the runner takes it
    r.hand_N = truth.surgeon_force_N;
    r.organ_N = truth.organ_force_N;
    r.q = p.q();
    r.current_A = p.current_A();
    r.tip_m = p.tip_m();
    r.kinetic_J = p.kinetic_energy_J();
    r.handle_m = r.tip_m - p.params().arm.handle_to_tip_m * (r.tip_m.normalized());
    if (r.t < kInject_s) tr.last_host_frame_before_s = rig.faults().last_host_frame_s();
    r.out = rig.step();
    r.plant_brake = rig.plant().brake_engaged();
    tr.steps.push_back(r);
  }
  tr.reports = rig.faults().reports();
  for (const FaultEvent& e : s.faults)
    if (e.kind == FaultKind::kJointPush) tr.external_load(e.joint) += e.load;
  tr.plant = rig.plant().params();
  tr.faults_at_end = rig.app().faults();
  tr.state_at_end = rig.app().state();
  tr.first_fault = rig.app().first_fault();
  return tr;
}

// (d) The bound. From the step the safe state is in force (the detection step: the brake output
// and the bridges' braking act at once), each joint j is held by the plant's brake, a spring of
// stiffness k_j to where it engaged, slipping at its holding torque h_j (sim_host/plant/
// rcm_plant.hpp). Two parts of joint j's travel from there:
//   - the spring's: under any load it holds, a spring loaded by a step stays within twice its
//     static deflection (undamped worst case), |Δq_j| ≤ 2 h_j / k_j;
//   - the slip's, if the arm still moves: the brake then dissipates at least (h_j − L_j) per unit
//     of slip, L_j the load it holds (the external load on the joint plus what the drive carried
//     before the fault, k_t N |i_j|: gravity and the hand's and organ's shares). What can make it
//     slip is the kinetic energy T_0 at the detection and what the braked windings still give:
//     with the low sides on, a winding has no source (0 = L i di/dt + R i² + e i), so the work
//     its motor does from then on, ∫ e i dt, is at most its stored ½ L_w i², i the largest
//     current after the detection (a shorted winding's current decays over L/R; its torque can
//     exceed h_j meanwhile). So the slip is within (T_0 + Σ ½ L_w i²) / (h_j − L_j) (the hand's
//     and organ's springs only take more of it).
// Every rotation axis of the RCM arm passes through the fulcrum (the origin of F_r), so a rotation
// Δq moves a point at distance r from the fulcrum by at most r |Δq|; the insertion moves every
// point of the instrument by |Δq_4|. Hence the handle (distance r_h) and the tip (r_t) move by at
// most δ_x = r (|Δq_1| + |Δq_2| + |Δq_3|) + |Δq_4|, and the forces by at most K_h δ_handle and
// K_o δ_tip from their values at the detection step.
struct ReactionBound {
  double hand_N = 0.0;
  double organ_N = 0.0;
};

ReactionBound reaction_bound(const RcmPlantParams& p, const StepRecord& at_detection, const StepRecord& before_fault,
                             const Eigen::Vector4d& current_after_A, const Eigen::Vector4d& external_load) {
  double windings_J = 0.0;
  for (int j = 0; j < 4; ++j)
    windings_J += 0.5 * p.drives[static_cast<std::size_t>(j)].inductance_H * current_after_A(j) * current_after_A(j);
  Eigen::Vector4d dq;
  for (int j = 0; j < 4; ++j) {
    const auto& d = p.drives[static_cast<std::size_t>(j)];
    const double load = std::fabs(external_load(j)) +
                        d.torque_constant_NmA * d.gear_ratio * std::fabs(before_fault.current_A(j));
    EXPECT_LT(load, p.brake_holding(j)) << "joint " << j + 1 << ": the bound assumes the brake holds its load";
    dq(j) = 2.0 * p.brake_holding(j) / p.brake_stiffness(j) +
            (at_detection.kinetic_J + windings_J) / (p.brake_holding(j) - load);
  }
  // r at the detection, + 1 mm: the points move by δ_x (well under a millimetre) meanwhile.
  const double r_h = at_detection.handle_m.norm() + 1e-3;
  const double r_t = at_detection.tip_m.norm() + 1e-3;
  const double rot = dq(0) + dq(1) + dq(2);
  ReactionBound b;
  b.hand_N = at_detection.hand_N.norm() + p.surgeon.stiffness_N_per_m * (r_h * rot + dq(3));
  b.organ_N = at_detection.organ_N.norm() + p.organ.stiffness * (r_t * rot + dq(3));
  return b;
}

struct Measured {
  double detected_s = -1.0;
  double hand_peak_N = 0.0, organ_peak_N = 0.0;
  ReactionBound bound;
};

// (a)–(d) for one injected event; `latest_s` is the latest detection time docs/safety.md allows,
// `earliest_s` the earliest the physics allows (a detection before its cause is a false trip).
Measured check(const Trace& tr, std::uint32_t expected_bit, double earliest_s, double latest_s) {
  Measured m;
  const std::size_t n = tr.steps.size();
  std::size_t d = n;
  for (std::size_t k = 0; k < n; ++k) {
    if ((tr.steps[k].out.faults & expected_bit) != 0u) {
      d = k;
      break;
    }
  }
  if (d == n) {
    ADD_FAILURE() << "(a) " << app::fault_name(expected_bit) << " never latched; latched at the end: "
                  << fault_names(tr.faults_at_end);
    return m;
  }
  m.detected_s = tr.steps[d].t;
  // No other fault before the injection: the board was healthy until then.
  EXPECT_EQ(d > 0 ? tr.steps[d - 1].out.faults : 0u, 0u) << "a fault latched before the detection";
  EXPECT_GE(m.detected_s, earliest_s - 1e-9) << "(a) latched before its cause";
  EXPECT_LE(m.detected_s, latest_s + 1e-9) << "(a) detected later than docs/safety.md states";
  // (b) and (c), from the detection step to the end (the cause has gone by then).
  bool safe = true, latched = true;
  for (std::size_t k = d; k < n; ++k) {
    const app::BoardOutputs& o = tr.steps[k].out;
    safe = safe && !o.motor_enable && o.safe_state && o.brake_engaged && o.state == app::State::kFault &&
           tr.steps[k].plant_brake;
    for (const float duty : o.duty) safe = safe && duty == 0.0f;
    latched = latched && (o.faults & expected_bit) != 0u;
  }
  EXPECT_TRUE(safe) << "(b) not in the safe state throughout the reaction";
  EXPECT_TRUE(latched) << "(c) the bit did not stay latched";
  EXPECT_NE(tr.faults_at_end & expected_bit, 0u) << "(c) not latched at the end";
  EXPECT_EQ(tr.state_at_end, app::State::kFault);
  // (d) over the reaction.
  const auto before = static_cast<std::size_t>(std::lround(kInject_s * kRate_Hz)) - 1u;
  Eigen::Vector4d current_after = Eigen::Vector4d::Zero();
  for (std::size_t k = d; k < n; ++k) current_after = current_after.cwiseMax(tr.steps[k].current_A.cwiseAbs());
  m.bound = reaction_bound(tr.plant, tr.steps[d], tr.steps[before], current_after, tr.external_load);
  for (std::size_t k = d; k < n; ++k) {
    m.hand_peak_N = std::max(m.hand_peak_N, tr.steps[k].hand_N.norm());
    m.organ_peak_N = std::max(m.organ_peak_N, tr.steps[k].organ_N.norm());
  }
  EXPECT_LE(m.hand_peak_N, m.bound.hand_N) << "(d) hand force beyond its bound";
  EXPECT_LE(m.organ_peak_N, m.bound.organ_N) << "(d) organ force beyond its bound";
  // The report the summary prints says the same.
  for (const FaultReport& r : tr.reports) {
    if ((expected_faults(r.event) & expected_bit) != 0u) {
      EXPECT_NEAR(r.detected_s, m.detected_s, 1e-9);
      EXPECT_NE(r.latched_then & expected_bit, 0u);
    }
  }
  // Before the detection the law still drives (on the faulty reading, for the sensor faults):
  // printed for the record, not bounded here (the bound above holds from the safe state on).
  double hand_before = 0.0, organ_before = 0.0;
  for (std::size_t k = static_cast<std::size_t>(std::lround(kInject_s * kRate_Hz)); k < d; ++k) {
    hand_before = std::max(hand_before, tr.steps[k].hand_N.norm());
    organ_before = std::max(organ_before, tr.steps[k].organ_N.norm());
  }
  std::printf("  [%s] injected at %.4f s, detected at %.4f s (+%.1f ms, allowed +%.1f ms); "
              "hand peak %.3f N (bound %.3f), organ peak %.3f N (bound %.3f)",
              app::fault_name(expected_bit), kInject_s, m.detected_s, 1e3 * (m.detected_s - kInject_s),
              1e3 * (latest_s - kInject_s), m.hand_peak_N, m.bound.hand_N, m.organ_peak_N, m.bound.organ_N);
  if (m.detected_s > kInject_s + 0.5 * kPeriod_s) {
    std::printf("; before the detection: hand %.3f N, organ %.3f N\n", hand_before, organ_before);
  } else {
    std::printf("\n");
  }
  return m;
}

FaultEvent event(FaultKind kind) {
  FaultEvent e;
  e.t_s = kInject_s;
  e.kind = kind;
  e.duration_s = kCause_s;
  return e;
}

Trace run_one(const FaultEvent& e, double duration_s = 1.0) {
  Scenario s = base_scenario(duration_s);
  s.faults.push_back(e);
  return run(s);
}

// The stuck-gauge and frozen detectors' time (AppConfig::frozen_time_s, docs/safety.md).
constexpr double kFrozen_s = 0.05;

}  // namespace

// The base scenario without a fault: nothing latches (the tests below would otherwise prove
// nothing about their own fault).
TEST(FaultInjection, WithoutAFaultNothingLatches) {
  const Trace tr = run(base_scenario(1.0));
  EXPECT_EQ(tr.faults_at_end, 0u) << fault_names(tr.faults_at_end);
  EXPECT_EQ(tr.state_at_end, app::State::kArmed);
}

// Sensor saturation: a gauge at a rail is caught in the step that reads it (one step).
TEST(FaultInjection, SensorSaturationLatchesInItsStep) {
  for (const bool high : {true, false}) {
    for (const int sensor : {0, 1}) {
      FaultEvent e = event(FaultKind::kSensorSaturation);
      e.sensor = sensor;
      e.gauge = 2;
      e.rail_high = high;
      const std::uint32_t bit = sensor == 0 ? app::kFaultSensor1Saturated : app::kFaultSensor2Saturated;
      check(run_one(e), bit, kInject_s, kInject_s);
    }
  }
}

// Cable off, pulled up or down: every input at a rail, saturation in one step. Pulled to
// mid-range: all six hold, frozen after frozen_time_s (their last change is the jump to mid).
TEST(FaultInjection, CableOffToARailSaturatesAndToMidRangeFreezes) {
  FaultEvent e = event(FaultKind::kCableOff);
  e.sensor = 1;
  e.pull = FaultEvent::Pull::kUp;
  check(run_one(e), app::kFaultSensor2Saturated, kInject_s, kInject_s);
  e.pull = FaultEvent::Pull::kDown;
  check(run_one(e), app::kFaultSensor2Saturated, kInject_s, kInject_s);
  e.pull = FaultEvent::Pull::kMid;
  // Mid-range reads about the bias: sensor 2 then reports nearly no wrench (the surgeon's push and
  // its carried weight gone), which the arm's dynamics do not show: sensor_residual latches first,
  // and the frozen detector 50 ms after the jump.
  const Trace mid = run_one(e);
  check(mid, app::kFaultSensorResidual, kInject_s, kInject_s + kFrozen_s + kPeriod_s);
  EXPECT_NE(mid.faults_at_end & app::kFaultSensor2Frozen, 0u);
  app::AppConfig no_residual;
  no_residual.residual_threshold = {0.0f, 0.0f, 0.0f, 0.0f};
  Scenario s = base_scenario(1.0);
  s.faults.push_back(e);
  check(run(s, no_residual), app::kFaultSensor2Frozen, kInject_s + kFrozen_s - kPeriod_s, kInject_s + kFrozen_s + kPeriod_s);
}

// One gauge stuck among live ones: sensor_frozen frozen_time_s after its last change (at or
// before the injection: the held value is the reading at t_s).
TEST(FaultInjection, OneStuckGaugeLatchesFrozenWithinFrozenTime) {
  for (const int sensor : {0, 1}) {
    FaultEvent e = event(FaultKind::kGaugeStuck);
    e.sensor = sensor;
    e.gauge = 4;
    const std::uint32_t bit = sensor == 0 ? app::kFaultSensor1Frozen : app::kFaultSensor2Frozen;
    // Earliest: the gauge may have held its count for a few samples before t_s by chance (p₀ =
    // 0.58 a sample at 0.62 count of noise: 20 samples, 2 ms, has probability 2e-5).
    check(run_one(e), bit, kInject_s + kFrozen_s - 0.002, kInject_s + kFrozen_s + kPeriod_s);
  }
}

// All six gauges stuck (a dead ADC): the same time.
TEST(FaultInjection, AllSixGaugesStuckLatchFrozenWithinFrozenTime) {
  FaultEvent e = event(FaultKind::kSensorFrozen);
  e.sensor = 0;
  check(run_one(e), app::kFaultSensor1Frozen, kInject_s + kFrozen_s - 0.002, kInject_s + kFrozen_s + kPeriod_s);
}

// Encoder jump or count loss above the bound (236.58 counts a step): latched in its step. Below
// the bound it is not detected (the catalogue says so): 200 counts latch nothing.
TEST(FaultInjection, EncoderJumpOrCountLossAboveTheBoundLatchesInItsStep) {
  for (const std::int64_t counts : {500, -300}) {
    FaultEvent e = event(FaultKind::kEncoderJump);
    e.joint = 1;
    e.counts = counts;
    e.duration_s = -1.0;
    const Trace tr = run_one(e);
    check(tr, app::kFaultEncoderJump, kInject_s, kInject_s);
    // The reference is dropped: a clear would go back to homing (docs/safety.md).
  }
  FaultEvent small = event(FaultKind::kEncoderJump);
  small.joint = 1;
  small.counts = 200;
  small.duration_s = -1.0;
  EXPECT_EQ(run_one(small).faults_at_end & app::kFaultEncoderJump, 0u) << "below the bound, as documented";
}

// Joint limit: an external load pulls the insertion out past its range (0.02 m) less the margin
// (5 mm). Latched in the step the board's reading of the joint crosses 0.015 m: the test allows
// the plant's joint to be within two encoder counts (6.1 µm) of that on either side.
TEST(FaultInjection, JointPushedPastItsLimitLatchesWhenItCrossesTheMargin) {
  Scenario s = base_scenario(1.0);
  s.initial_q(3) = 0.025;  // the tip 25 mm in, near the start of the range (0.02 m)
  // A light hold (300 N/m: 3 N at the limit), so that the handle's sensor does not saturate first.
  s.plant.surgeon.stiffness_N_per_m = 300.0;
  FaultEvent e = event(FaultKind::kJointPush);
  e.joint = 3;
  e.load = -20.0;  // N, pulling the instrument out
  e.duration_s = 0.3;
  s.faults.push_back(e);
  // A load on a joint that the sensors do not see is what the sensor-residual observer catches
  // first, before the joint moves far: |d| = 20 N against θ = 0.85 N, within
  // ln(|d| / (|d| − 2θ)) / K_O + the persistence (as for sensor_offset below); the joint limit is
  // checked here with that detector off.
  const Trace caught = run(s);
  {
    const app::AppConfig c{};
    const double th = static_cast<double>(c.residual_threshold[3]);
    const double latest = kInject_s + std::log(20.0 / (20.0 - 2.0 * th)) / static_cast<double>(c.residual_gain_per_s) +
                          static_cast<double>(c.residual_persistence_s) + kPeriod_s;
    check(caught, app::kFaultSensorResidual, kInject_s, latest);
  }
  app::AppConfig no_residual;
  no_residual.residual_threshold = {0.0f, 0.0f, 0.0f, 0.0f};
  const Trace tr = run(s, no_residual);
  const double limit_m = 0.02 - 0.005, count_m = 2.0 * 3.07e-6;
  double first_beyond = -1.0, first_near = -1.0;
  for (const StepRecord& r : tr.steps) {
    if (first_near < 0.0 && r.q(3) < limit_m + count_m) first_near = r.t;
    if (first_beyond < 0.0 && r.q(3) < limit_m - count_m) first_beyond = r.t;
  }
  ASSERT_GT(first_beyond, 0.0) << "the load did not drive the joint past its limit";
  // Its force bound counts from the detection, once braked: the brake (50 N) holds the 20 N load.
  check(tr, app::kFaultJointLimit, first_near, first_beyond);
}

// Over-current: joint 2's winding shorted (4 Ω down to 0.1 Ω) under the duty that held the
// pitch against gravity (0.7 A) draws more than the 3 A limit; latched in the step after the true
// current first exceeds it (by one count of the current sense, 2.4 mA, its resolution). Braked,
// its 3 A push 6 N·m for a while, past the brake's 5 N·m: the bound (d) counts the winding's
// stored energy for that.
TEST(FaultInjection, ShortedWindingOverCurrentLatchesWithinAStepOfTheCurrentExceedingTheLimit) {
  Scenario s = base_scenario(1.0);
  FaultEvent e = event(FaultKind::kWindingShort);
  e.joint = 1;
  e.resistance_ohm = 0.1;
  s.faults.push_back(e);
  const Trace tr = run(s);
  double first_over = -1.0;
  for (const StepRecord& r : tr.steps)
    if (r.t >= kInject_s && first_over < 0.0 && std::fabs(r.current_A(1)) > 3.0 + 10.0 / 4096.0) first_over = r.t;
  ASSERT_GT(first_over, 0.0) << "the short did not raise the current above 3 A";
  check(tr, app::kFaultOverCurrent, kInject_s, first_over + kPeriod_s);
}

// A gate driver's nFAULT: driver_fault in its step.
TEST(FaultInjection, DriverFaultLatchesInItsStep) {
  FaultEvent e = event(FaultKind::kDriverFault);
  e.joint = 2;
  check(run_one(e), app::kFaultDriver, kInject_s, kInject_s);
}

// Host silence: host_silent exactly host_timeout (0.5 s, the CAN default) after the step that
// heard the last host frame (heartbeats every 100 ms).
TEST(FaultInjection, HostSilenceLatchesHostTimeoutAfterTheLastFrame) {
  FaultEvent e = event(FaultKind::kHostSilence);
  e.duration_s = 0.8;
  const Trace tr = run_one(e, 1.5);
  const double last = tr.last_host_frame_before_s;
  ASSERT_GT(last, kInject_s - 0.1 - 1e-9);
  // The frame reaches the board's main loop in the period at `last`; the interrupt counts from
  // the next step, so the timeout's steps end one period later.
  check(tr, app::kFaultHostSilent, last + 0.5, last + 0.5 + kPeriod_s);
}

// E-stop: estop in its step (the interrupt's poll; the hardware paths are not simulated).
TEST(FaultInjection, EstopLatchesInItsStep) {
  check(run_one(event(FaultKind::kEstop)), app::kFaultEstop, kInject_s, kInject_s);
}

// Bus undervoltage: the bus sags to 8 V, under the 10 V threshold: latched in the step that
// samples it.
TEST(FaultInjection, BusUndervoltageLatchesInTheStepThatSamplesIt) {
  FaultEvent e = event(FaultKind::kBusUndervoltage);
  e.bus_V = 8.0;
  check(run_one(e), app::kFaultBusUndervoltage, kInject_s, kInject_s);
}

// Missed interrupts, a short gap: the interrupt does not run for 5 periods (0.5 ms; the PWM drives
// its last duty meanwhile). Every 1 ms window of the stall monitor still holds a step, so it does
// not trip; the first step that runs sees the tick advanced by 6 periods and latches overrun.
TEST(FaultInjection, MissedInterruptsLatchOverrunAtTheFirstStepThatRuns) {
  FaultEvent e = event(FaultKind::kMissedInterrupts);
  e.count = 5;
  e.duration_s = -1.0;
  const double at = kInject_s + 5 * kPeriod_s;
  const Trace tr = run_one(e);
  check(tr, app::kFaultOverrun, at, at);
  EXPECT_EQ(tr.faults_at_end & app::kFaultBoard, 0u) << "the stall monitor tripped on a 0.5 ms gap";
}

// A stalled interrupt, 40 ms (400 periods): the board's stall monitor (SysTick at 1 kHz,
// firmware/app/stall_monitor.hpp) cuts the bridges within two of its periods of the last step
// that ran, 2 ms, where the watchdog alone would have left them driving for 68–188 ms. From the
// cut: duties zero, bridges braking, brake engaged, although the application is not stepped. The
// first step that runs latches the stall (board_fault, code 12) with the overrun.
TEST(FaultInjection, AStalledInterruptIsCutByTheStallMonitorWithinTwoMilliseconds) {
  FaultEvent e = event(FaultKind::kMissedInterrupts);
  e.count = 400;
  e.duration_s = -1.0;
  Scenario s = base_scenario(1.0);
  s.faults.push_back(e);
  PlantSetup setup = resolve_plant(s);
  setup.params.start_time_s = -0.5;
  const Eigen::Vector3d surface = organ_clear_for_the_tare(s, setup);
  BoardRig rig(s.law, RcmPlant(setup.params, s.initial_q));
  rig.set_faults(s.faults);
  ASSERT_TRUE(rig.bring_up(0.0)) << rig.why();
  rig.plant().organ().params().surface_point_m = surface;
  const long steps = std::lround(s.duration_s * kRate_Hz);
  const long inject = std::lround(kInject_s * kRate_Hz);
  double cut_s = -1.0;
  StepRecord at_cut, before_fault;
  Eigen::Vector4d current_after = Eigen::Vector4d::Zero();
  double hand_peak = 0.0, organ_peak = 0.0;
  std::uint32_t first_step_faults = 0;
  for (long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) / kRate_Hz;
    StepRecord r;
    const PlantTruth truth = rig.plant().truth();
    r.t = t;
    r.hand_N = truth.surgeon_force_N;
    r.organ_N = truth.organ_force_N;
    r.current_A = rig.plant().current_A();
    r.tip_m = rig.plant().tip_m();
    r.kinetic_J = rig.plant().kinetic_energy_J();
    r.handle_m = r.tip_m - rig.plant().params().arm.handle_to_tip_m * r.tip_m.normalized();
    if (k == inject - 1) before_fault = r;
    rig.step();
    if (cut_s < 0.0 && rig.stall_tripped()) {
      cut_s = t;
      at_cut = r;
    }
    if (cut_s >= 0.0) {
      // From the cut on, whatever the stale outputs say: nothing drives.
      ASSERT_TRUE(rig.plant().brake_engaged()) << t;
      for (const float d : rig.applied_duty()) ASSERT_EQ(d, 0.0f) << t;
      current_after = current_after.cwiseMax(r.current_A.cwiseAbs());
      hand_peak = std::max(hand_peak, r.hand_N.norm());
      organ_peak = std::max(organ_peak, r.organ_N.norm());
    }
    if (k == inject + 400) first_step_faults = rig.last().faults;
  }
  ASSERT_GE(cut_s, 0.0) << "the stall monitor never tripped";
  // The last step ran at kInject_s − 1 period; the cut within two 1 ms checks of it.
  EXPECT_GT(cut_s, kInject_s);
  EXPECT_LE(cut_s, kInject_s - kPeriod_s + 2.0e-3 + 1e-9);
  // The first step that runs: the stall latched as a board fault (code 12) along with the overrun.
  EXPECT_EQ(first_step_faults, app::kFaultOverrun | app::kFaultBoard);
  EXPECT_NE(rig.app().faults() & app::kFaultBoard, 0u);
  EXPECT_EQ(rig.app().state(), app::State::kFault);
  ASSERT_EQ(rig.faults().reports().size(), 1u);
  EXPECT_NEAR(rig.faults().reports()[0].detected_s, cut_s, 1e-9);
  EXPECT_EQ(rig.faults().reports()[0].latched_then, app::kFaultBoard);
  // (d) from the cut, with the same bound as the other kinds.
  const ReactionBound b = reaction_bound(rig.plant().params(), at_cut, before_fault, current_after, Eigen::Vector4d::Zero());
  EXPECT_LE(hand_peak, b.hand_N);
  EXPECT_LE(organ_peak, b.organ_N);
  std::printf("  [stall] last step %.4f s, bridges cut at %.4f s (+%.1f ms); hand peak %.3f N (bound %.3f), "
              "organ peak %.3f N (bound %.3f)\n",
              kInject_s - kPeriod_s, cut_s, 1e3 * (cut_s - (kInject_s - kPeriod_s)), hand_peak, b.hand_N, organ_peak, b.organ_N);
}

// The board's own step measurement reporting an overrun: latched in the step it is reported.
TEST(FaultInjection, ReportedOverrunLatchesInItsStep) {
  FaultEvent e = event(FaultKind::kOverrun);
  e.duration_s = -1.0;
  check(run_one(e), app::kFaultOverrun, kInject_s, kInject_s);
}

// A sensor that reads wrong but stays live and inside its rails (kind sensor_offset: a force
// offset in the sensor's frame, or a gain): the momentum observer's residual r converges to −d, d
// the joint torques the offset adds to what the sensors say acts on the arm (Jᵀ ΔF through the law's
// own mapping: for sensor 1 at O1, for sensor 2 at O2 moved to O1 by T12). The fault-free part of r
// stays within the thresholds θ (their budget, docs/safety.md), so |r| > θ_j once
// |d_j| (1 − e^{−K_O t}) > 2 θ_j: within t = ln(|d_j| / (|d_j| − 2 θ_j)) / K_O of the injection, plus
// the persistence, on the joint where that is shortest. The law drives on the faulty reading until
// then (the test prints the forces meanwhile).
namespace {
double residual_latest_s(const Trace& tr, const FaultEvent& e) {
  const app::AppConfig config{};
  const law::RcmParams params = law::reference_rcm_params();
  const law::RcmArm arm(params.config.arm);
  const auto before = static_cast<std::size_t>(std::lround(e.t_s * kRate_Hz)) - 1u;
  const auto& tq = tr.steps[before].out.telemetry.q;
  const law::RcmArm::Pose pose = arm.pose(law::RcmArm::JointVector(tq[0], tq[1], tq[2], tq[3]));
  const math::Vec3<float> f = e.force_N.cast<float>();
  const float o2o1 = params.config.arm.handle_to_tip_m;
  const math::Vec3<float> m = e.sensor == 0 ? math::Vec3<float>::Zero() : math::Vec3<float>(o2o1 * f(1), -o2o1 * f(0), 0.0f);
  const law::RcmArm::JointVector d = arm.joint_torques(pose, f, m);
  double t = 1e9;
  for (int j = 0; j < 4; ++j) {
    const double dj = std::fabs(static_cast<double>(d(j)));
    const double th = static_cast<double>(config.residual_threshold[static_cast<std::size_t>(j)]);
    if (dj > 2.0 * th) t = std::min(t, std::log(dj / (dj - 2.0 * th)) / static_cast<double>(config.residual_gain_per_s));
  }
  EXPECT_LT(t, 1.0) << "the offset is not above twice a threshold on any joint: no detection is promised";
  return e.t_s + t + static_cast<double>(config.residual_persistence_s) + kPeriod_s;
}
}  // namespace

TEST(FaultInjection, SensorOffsetLatchesSensorResidualWithinItsTime) {
  struct Case {
    int sensor;
    Eigen::Vector3d force_N;
  };
  for (const Case& c : {Case{0, {0.0, 0.0, 3.0}}, Case{0, {0.0, 0.0, -3.0}}, Case{1, {0.0, 0.0, 3.0}},
                        Case{1, {0.0, 0.0, -3.0}}, Case{0, {12.0, 0.0, 0.0}}, Case{1, {0.0, 10.0, 0.0}}}) {
    FaultEvent e = event(FaultKind::kSensorOffset);
    e.sensor = c.sensor;
    e.force_N = c.force_N;
    e.duration_s = 0.2;
    const Trace tr = run_one(e);
    std::printf("  sensor %d offset [%g, %g, %g] N:\n", c.sensor + 1, c.force_N(0), c.force_N(1), c.force_N(2));
    check(tr, app::kFaultSensorResidual, kInject_s + kPeriod_s, residual_latest_s(tr, e));
  }
}

// Below the thresholds a drift goes undetected (docs/safety.md says so): 0.3 N along the
// instrument on the organ's sensor latches nothing in 1.5 s.
TEST(FaultInjection, ASensorOffsetBelowTheThresholdIsNotDetected) {
  FaultEvent e = event(FaultKind::kSensorOffset);
  e.sensor = 0;
  e.force_N = Eigen::Vector3d(0.0, 0.0, 0.3);
  e.duration_s = -1.0;
  const Trace tr = run_one(e, 2.0);
  EXPECT_EQ(tr.faults_at_end, 0u) << fault_names(tr.faults_at_end);
}

// The summary's report: the shipped example scenario's fault, and when it was detected.
// (Its detection in its step is the CLI test sim_cli_fault_encoder_jump's.)
TEST(FaultInjection, TheShippedExampleLoadsItsFault) {
  const ScenarioOrError loaded = load_scenario_file(COMANIP_SCENARIO_DIR "/fault_encoder_jump.toml");
  ASSERT_TRUE(std::holds_alternative<Scenario>(loaded)) << std::get<ScenarioError>(loaded).text();
  const Scenario& s = std::get<Scenario>(loaded);
  ASSERT_EQ(s.faults.size(), 1u);
  EXPECT_EQ(s.faults[0].kind, FaultKind::kEncoderJump);
  EXPECT_EQ(s.faults[0].joint, 1);
  EXPECT_EQ(s.faults[0].counts, 500);
}
