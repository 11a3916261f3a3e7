// Instruction count of one control step on the emulated Cortex-M4F, on a path-coverage set of
// steps (docs/target-benchmarks.md §1).
//
// Run under `-icount shift=0,sleep=off`: QEMU then advances virtual time by 1 ns an instruction
// and TIM2 counts at 1 GHz, so the difference of two TIM2->CNT reads is the number of instructions
// executed between them (the empty difference, measured first, is subtracted). Deterministic:
// the same image gives the same counts on every run and every host.
//
// What is counted: RcmLaw::step(sample, out) as the control interrupt calls it (the out-of-line
// function of libcomanip_firmware, call and return included), in these cases, each a set of steps
// that all take the case's path (checked on the status bits, and for the limits on the commands:
// a case none of whose steps takes its path fails the bench):
//   - ceiling off / ceiling on: the synthetic sequence (synthetic_inputs.hpp), 1000 steps, split
//     by kForceCeiling; steps with any other status bit are left out of both (they are the other
//     cases' paths);
//   - statistics: the sequence's steps in which the β ramp's statistics update a joint's mean and
//     noise (BetaRamp::observe's update half, one joint every kStatsEvery steps);
//   - every joint limited: the encoders turning every joint faster than the bus holds, so that
//     each joint's reachable range collapses and every command is clamped to it (kTorqueLimited on
//     every joint: its τ is an end of control::reachable_torque's range);
//   - undervoltage: the bus at 0 V (kBusUndervoltage);
//   - sensors saturated: one gauge of each sensor at the rail (kSensor1Saturated, kSensor2Saturated);
//   - β ramp: the steps of an error-bounded β ramp (BetaRamp's governor, every joint's ε_τ filtered);
//     the swap step that starts it is reported apart (once per commit; not in the worst case).
// Output through semihosting; exit status 0, or 1 if COMANIP_STEP_INSTRUCTION_LIMIT is set (> 0)
// and the worst case's worst step exceeds it, 2 if a case does not take its path, 3 if the
// parameter set is refused, 4 if TIM2 does not count (not run with -icount).
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "board/qemu_netduinoplus2/emulated_board.hpp"
#include "board/qemu_netduinoplus2/instruction_count.hpp"
#include "board/qemu_netduinoplus2/semihosting.hpp"
#include "board/qemu_netduinoplus2/synthetic_inputs.hpp"
#include "board/qemu_netduinoplus2/text_format.hpp"
#include "firmware/law/rcm_law.hpp"

#ifndef COMANIP_STEP_INSTRUCTION_LIMIT
#define COMANIP_STEP_INSTRUCTION_LIMIT 0
#endif

namespace {

namespace em = comanip::board::emulated;
namespace law = comanip::law;
using law::RcmLaw;
using JointVector = RcmLaw::JointVector;
constexpr std::size_t kN = static_cast<std::size_t>(em::kJoints);

constexpr std::uint32_t kSequence = 1000;
constexpr std::uint32_t kCaseSteps = 50;  // measured steps of each constructed case

RcmLaw g_law;
RcmLaw::Out g_out;  // the caller's record, which each step writes whole (as the interrupt's)
// step() through a pointer the compiler cannot see through: the call reaches the out-of-line
// RcmLaw::step of libcomanip_firmware (rcm_law.cpp's explicit instantiation), as the control
// interrupt's does, instead of a copy inlined here. The pointer's load and the indirect call add
// 3 instructions to the count.
void (RcmLaw::*volatile g_step)(const RcmLaw::Sample&, RcmLaw::Out&) = &RcmLaw::step;

em::InstructionCounter g_counter;

// One counted step of the law on `s`, into g_out.
std::uint32_t counted_step(const em::Sample& s) {
  const std::uint32_t n = g_counter.count([&] { (g_law.*g_step)(s, g_out); });
  em::keep(g_out);
  return n;
}

void print(const char* s) { comanip::board::semihosting::write0(s); }

using Stats = em::CountStats;

// Every joint's command at an end of the range the step limits it to (control::reachable_torque
// with the record's q̇ and bus voltage, formed here as the law forms it).
bool every_joint_limited(const RcmLaw::Params& p, const law::Telemetry<em::kJoints>& t) {
  if ((t.status & law::kTorqueLimited) == 0u) return false;
  for (std::size_t j = 0; j < kN; ++j) {
    const comanip::control::TorqueRange r =
        comanip::control::reachable_torque(comanip::control::motor_coefficients(p.config.motors[j]), t.qd[j], t.bus_V,
                                           p.config.duty_limit, p.gains.torque_limit[j]);
    if (!(t.tau[j] == r.lo || t.tau[j] == r.hi)) return false;
  }
  return true;
}

}  // namespace

