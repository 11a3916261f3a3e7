// The pose calibration (State::kCalibrate, firmware/app/pose_calibration.hpp, docs/calibration.md
// "The pose calibration") in closed loop on the simulated plant, in simulated time: the board
// comes up (homed, tared on the brake, the touch check off as on the board), is told to
// calibrate, visits the twelve poses by itself and fits each sensor's bias, mass and centre of
// mass. The plant's sensor 1 is not the board's nominal one ([plant.sensor1] as
// pose_fit_plant_test.cpp has it: 53.5 g at [2, −3, −113] mm with a bias of [0.3, −0.2, 0.5] N,
// [2, −1, 3] mN·m, against the board's 50 g at [0, 0, −120] mm and 1.65 V).
//
// The figures the test holds the fit to are derived here from the poses the plant reached and the
// gauges' noise (0.5 mV, the simulator's), not from the fit's own σ.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <variant>
#include <vector>

#include "firmware/app/joint_controller.hpp"
#include "sim_host/lockstep/board_rig.hpp"
#include "sim_host/runner/plant_setup.hpp"
#include "sim_host/scenario/scenario_file.hpp"

namespace {

using namespace comanip;
using namespace comanip::sim;

constexpr double kBringUp_s = 0.5;
constexpr double kGaugeNoise_V = 0.0005;  // the plant's gauge noise (ft_sensor_device.hpp's default)
constexpr int kWindow = 2000;             // AppConfig::tare_samples

Scenario off_nominal_plant(std::uint64_t seed) {
  auto parsed = parse_scenario(
      "[plant.sensor1]\nbias_wrench = [0.3, -0.2, 0.5, 0.002, -0.001, 0.003]\ncarried_mass_kg = 0.0535\n"
      "carried_com_m = [0.002, -0.003, -0.113]\n",
      "pose_calibration.toml");
  EXPECT_TRUE(std::holds_alternative<Scenario>(parsed)) << std::get<ScenarioError>(parsed).text();
  Scenario s = std::get<Scenario>(parsed);
  s.seed = seed;
  // A stiff organ 0.5 mm below the tip along the instrument: the poses turn about the RCM, which
  // keeps the tip on its sphere and so off the organ; a touch is made by moving the organ (below).
  s.plant.organ.stiffness = 1e5;
  s.plant.organ.damping = 20.0;
  s.organ_placement.initial_indentation_m = -0.0005;
  return s;
}

struct Rig {
  explicit Rig(const Scenario& s, const PlantSetup& setup)
      : scenario(s), rig(s.law, RcmPlant(setup.params, s.initial_q), app::AppConfig{}) {}
  Scenario scenario;
  BoardRig rig;
  // Steps until `done` or `max_s` of simulated time; true if `done`.
  template <class F>
  bool run_until(F done, double max_s) {
    const double end = rig.plant().time_s() + max_s;
    while (rig.plant().time_s() < end) {
      rig.step();
      if (done()) return true;
    }
    return false;
  }
  bool to_idle() {
    return run_until([&] { return rig.app().state() == app::State::kIdle; }, kBringUp_s);
  }
  app::CommandResult command(app::Command c) {
    const std::uint32_t seq = rig.app().post(c);
    EXPECT_NE(seq, 0u);
    rig.step();
    const app::CommandReply r = rig.app().reply();
    EXPECT_EQ(r.sequence, seq);
    return r.result;
  }
};

// The plant as the runner resolves it, with nothing holding the handle (the runner's hand takes it
// at t = 0): the calibration is taken with the instrument free.
PlantSetup free_plant(const Scenario& s) {
  PlantSetup setup = resolve_plant(s);
  setup.params.start_time_s = -kBringUp_s;
  setup.params.surgeon.grasp_time_s = 1e300;
  return setup;
}
Rig make_rig(const Scenario& s) { return Rig(s, free_plant(s)); }

// The poses the calibration must visit, as docs/calibration.md lists them: pitch × roll, the rolls
// in alternate directions on the middle pitch, yaw and insertion where the arm started.
std::vector<Eigen::Vector4d> expected_poses(const Eigen::Vector4d& start) {
  const double pitch[3] = {-0.2, 0.3, 0.8};
  const double roll[4] = {-2.0, -0.7, 0.6, 1.9};
  std::vector<Eigen::Vector4d> poses;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) poses.emplace_back(start(0), pitch[r], roll[r == 1 ? 3 - c : c], start(3));
  return poses;
}

