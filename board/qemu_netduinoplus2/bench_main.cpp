// Instruction count of one control step on the emulated Cortex-M4F (docs/target-benchmarks.md).
//
// Run under `-icount shift=0,sleep=off`: QEMU then advances virtual time by 1 ns an instruction
// and TIM2 counts at 1 GHz, so the difference of two TIM2->CNT reads is the number of instructions
// executed between them (the empty difference, measured first, is subtracted). Deterministic:
// the same image gives the same counts on every run and every host.
//
// What is counted:
//   - `step`: RcmLaw::step(sample) as the control interrupt calls it (the out-of-line function of
//     libcomanip_firmware, call and return included), on the synthetic sequence of
//     synthetic_inputs.hpp after 600 steps of warm-up (the filters moving, the surgeon's push on,
//     the organ-force ceiling active), min / max / mean over 100 steps, and min / max over all
//     1000 steps of the sequence;
//   - one step with every joint on the exact path (the bus in undervoltage), after the sequence;
//   - the pieces of the step, each called once on the inputs of the last measured step through
//     the same functions the step uses (the out-of-line ones are the very same code: one copy is
//     linked), so that the owner sees where the instructions go.
// Output through semihosting; exit status 0, or 1 if COMANIP_STEP_INSTRUCTION_LIMIT is set (> 0)
// and a step exceeds it, or 4 if TIM2 does not count (not run with -icount).
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <new>

#include "board/qemu_netduinoplus2/emulated_board.hpp"
#include "board/qemu_netduinoplus2/semihosting.hpp"
#include "board/qemu_netduinoplus2/synthetic_inputs.hpp"
#include "board/qemu_netduinoplus2/text_format.hpp"
#include "firmware/law/rcm_law.hpp"

#ifndef COMANIP_STEP_INSTRUCTION_LIMIT
#define COMANIP_STEP_INSTRUCTION_LIMIT 0
#endif