int main() {
  char line[200];
  const std::uint32_t ten_nops = g_counter.calibrate();
  if (ten_nops != 10) {
    (void)comanip::board::text::format(
        line, sizeof line,
        "bench: TIM2 does not count instructions (10 nops measured %lu): run under -icount shift=0\n",
        static_cast<unsigned long>(ten_nops));
    print(line);
    comanip::board::semihosting::exit(4);
  }

  RcmLaw::Params params = law::reference_rcm_params();
  if (g_law.stage(params) || !g_law.commit()) {
    print("bench: parameter set refused\n");
    comanip::board::semihosting::exit(3);
  }
  const auto& q0 = em::kReferencePose;
  g_law.reset(em::synthetic_sample(0), JointVector(q0[0], q0[1], q0[2], q0[3]));

  Stats ceiling_off{"nominal, organ-force ceiling off"}, ceiling_on{"nominal, organ-force ceiling on"};
  Stats statistics{"beta ramp's statistics update"}, limited{"every joint at its limit"};
  Stats undervoltage{"bus undervoltage"}, saturated{"both sensors saturated"}, ramp{"error-bounded beta ramp"};
  Stats bumpless{"bumpless beta ramp"};

  // ---- the synthetic sequence ----
  for (std::uint32_t k = 1; k <= kSequence; ++k) {
    const em::Sample s = em::synthetic_sample(k);
    std::array<float, kN> mean_before{};
    for (std::size_t j = 0; j < kN; ++j) mean_before[j] = g_law.beta_ramp().eps_mean(j);
    const std::uint32_t n = counted_step(s);
    const std::uint32_t status = g_out.telemetry.status;
    if ((status & ~law::kForceCeiling) == 0u) ((status & law::kForceCeiling) != 0u ? ceiling_on : ceiling_off).add(n, status);
    bool updated = false;
    for (std::size_t j = 0; j < kN; ++j) updated = updated || g_law.beta_ramp().eps_mean(j) != mean_before[j];
    if (updated) statistics.add(n, status);
  }
  std::uint32_t k = kSequence;

  // ---- every joint faster than the bus holds: each range collapses to one torque ----
  // Joint speed 1.5 × D V_bus / |k_t N| (its back-EMF alone above the bus's reach), as encoder
  // counts a step; 200 steps for the q̇ filter to settle, then the measured ones.
  {
    em::Sample s = em::synthetic_sample(k);
    std::array<std::uint32_t, kN> raw = s.encoder_counts;
    std::array<std::int32_t, kN> per_step{};
    const float bus_V = static_cast<float>(s.bus_voltage_counts) * params.config.bus_volts_per_count;
    const float period_s = 1.0f / params.config.control_rate_Hz;
    for (std::size_t j = 0; j < kN; ++j) {
      const auto& m = params.config.motors[j];
      const float speed = 1.5f * params.config.duty_limit * bus_V / std::fabs(m.torque_constant_NmA * m.gear_ratio);
      per_step[j] = static_cast<std::int32_t>(std::ceil(speed * period_s / std::fabs(params.config.encoders[j].position_per_count)));
    }
    for (std::uint32_t i = 0; i < 200 + kCaseSteps; ++i) {
      s = em::synthetic_sample(++k);
      for (std::size_t j = 0; j < kN; ++j) {
        raw[j] += static_cast<std::uint32_t>(per_step[j]);
        s.encoder_counts[j] = raw[j] & (params.config.encoders[j].counter_bits == 32
                                            ? 0xFFFFFFFFu
                                            : (1u << params.config.encoders[j].counter_bits) - 1u);
      }
      const std::uint32_t n = counted_step(s);
      if (i >= 200 && every_joint_limited(params, g_out.telemetry)) limited.add(n, g_out.telemetry.status);
    }
    // Back to the sequence's encoders: reference them again where they are.
    const em::Sample back = em::synthetic_sample(++k);
    JointVector q;
    for (std::size_t j = 0; j < kN; ++j) q(static_cast<Eigen::Index>(j)) = q0[j];
    g_law.reset(back, q);
  }

  // ---- the bus in undervoltage; both sensors at a rail ----
  for (std::uint32_t i = 0; i < kCaseSteps; ++i) {
    em::Sample s = em::synthetic_sample(++k);
    s.bus_voltage_counts = 0;
    const std::uint32_t n = counted_step(s);
    if ((g_out.telemetry.status & law::kBusUndervoltage) != 0u) undervoltage.add(n, g_out.telemetry.status);
  }
  for (std::uint32_t i = 0; i < kCaseSteps; ++i) {
    em::Sample s = em::synthetic_sample(++k);
    s.sensor1_counts[0] = 0;
    s.sensor2_counts[3] = 4095;
    const std::uint32_t n = counted_step(s);
    constexpr std::uint32_t both = law::kSensor1Saturated | law::kSensor2Saturated;
    if ((g_out.telemetry.status & both) == both) saturated.add(n, g_out.telemetry.status);
  }

  // ---- an error-bounded β ramp to a new β (the CAN handler's default kind) ----
  std::uint32_t swap_n = 0, swap_status = 0;
  {
    params.gains.beta *= 0.8f;
    if (g_law.stage(params, law::BetaRampSpec{0.02f, 2.5f}) || !g_law.commit()) {
      print("bench: the ramp's parameter set refused\n");
      comanip::board::semihosting::exit(3);
    }
    swap_n = counted_step(em::synthetic_sample(++k));
    swap_status = g_out.telemetry.status;
    for (std::uint32_t i = 0; i < kCaseSteps && g_law.beta_ramping(); ++i) {
      const std::uint32_t n = counted_step(em::synthetic_sample(++k));
      if (g_law.beta_ramping()) ramp.add(n, g_out.telemetry.status);
    }
  }
  // ---- a bumpless β ramp back (the CAN handler's default): every joint's integral coupled to G τ_s ----
  {
    params.gains.beta /= 0.8f;
    if (g_law.stage(params, law::bumpless_ramp(0.02f)) || !g_law.commit()) {
      print("bench: the bumpless ramp's parameter set refused\n");
      comanip::board::semihosting::exit(3);
    }
    (void)counted_step(em::synthetic_sample(++k));  // the swap, as above
    for (std::uint32_t i = 0; i < kCaseSteps && g_law.beta_ramp().transfer() != 0.0f; ++i) {
      const std::uint32_t n = counted_step(em::synthetic_sample(++k));
      if (g_law.beta_ramp().transfer() != 0.0f) bumpless.add(n, g_out.telemetry.status);
    }
  }

  (void)comanip::board::text::format(
      line, sizeof line,
      "bench: one control step, instructions (TIM2 under -icount shift=0, %lu of timer overhead subtracted)\n",
      static_cast<unsigned long>(g_counter.overhead()));
  print(line);
  const Stats* cases[] = {&ceiling_off, &ceiling_on, &statistics, &limited, &undervoltage, &saturated, &ramp, &bumpless};
  std::uint32_t worst = 0;
  const char* worst_name = "";
  bool all_taken = true;
  for (const Stats* c : cases) {
    (void)comanip::board::text::format(line, sizeof line, "  %-34s %4lu steps: min %5lu max %5lu mean %5lu (status 0x%03lx)\n",
                                       c->name, static_cast<unsigned long>(c->n), static_cast<unsigned long>(c->min),
                                       static_cast<unsigned long>(c->max), static_cast<unsigned long>(c->mean()),
                                       static_cast<unsigned long>(c->status_or));
    print(line);
    if (c->n == 0) {
      all_taken = false;
      (void)comanip::board::text::format(line, sizeof line, "bench: FAILED: no step took the path \"%s\"\n", c->name);
      print(line);
    }
    if (c->max > worst) {
      worst = c->max;
      worst_name = c->name;
    }
  }
  (void)comanip::board::text::format(line, sizeof line, "  (the swap that starts the ramp: %lu, status 0x%03lx)\n",
                                     static_cast<unsigned long>(swap_n), static_cast<unsigned long>(swap_status));
  print(line);
  const std::uint32_t limit = COMANIP_STEP_INSTRUCTION_LIMIT;
  // The product's budget on the worst step (docs/target-benchmarks.md), said beside the limit the
  // bench enforces, which guards against regressions until the step is within the budget.
  constexpr std::uint32_t kBudget = 1100;
  (void)comanip::board::text::format(
      line, sizeof line, "BENCH step_instructions worst=%lu (%s) nominal_mean=%lu limit=%lu budget=%lu (%s)\n",
      static_cast<unsigned long>(worst), worst_name, static_cast<unsigned long>(ceiling_on.mean()),
      static_cast<unsigned long>(limit), static_cast<unsigned long>(kBudget), worst <= kBudget ? "met" : "NOT met");
  print(line);
  if (!all_taken) comanip::board::semihosting::exit(2);
  if (limit > 0 && worst > limit) {
    (void)comanip::board::text::format(line, sizeof line, "bench: FAILED: the worst step took %lu instructions, limit %lu\n",
                                       static_cast<unsigned long>(worst), static_cast<unsigned long>(limit));
    print(line);
    comanip::board::semihosting::exit(1);
  }
  comanip::board::semihosting::exit(0);
}