struct Visit {
  Eigen::Vector4d q;  // the plant's joints when the brake engaged at a pose
};

// Runs a calibration from idle to its end (the state leaves kCalibrate), recording where the plant
// was each time the brake engaged at a pose.
struct CalibrationRun {
  std::vector<Visit> visits;
  bool ended = false;
  double took_s = 0.0;
};
CalibrationRun calibrate(Rig& r, double max_s = 60.0) {
  CalibrationRun run;
  EXPECT_EQ(r.command(app::Command::kCalibrate), app::CommandResult::kAccepted);
  const double t0 = r.rig.plant().time_s();
  bool braked = r.rig.last().brake_engaged;
  run.ended = r.run_until(
      [&] {
        const app::BoardOutputs& o = r.rig.last();
        if (o.state == app::State::kCalibrate && o.brake_engaged && !braked) run.visits.push_back({r.rig.plant().q()});
        braked = o.brake_engaged;
        return o.state != app::State::kCalibrate;
      },
      max_s);
  run.took_s = r.rig.plant().time_s() - t0;
  return run;
}

// The σ of the fit's unknowns from the poses and the windows' noise alone: each block's
// equations, y = A x + e with e white of σ per axis (σ_k = √(Σ_g C_kg²) σ_g / √N, its RMS over
// the block's axes), give cov(x) = σ² (AᵀA)⁻¹, A the rows [I, u_p] (forces; x = [β_f, m|g|]) and
// [I, −[u_p]×] (moments; x = [β_m, h|g|]) with u_p the weight's direction in the sensor's frame.
struct Sigmas {
  Eigen::Matrix<double, 6, 1> bias_wrench;
  double mass_kg;
  Eigen::Vector3d first_moment_kgm;
};
Sigmas sigmas_from_poses(const std::vector<Eigen::Vector4d>& poses, const law::RcmParams& p,
                         const Eigen::Matrix<double, 6, 6>& C) {
  const law::RcmArm arm(p.config.arm);
  const Eigen::Vector3d g = p.config.arm.gravity_mps2.cast<double>();
  Eigen::Matrix4d Nf = Eigen::Matrix4d::Zero();
  Eigen::Matrix<double, 6, 6> Nm = Eigen::Matrix<double, 6, 6>::Zero();
  for (const Eigen::Vector4d& q : poses) {
    const Eigen::Matrix3d R = arm.kinematics(q.cast<float>()).R_sensor1.cast<double>();
    const Eigen::Vector3d u = R.transpose() * g / g.norm();
    Eigen::Matrix<double, 3, 4> Af;
    Af << Eigen::Matrix3d::Identity(), u;
    Eigen::Matrix3d ux;
    ux << 0, -u(2), u(1), u(2), 0, -u(0), -u(1), u(0), 0;
    Eigen::Matrix<double, 3, 6> Am;
    Am << Eigen::Matrix3d::Identity(), -ux;
    Nf += Af.transpose() * Af;
    Nm += Am.transpose() * Am;
  }
  const double sf = std::sqrt(C.topRows<3>().rowwise().squaredNorm().mean()) * kGaugeNoise_V / std::sqrt(kWindow);
  const double sm = std::sqrt(C.bottomRows<3>().rowwise().squaredNorm().mean()) * kGaugeNoise_V / std::sqrt(kWindow);
  const Eigen::Matrix4d Cf = Nf.inverse();
  const Eigen::Matrix<double, 6, 6> Cm = Nm.inverse();
  Sigmas s;
  for (int k = 0; k < 3; ++k) {
    s.bias_wrench(k) = sf * std::sqrt(Cf(k, k));
    s.bias_wrench(3 + k) = sm * std::sqrt(Cm(k, k));
    s.first_moment_kgm(k) = sm * std::sqrt(Cm(3 + k, 3 + k)) / g.norm();
  }
  s.mass_kg = sf * std::sqrt(Cf(3, 3)) / g.norm();
  return s;
}