namespace {

namespace em = comanip::board::emulated;
using comanip::law::RcmLaw;
using JointVector = RcmLaw::JointVector;
using Pose = comanip::law::RcmArm::Pose;
constexpr std::size_t kN = static_cast<std::size_t>(em::kJoints);

constexpr std::uint32_t kWarmup = 600;
constexpr std::uint32_t kMeasured = 100;
constexpr std::uint32_t kSequence = 1000;

RcmLaw g_law;
RcmLaw::Out g_out;  // the caller's record, which each step writes whole (as the interrupt's)
// step() through a pointer the compiler cannot see through: the call reaches the out-of-line
// RcmLaw::step of libcomanip_firmware (rcm_law.cpp's explicit instantiation), as the control
// interrupt's does, instead of a copy inlined here (the step is small enough to be inlined now).
// The pointer's load and the indirect call add 3 instructions to the count.
void (RcmLaw::*volatile g_step)(const RcmLaw::Sample&, RcmLaw::Out&) = &RcmLaw::step;

// Keeps a value alive and its computation before the next timer read.
template <class T>
inline void keep(const T& value) {
  __asm__ volatile("" : : "r"(&value) : "memory");
}
inline void barrier() { __asm__ volatile("" ::: "memory"); }

std::uint32_t g_overhead = 0;

template <class F>
std::uint32_t count(F&& f) {
  barrier();
  const std::uint32_t t0 = em::tim2_count();
  barrier();
  f();
  barrier();
  const std::uint32_t t1 = em::tim2_count();
  barrier();
  return t1 - t0 - g_overhead;
}

void print(const char* s) { comanip::board::semihosting::write0(s); }

// ---- the pieces, each out of line so that it is counted as a call like the step makes it -----

struct Inputs {
  em::Sample sample;
  JointVector q, qd;
};

[[gnu::noinline]] void piece_encoders(std::array<comanip::encoders::JointEncoder, kN>& enc,
                                      const RcmLaw::Params& p, const em::Sample& s, float inv_dt_s,
                                      float alpha, JointVector& q, JointVector& qd) {
  for (std::size_t j = 0; j < kN; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    enc[j].update_with_rate(s.encoder_counts[j], p.config.encoders[j], inv_dt_s, alpha);
    q(i) = enc[j].position(p.config.encoders[j]);
    qd(i) = enc[j].velocity();
  }
}

// Results are constructed in place (placement new of the returned value: no copy counted).
[[gnu::noinline]] void piece_pose(const comanip::law::RcmArm& arm, const JointVector& q, Pose* out) {
  ::new (static_cast<void*>(out)) Pose(arm.pose(q));
}

[[gnu::noinline]] comanip::math::SinCos piece_sincos(float x) { return comanip::math::sincos(x); }

[[gnu::noinline]] comanip::sensing::FtReading piece_sensor(const comanip::sensing::FoldedSensor& f,
                                                           const comanip::sensing::GaugeCounts& counts,
                                                           const comanip::sensing::Mat3f& R,
                                                           const comanip::sensing::Vec3f& g) {
  const comanip::sensing::Vec3f g_ins = R.transpose() * g;
  return comanip::sensing::read_folded(f, counts, R, g_ins);
}

struct JointTorques {
  JointVector tau_s, tau_e;
};
[[gnu::noinline]] JointTorques piece_transport(const comanip::law::RcmArm& arm, const Pose& k,
                                               const comanip::sensing::FtReading& organ,
                                               const comanip::sensing::FtReading& surgeon) {
  const comanip::sensing::Vec3f a = k.R_instrument.col(2);
  const comanip::sensing::Vec3f f_u = surgeon.wrench_r.head<3>();
  const comanip::sensing::Vec3f m_u =
      surgeon.wrench_r.tail<3>() - (arm.params().handle_to_tip_m * a).cross(f_u);
  return {arm.joint_torques(k, f_u, m_u),
          -arm.joint_torques(k, organ.wrench_r.head<3>(), organ.wrench_r.tail<3>())};
}

using Channels = std::array<comanip::control::JointChannel<float>, kN>;
using Coefficients = std::array<comanip::control::JointCoefficients<float>, kN>;
using Motors = std::array<comanip::control::MotorCoefficients, kN>;

[[gnu::noinline]] JointVector piece_filters(Channels& ch, const Coefficients& c, const JointVector& tau_s) {
  JointVector tau_d;
  for (std::size_t j = 0; j < kN; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    tau_d(i) = ch[j].desired(tau_s(i), c[j]);
  }
  return tau_d;
}

[[gnu::noinline]] float piece_ceiling(const comanip::law::RcmArm& arm, const Pose& k,
                                      const JointVector& tau_d, float limit) {
  const auto t = arm.commanded_tip_force(k, tau_d);
  return t.singular ? 0.0f : (t.norm > limit ? limit / t.norm : 1.0f);
}

[[gnu::noinline]] JointVector piece_feedforward(const comanip::law::RcmArm& arm, const Pose& k,
                                                const JointVector& qd) {
  return arm.feedforward_torque(k, qd);
}

// Steps 5–7 and the motor model for all joints, as the step's joint loop does them.
[[gnu::noinline]] std::array<float, kN> piece_joint_loop(Channels& ch, const Coefficients& c, const Motors& mc,
                                                         const RcmLaw::Params& p, const em::Sample& s,
                                                         const JointVector& tau_d, const JointVector& tau_e,
                                                         const JointVector& qd, const JointVector& ff,
                                                         std::uint32_t& status) {
  const auto& cfg = p.config;
  const float bus_V = static_cast<float>(s.bus_voltage_counts) * cfg.bus_volts_per_count;
  const float inv_bus_V = 1.0f / bus_V;
  std::array<float, kN> duty{};
  float probe = 0.0f;
  for (std::size_t j = 0; j < kN; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    const auto range = comanip::control::reachable_torque(mc[j], qd(i), bus_V, cfg.duty_limit,
                                                          p.gains.torque_limit[j]);
    const auto cmd = ch[j].command(tau_d(i), tau_e(i), qd(i), ff(i), range.lo, range.hi, c[j]);
    if (cmd.limited) status |= comanip::law::kTorqueLimited;
    float d = comanip::control::duty_for_torque(mc[j], cmd.tau, qd(i), inv_bus_V);
    d = comanip::math::clamp(d, -cfg.duty_limit, cfg.duty_limit);
    probe += (d - d) + (cmd.tau - cmd.tau);
    duty[j] = d;
    const auto& motor = cfg.motors[j];
    const float current = comanip::control::motor_current_A(motor, s.motor_current_counts[j]);
    if (!(std::fabs(current) <= motor.current_limit_A)) status |= comanip::law::kOverCurrent;
  }
  if (!(probe == 0.0f)) status |= comanip::law::kNonFinite;
  return duty;
}

struct Stats {
  std::uint32_t min = 0xFFFFFFFFu, max = 0;
  std::uint64_t sum = 0;
  std::uint32_t n = 0;
  std::uint32_t k_min = 0, k_max = 0;
  void add(std::uint32_t v, std::uint32_t k) {
    if (v < min) {
      min = v;
      k_min = k;
    }
    if (v > max) {
      max = v;
      k_max = k;
    }
    sum += v;
    ++n;
  }
  std::uint32_t mean() const { return n == 0 ? 0 : static_cast<std::uint32_t>((sum + n / 2) / n); }
};

void print_piece(const char* name, std::uint32_t n, std::uint32_t& sum) {
  char line[160];
  (void)comanip::board::text::format(line, sizeof line, "  %-56s %6lu\n", name,
                                     static_cast<unsigned long>(n));
  print(line);
  sum += n;
}

}  // namespace

int main() {
  char line[200];
  em::tim2_start();
  // Timer overhead: two reads with nothing between.
  g_overhead = 0;
  g_overhead = count([] {});
  const std::uint32_t ten_nops = count([] { __asm__ volatile("nop\nnop\nnop\nnop\nnop\nnop\nnop\nnop\nnop\nnop"); });
  if (ten_nops != 10) {
    (void)comanip::board::text::format(
        line, sizeof line,
        "bench: TIM2 does not count instructions (10 nops measured %lu): run under -icount shift=0\n",
        static_cast<unsigned long>(ten_nops));
    print(line);
    comanip::board::semihosting::exit(4);
  }

  if (g_law.stage(comanip::law::reference_rcm_params()) || !g_law.commit()) {
    print("bench: parameter set refused\n");
    comanip::board::semihosting::exit(3);
  }
  const auto& q0 = em::kReferencePose;
  const JointVector q_ref(q0[0], q0[1], q0[2], q0[3]);
  g_law.reset(em::synthetic_sample(0), q_ref);

  Stats window, all, ceiling_on, ceiling_off;
  std::uint32_t status_or = 0;
  RcmLaw::Out last{};
  for (std::uint32_t k = 1; k <= kSequence; ++k) {
    const em::Sample s = em::synthetic_sample(k);
    // The step writes the caller's record (no copy counted), as in the control interrupt.
    const std::uint32_t n = count([&] { (g_law.*g_step)(s, g_out); });
    const RcmLaw::Out& out = g_out;
    keep(out);
    all.add(n, k);
    ((out.telemetry.status & comanip::law::kForceCeiling) != 0 ? ceiling_on : ceiling_off).add(n, k);
    if (k > kWarmup && k <= kWarmup + kMeasured) {
      window.add(n, k);
      status_or |= out.telemetry.status;
      last = out;
    }
  }

  (void)comanip::board::text::format(
      line, sizeof line, "bench: one control step, instructions (TIM2 under -icount shift=0, %lu of timer overhead subtracted)\n",
      static_cast<unsigned long>(g_overhead));
  print(line);
  (void)comanip::board::text::format(
      line, sizeof line, "  steps %lu..%lu after %lu of warm-up: min %lu, max %lu, mean %lu (status bits seen 0x%03lx)\n",
      static_cast<unsigned long>(kWarmup + 1), static_cast<unsigned long>(kWarmup + kMeasured),
      static_cast<unsigned long>(kWarmup), static_cast<unsigned long>(window.min),
      static_cast<unsigned long>(window.max), static_cast<unsigned long>(window.mean()),
      static_cast<unsigned long>(status_or));
  print(line);
  (void)comanip::board::text::format(
      line, sizeof line, "  all %lu steps: min %lu (step %lu), max %lu (step %lu), mean %lu\n",
      static_cast<unsigned long>(kSequence), static_cast<unsigned long>(all.min),
      static_cast<unsigned long>(all.k_min), static_cast<unsigned long>(all.max),
      static_cast<unsigned long>(all.k_max), static_cast<unsigned long>(all.mean()));
  print(line);
  (void)comanip::board::text::format(
      line, sizeof line, "  organ-force ceiling active: %lu steps, min %lu max %lu; inactive: %lu steps, min %lu max %lu\n",
      static_cast<unsigned long>(ceiling_on.n), static_cast<unsigned long>(ceiling_on.min),
      static_cast<unsigned long>(ceiling_on.max), static_cast<unsigned long>(ceiling_off.n),
      static_cast<unsigned long>(ceiling_off.min), static_cast<unsigned long>(ceiling_off.max));
  print(line);

  // ---- the exact path for every joint ----
  // The sequence's steps take the quick path (law/joint_quick_path.hpp) for every joint; a joint
  // near a limit takes the exact one. Its worst case: the bus in undervoltage, where the quick
  // test passes nothing, so all four joints take it (the duties are then zeroed).
  {
    em::Sample uv = em::synthetic_sample(kSequence + 1);
    uv.bus_voltage_counts = 0;
    const std::uint32_t n_exact = count([&] { (g_law.*g_step)(uv, g_out); });
    keep(g_out);
    (void)comanip::board::text::format(
        line, sizeof line, "  every joint on the exact path (bus undervoltage, status 0x%03lx): %lu\n",
        static_cast<unsigned long>(g_out.telemetry.status), static_cast<unsigned long>(n_exact));
    print(line);
  }

  // ---- the pieces, on the inputs of the last measured step ----
  const RcmLaw::Params& p = g_law.active_params();
  const comanip::law::RcmArm& arm = g_law.arm();
  const std::uint32_t k_last = kWarmup + kMeasured;
  const em::Sample s = em::synthetic_sample(k_last);
  const float period_s = 1.0f / p.config.control_rate_Hz;
  const float velocity_alpha = comanip::control::low_pass_alpha(p.config.velocity_cutoff_Hz, period_s);
  JointVector q, qd;
  for (std::size_t j = 0; j < kN; ++j) {
    q(static_cast<Eigen::Index>(j)) = last.telemetry.q[j];
    qd(static_cast<Eigen::Index>(j)) = last.telemetry.qd[j];
  }
  std::array<comanip::encoders::JointEncoder, kN> enc{};
  const em::Sample s_prev = em::synthetic_sample(k_last - 1);
  for (std::size_t j = 0; j < kN; ++j) enc[j].reset(s_prev.encoder_counts[j], q_ref(static_cast<Eigen::Index>(j)));
  Coefficients coeff{};
  Channels channels{};
  for (std::size_t j = 0; j < kN; ++j) {
    const auto& g = p.gains;
    coeff[j] = {g.beta, comanip::control::low_pass_alpha(g.filter_cutoff_Hz[j], period_s), g.kp[j],
                g.ki_per_s[j] * period_s, g.damping[j], g.torque_limit[j]};
  }
  // Warm the channels on the measured window's torques so that they sit where the law's do.
  for (std::size_t j = 0; j < kN; ++j) {
    for (int r = 0; r < 200; ++r) {
      (void)channels[j].desired(last.telemetry.tau_s[j], coeff[j]);
    }
  }

  print(
      "bench: pieces of the step, each called alone on the inputs of the last measured step\n"
      "  (approximate: call, argument and return overhead included; exact self counts per\n"
      "  function inside step(): board/qemu_netduinoplus2/profile_step.py)\n");
  std::uint32_t sum = 0;
  JointVector q_enc, qd_enc;
  const float inv_period_s = 1.0f / period_s;
  print_piece("encoders, 4 joints (wrap, position, q-dot filter)",
              count([&] { piece_encoders(enc, p, s, inv_period_s, velocity_alpha, q_enc, qd_enc); keep(q_enc); keep(qd_enc); }), sum);
  Pose pose;
  const std::uint32_t n_pose = count([&] { piece_pose(arm, q, &pose); keep(pose); });
  print_piece("pose: 3 sincos, R_ins (no J, no sensor frames)", n_pose, sum);
  comanip::math::SinCos sc{};
  // The three pairs pose() takes: q1, q2 + tilt, q3.
  const float angles[3] = {q(0), q(1) + p.config.arm.pitch_tilt_rad, q(2)};
  std::uint32_t n_trig = 0;
  for (const float a : angles) n_trig += count([&] { sc = piece_sincos(a); keep(sc); });
  const auto& g = p.config.arm.gravity_mps2;
  const comanip::sensing::FoldedSensor f1 = comanip::sensing::fold_sensor(p.config.sensor1, p.config.arm.sensor1_in_instrument);
  const comanip::sensing::FoldedSensor f2 = comanip::sensing::fold_sensor(p.config.sensor2, p.config.arm.sensor2_in_instrument);
  comanip::sensing::FtReading organ{}, surgeon{};
  print_piece("sensor 1 (R^T g, counts to -w_e in F_r, folded 6x9)",
              count([&] { organ = piece_sensor(f1, s.sensor1_counts, pose.R_instrument, g); keep(organ); }), sum);
  print_piece("sensor 2 (R^T g, counts to -w_s in F_r, folded 6x9)",
              count([&] { surgeon = piece_sensor(f2, s.sensor2_counts, pose.R_instrument, g); keep(surgeon); }), sum);
  JointTorques tj{};
  print_piece("T12 and J^T: tau_s, tau_e (closed form)", count([&] { tj = piece_transport(arm, pose, organ, surgeon); keep(tj); }), sum);
  JointVector tau_d;
  print_piece("G(s), 4 joints: tau_d = beta G tau_s",
              count([&] { tau_d = piece_filters(channels, coeff, tj.tau_s); keep(tau_d); }), sum);
  float scale = 0.0f;
  print_piece("organ-force ceiling (closed-form |f_d|)",
              count([&] { scale = piece_ceiling(arm, pose, tau_d, p.gains.organ_force_limit_N); keep(scale); }), sum);
  JointVector ff;
  print_piece("gravity + Coriolis (closed form from M)", count([&] { ff = piece_feedforward(arm, pose, qd); keep(ff); }), sum);
  Motors motors{};
  for (std::size_t j = 0; j < kN; ++j) motors[j] = comanip::control::motor_coefficients(p.config.motors[j]);
  std::uint32_t status = 0;
  std::array<float, kN> duty{};
  print_piece("joint loop, 4 joints: PI, limits, motor model, duty",
              count([&] { duty = piece_joint_loop(channels, coeff, motors, p, s, tau_d, tj.tau_e, qd, ff, status); keep(duty); }), sum);
  (void)comanip::board::text::format(line, sizeof line, "  %-56s %6lu\n", "sum of the pieces",
                                     static_cast<unsigned long>(sum));
  print(line);
  (void)comanip::board::text::format(line, sizeof line, "  %-56s %6ld\n",
                                     "rest of step (swap check, dt, Outputs, telemetry)",
                                     static_cast<long>(window.mean()) - static_cast<long>(sum));
  print(line);
  (void)comanip::board::text::format(
      line, sizeof line, "  (of pose: its 3 sincos at q1 %.3f, q2 + tilt %.3f, q3 %.3f: %lu)\n",
      static_cast<double>(angles[0]), static_cast<double>(angles[1]), static_cast<double>(angles[2]),
      static_cast<unsigned long>(n_trig));
  print(line);

  (void)comanip::board::text::format(
      line, sizeof line, "BENCH step_instructions min=%lu max=%lu mean=%lu all_min=%lu all_max=%lu target=1000\n",
      static_cast<unsigned long>(window.min), static_cast<unsigned long>(window.max),
      static_cast<unsigned long>(window.mean()), static_cast<unsigned long>(all.min),
      static_cast<unsigned long>(all.max));
  print(line);
  const std::uint32_t limit = COMANIP_STEP_INSTRUCTION_LIMIT;
  if (limit > 0 && all.max > limit) {
    (void)comanip::board::text::format(line, sizeof line, "bench: FAILED: a step took %lu instructions, limit %lu\n",
                                       static_cast<unsigned long>(all.max), static_cast<unsigned long>(limit));
    print(line);
    comanip::board::semihosting::exit(1);
  }
  comanip::board::semihosting::exit(0);
}