// The whole procedure: every pose reached within its tolerance, the fit recovers the plant's true
// sensor 1 (mass within 1 %, bias and centre of mass within 5 σ), the board ends in idle with the
// touch check on; a tare in free space is then taken, and a tare with the tip on the organ refused.
TEST(PoseCalibration, VisitsThePosesFitsThePlantsTruthAndTurnsTheTouchCheckOn) {
  const Scenario s = off_nominal_plant(7);
  Rig r = make_rig(s);
  ASSERT_TRUE(r.to_idle());
  EXPECT_FALSE(r.rig.app().config().tare_bias_known);  // the board's default: no known bias
  const Eigen::Vector4d start = r.rig.plant().q();
  const CalibrationRun run = calibrate(r);
  ASSERT_TRUE(run.ended);
  const app::CalibrationResult& res = r.rig.app().calibration();
  std::printf("calibration took %.2f s of simulated time, outcome %s\n", run.took_s,
              app::calibration_outcome_name(res.outcome));
  ASSERT_EQ(r.rig.app().state(), app::State::kIdle) << app::fault_name(r.rig.app().first_fault());
  EXPECT_EQ(r.rig.app().faults(), 0u);
  EXPECT_EQ(res.outcome, app::CalibrationOutcome::kApplied);
  EXPECT_EQ(res.poses, 12);
  EXPECT_EQ(res.clamped_poses, 0u);

  // Each pose reached within its tolerance (AppConfig::calibration_tolerance), then the start pose
  // (the brake engages there too, for the fit's verdict).
  std::vector<Eigen::Vector4d> want = expected_poses(start);
  ASSERT_EQ(run.visits.size(), want.size() + 1u);
  for (int j = 0; j < 4; ++j)
    EXPECT_NEAR(run.visits.back().q(j), start(j), app::AppConfig{}.calibration_tolerance[static_cast<std::size_t>(j)]) << j;
  const app::AppConfig board{};
  std::vector<Eigen::Vector4d> reached;
  double worst[4] = {0, 0, 0, 0};
  for (std::size_t p = 0; p < want.size(); ++p) {
    for (int j = 0; j < 4; ++j) worst[j] = std::max(worst[j], std::fabs(run.visits[p].q(j) - want[p](j)));
    reached.push_back(run.visits[p].q);
    for (int j = 0; j < 4; ++j)
      EXPECT_NEAR(run.visits[p].q(j), want[p](j), board.calibration_tolerance[static_cast<std::size_t>(j)]) << p << " " << j;
  }
  std::printf("poses reached to within %.1e %.1e %.1e rad %.1e m of their targets\n", worst[0], worst[1], worst[2],
              worst[3]);

  // Sensor 1 against the plant's truth.
  const FtSensorDeviceParams& truth = s.plant.sensor1;
  const sensing::PayloadFitResult& f = res.sensor[0].fit;
  const Sigmas sig = sigmas_from_poses(reached, s.law, truth.calibration);
  const Eigen::Matrix<double, 6, 1> beta_true = truth.calibration * truth.offset_V;
  const Eigen::Vector3d h_true = truth.carried_mass_kg * truth.carried_com_m;
  const auto d = [](float v) { return static_cast<double>(v); };
  std::printf("sensor 1: mass %.5f kg (true %.5f, sigma %.1e), com [%.5f, %.5f, %.5f] m (true [%.4f, %.4f, %.4f]); "
              "bias f [%.4f, %.4f, %.4f] N (true [%.4f, %.4f, %.4f], sigma %.1e); residual %.2e N (limit %.2e) "
              "%.2e N.m (limit %.2e); cond %.2f %.2f\n",
              d(f.mass_kg), truth.carried_mass_kg, sig.mass_kg, d(f.com_m(0)), d(f.com_m(1)), d(f.com_m(2)),
              truth.carried_com_m(0), truth.carried_com_m(1), truth.carried_com_m(2), d(f.bias_wrench(0)),
              d(f.bias_wrench(1)), d(f.bias_wrench(2)), beta_true(0), beta_true(1), beta_true(2), sig.bias_wrench(0),
              d(f.residual_force_N), d(res.sensor[0].residual_limit_force_N), d(f.residual_moment_Nm),
              d(res.sensor[0].residual_limit_moment_Nm), d(f.condition_force), d(f.condition_moment));
  EXPECT_LT(std::fabs(d(f.mass_kg) - truth.carried_mass_kg), 0.01 * truth.carried_mass_kg);
  EXPECT_NEAR(d(f.mass_kg), truth.carried_mass_kg, 5.0 * sig.mass_kg);
  // float's rounding of C (V̄ − b_c) on ≈ 1 N readings: a few µN, under the σ.
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(d(f.bias_wrench(i)), beta_true(i), 5.0 * sig.bias_wrench(i) + 2e-6) << i;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(d(f.first_moment_kgm(i)), h_true(i), 5.0 * sig.first_moment_kgm(i) + 1e-8) << i;
    // c = h / m: δc = δh / m − c δm / m, the two errors independent (different blocks).
    const double m = truth.carried_mass_kg;
    const double sigma_c = std::hypot(sig.first_moment_kgm(i) / m, truth.carried_com_m(i) * sig.mass_kg / m);
    EXPECT_NEAR(d(f.com_m(i)), truth.carried_com_m(i), 5.0 * sigma_c + 1e-7) << i;
  }
  // Sensor 2 is the board's nominal one in this plant: the fit finds it.
  EXPECT_LT(std::fabs(d(res.sensor[1].fit.mass_kg) - s.plant.sensor2.carried_mass_kg), 0.01 * s.plant.sensor2.carried_mass_kg);

  // In force: the law's sensor configuration is the fit's, the touch check on.
  const auto& in_force = r.rig.app().params().config.sensor1;
  EXPECT_EQ(in_force.carried_mass_kg, f.mass_kg);
  EXPECT_TRUE(in_force.bias_V.isApprox(f.bias_V));
  EXPECT_TRUE(r.rig.app().config().tare_bias_known);

  // A tare in free space: the known bias and the fitted payload explain it (before the calibration
  // a bias 0.3 N off the board's would have been refused: TareTouch.ATrueBiasBeyondTheTolerance...).
  ASSERT_EQ(r.command(app::Command::kTare), app::CommandResult::kAccepted);
  ASSERT_TRUE(r.run_until([&] { return r.rig.app().state() != app::State::kTare; }, 1.0));
  EXPECT_EQ(r.rig.app().state(), app::State::kIdle);
  EXPECT_TRUE(r.rig.app().last_tare_check().checked);
  EXPECT_FALSE(r.rig.app().last_tare_check().loaded);

  // The tip on the organ (10 µm into a 1e5 N/m surface: 1 N) at a tare: refused.
  Organ& organ = r.rig.plant().organ();
  organ.params().surface_point_m = r.rig.plant().tip_m() + 10e-6 * organ.params().outward_normal;
  ASSERT_EQ(r.command(app::Command::kTare), app::CommandResult::kAccepted);
  ASSERT_TRUE(r.run_until([&] { return r.rig.app().state() != app::State::kTare; }, 1.0));
  EXPECT_EQ(r.rig.app().state(), app::State::kFault);
  EXPECT_EQ(r.rig.app().faults(), app::kFaultTareUnderLoad);
  EXPECT_TRUE(r.rig.app().last_tare_check().sensor[0].loaded);
}

// Only from idle: refused while armed, in a tare, with a fault latched.
TEST(PoseCalibration, RefusedOutsideIdle) {
  Rig r = make_rig(off_nominal_plant(3));
  // Homing and tare: not idle yet.
  r.rig.step();
  ASSERT_NE(r.rig.app().state(), app::State::kIdle);
  EXPECT_EQ(r.command(app::Command::kCalibrate), app::CommandResult::kRefusedState);
  ASSERT_TRUE(r.to_idle());
  ASSERT_EQ(r.command(app::Command::kTare), app::CommandResult::kAccepted);
  EXPECT_EQ(r.rig.app().state(), app::State::kTare);
  EXPECT_EQ(r.command(app::Command::kCalibrate), app::CommandResult::kRefusedState);
  ASSERT_TRUE(r.to_idle());
  ASSERT_EQ(r.command(app::Command::kArm), app::CommandResult::kAccepted);
  EXPECT_EQ(r.command(app::Command::kCalibrate), app::CommandResult::kRefusedState);
  EXPECT_EQ(r.rig.app().state(), app::State::kArmed);
  ASSERT_EQ(r.command(app::Command::kDisarm), app::CommandResult::kAccepted);
  // A fault latched (the e-stop, pressed and released): refused until cleared.
  FaultEvent e;
  e.kind = FaultKind::kEstop;
  e.t_s = r.rig.plant().time_s() + 0.01;
  e.duration_s = 0.01;
  r.rig.set_faults({e});
  ASSERT_TRUE(r.run_until([&] { return r.rig.app().faults() != 0u; }, 0.1));
  r.run_until([] { return false; }, 0.02);
  EXPECT_EQ(r.command(app::Command::kCalibrate), app::CommandResult::kRefusedFaultLatched);
  ASSERT_EQ(r.command(app::Command::kClearFault), app::CommandResult::kAccepted);
  EXPECT_EQ(r.rig.app().state(), app::State::kIdle);
  EXPECT_EQ(r.command(app::Command::kCalibrate), app::CommandResult::kAccepted);
  EXPECT_EQ(r.rig.app().state(), app::State::kCalibrate);
}

// The e-stop while the arm moves by itself: the fault's safe state at that step (bridges off,
// braking, the brake on), the calibration abandoned, nothing of it in force.
TEST(PoseCalibration, AnEstopDuringTheCalibrationEndsInTheFaultState) {
  Rig r = make_rig(off_nominal_plant(4));
  ASSERT_TRUE(r.to_idle());
  const float mass_before = r.rig.app().params().config.sensor1.carried_mass_kg;
  FaultEvent e;
  e.kind = FaultKind::kEstop;
  e.t_s = r.rig.plant().time_s() + 1.0;  // moving towards the first pose
  r.rig.set_faults({e});
  ASSERT_EQ(r.command(app::Command::kCalibrate), app::CommandResult::kAccepted);
  bool moving_before = false;
  ASSERT_TRUE(r.run_until(
      [&] {
        if (r.rig.app().state() == app::State::kCalibrate && r.rig.last().motor_enable) moving_before = true;
        return r.rig.app().state() != app::State::kCalibrate;
      },
      5.0));
  EXPECT_TRUE(moving_before);
  const app::BoardOutputs& o = r.rig.last();
  EXPECT_EQ(o.state, app::State::kFault);
  EXPECT_EQ(o.faults, app::kFaultEstop);
  EXPECT_FALSE(o.motor_enable);
  EXPECT_TRUE(o.safe_state);
  EXPECT_TRUE(o.brake_engaged);
  EXPECT_NEAR(r.rig.plant().time_s(), e.t_s, 2e-4);
  EXPECT_EQ(r.rig.app().params().config.sensor1.carried_mass_kg, mass_before);
}

// A joint that cannot reach its pose (the roll's end stop moved to −1.0 rad, the first pose wants
// −2.0): not reached within its ramp's time plus calibration_settle_s (2 s) → calibration_failed,
// bridges off, and the result names the target.
TEST(PoseCalibration, AnUnreachablePoseIsCalibrationFailed) {
  Scenario s = off_nominal_plant(5);
  PlantSetup setup = free_plant(s);
  setup.params.joint_min(2) = -1.0;
  Rig r(s, setup);
  ASSERT_TRUE(r.to_idle());
  ASSERT_EQ(r.command(app::Command::kCalibrate), app::CommandResult::kAccepted);
  const double t0 = r.rig.plant().time_s();
  ASSERT_TRUE(r.run_until([&] { return r.rig.app().state() != app::State::kCalibrate; }, 10.0));
  const double took = r.rig.plant().time_s() - t0;
  const app::BoardOutputs& o = r.rig.last();
  EXPECT_EQ(o.state, app::State::kFault);
  EXPECT_EQ(o.faults, app::kFaultCalibrationFailed);
  EXPECT_FALSE(o.motor_enable);
  EXPECT_TRUE(o.safe_state);
  EXPECT_TRUE(o.brake_engaged);
  // The bound: the ramp from the start (roll 0 → −2.0 at 1 rad/s, pitch 0.2 → −0.2 at 0.5 rad/s:
  // 2.0 s) plus 2 s.
  EXPECT_NEAR(took, 4.0, 0.01);
  r.rig.step();  // the main loop reads the failure
  EXPECT_EQ(r.rig.app().calibration().outcome, app::CalibrationOutcome::kUnreachable);
  EXPECT_EQ(r.rig.app().calibration().failed_target, 0);
  // Cleared: back to idle with the set in force before it.
  ASSERT_EQ(r.command(app::Command::kClearFault), app::CommandResult::kAccepted);
  EXPECT_EQ(r.rig.app().state(), app::State::kIdle);
  EXPECT_FALSE(r.rig.app().config().tare_bias_known);
}

// A hand on the handle during the calibration (a 0.5 N horizontal push on it from the sixth pose
// on): sensor 2 reads a force the weight cannot explain (it does not turn with the instrument),
// the residual shows it, the fit is refused: calibration_failed, nothing in force.
TEST(PoseCalibration, AHandOnTheHandleShowsInTheResidualAndIsRefused) {
  Scenario s = off_nominal_plant(6);
  PlantSetup setup = free_plant(s);
  setup.params.surgeon.grasp_time_s = 8.0;  // after the first few poses (the run takes ~20 s)
  setup.params.surgeon.stiffness_N_per_m = 0.0;
  setup.params.surgeon.damping_Ns_per_m = 0.0;
  setup.params.surgeon.mass_kg = 0.0;
  setup.params.surgeon.push_N = Eigen::Vector3d(0.5, 0.0, 0.0);
  Rig r(s, setup);
  ASSERT_TRUE(r.to_idle());
  const float mass_before = r.rig.app().params().config.sensor2.carried_mass_kg;
  const CalibrationRun run = calibrate(r);
  ASSERT_TRUE(run.ended);
  const app::CalibrationResult& res = r.rig.app().calibration();
  const app::CalibrationSensor& s2 = res.sensor[1];
  std::printf("hand on the handle: outcome %s; sensor 2 residual %.3e N (limit %.3e, noise %.2e), %.3e N.m (limit %.3e); "
              "sensor 1 residual %.3e N (limit %.3e)\n",
              app::calibration_outcome_name(res.outcome), static_cast<double>(s2.fit.residual_force_N),
              static_cast<double>(s2.residual_limit_force_N), static_cast<double>(s2.noise_force_N),
              static_cast<double>(s2.fit.residual_moment_Nm), static_cast<double>(s2.residual_limit_moment_Nm),
              static_cast<double>(res.sensor[0].fit.residual_force_N),
              static_cast<double>(res.sensor[0].residual_limit_force_N));
  EXPECT_EQ(res.outcome, app::CalibrationOutcome::kResidual);
  EXPECT_GT(s2.fit.residual_force_N, s2.residual_limit_force_N);
  EXPECT_LE(res.sensor[0].fit.residual_force_N, res.sensor[0].residual_limit_force_N);  // sensor 1 is clean
  EXPECT_EQ(r.rig.app().state(), app::State::kFault);
  EXPECT_EQ(r.rig.app().faults(), app::kFaultCalibrationFailed);
  EXPECT_FALSE(r.rig.last().motor_enable);
  EXPECT_TRUE(r.rig.last().brake_engaged);
  EXPECT_EQ(r.rig.app().params().config.sensor2.carried_mass_kg, mass_before);
  EXPECT_FALSE(r.rig.app().config().tare_bias_known);
}

}  // namespace
