// Instruction count, stack and result of one passivity check (firmware/passivity/) on the
// emulated Cortex-M4F, as the parameter-staging path would run it: check_rcm<float>(params) on
// the board grid (docs/passivity.md §6).
//
// Run under `-icount shift=0,sleep=off` (cmake/qemu_run.sh): QEMU then advances virtual time by
// 1 ns an instruction and TIM2 counts at 1 GHz, so the difference of two TIM2->CNT reads is the
// number of instructions between them (the empty difference is subtracted). Deterministic.
//
// For each gain set: the instructions of the whole check (the gate and the sampled-data warning)
// and of the gate alone, the deepest stack the check used (the stack below the caller is painted
// before the call and scanned after it), and the verdicts and margins (compare with
// `comanip-passivity --scalar float`). The image links no heap, like the board's: the check must
// link without malloc. Exit status 0; 4 if TIM2 does not count (not run with -icount); 5 if a
// set's verdict is not the expected one (docs/passivity.md §7) or solving every point changes it.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "board/qemu_netduinoplus2/emulated_board.hpp"
#include "board/qemu_netduinoplus2/instruction_count.hpp"
#include "board/qemu_netduinoplus2/semihosting.hpp"
#include "board/qemu_netduinoplus2/text_format.hpp"
#include "firmware/law/rcm_law.hpp"
#include "firmware/passivity/rcm_passivity.hpp"

extern "C" {
extern std::uint32_t _sstack[];  // linker/stm32f405xg_sections.ld: the lowest stack address
}

namespace {

namespace em = comanip::board::emulated;
namespace pv = comanip::passivity;
using Params = pv::RcmLawParams;
using Report = pv::Report<4, float>;

em::InstructionCounter g_counter;

void print(const char* s) { comanip::board::semihosting::write0(s); }

constexpr std::uint32_t kPaint = 0x5AA5C33Cu;

// Paints the free stack from its limit up to a little below the current stack pointer.
[[gnu::noinline]] std::uintptr_t paint_stack() {
  std::uintptr_t sp = 0;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  auto* lo = reinterpret_cast<volatile std::uint32_t*>(reinterpret_cast<std::uintptr_t>(_sstack));
  auto* hi = reinterpret_cast<volatile std::uint32_t*>(sp - 64);
  for (volatile std::uint32_t* p = lo; p < hi; ++p) *p = kPaint;
  return sp;
}

// Bytes of stack used below `sp` since the paint: the lowest word that is no longer the pattern.
std::uint32_t stack_used(std::uintptr_t sp) {
  auto* p = reinterpret_cast<const volatile std::uint32_t*>(reinterpret_cast<std::uintptr_t>(_sstack));
  while (reinterpret_cast<std::uintptr_t>(p) < sp - 64 && *p == kPaint) ++p;
  return static_cast<std::uint32_t>(sp - reinterpret_cast<std::uintptr_t>(p));
}

Report g_report;  // outside the measured frame: the result is constructed over it

// The check as the staging path runs it (check_rcm on the board grid), or with a part of it off:
// `sampled` false is the gate alone; `prune` false solves every point's eigenvalue, the worst case
// of the work for the same result.
[[gnu::noinline]] void run_check(const Params& p, bool sampled, bool prune) {
  pv::CheckOptions<4, float> o = pv::rcm_options<float>(p.config.arm, pv::GridPreset::kBoard);
  o.sampled = sampled;
  o.prune = prune;
  g_report = pv::check_rcm<float>(p, o);
}

const char* joint_name(int j) {
  switch (j) {
    case 0: return "yaw";
    case 1: return "pitch";
    case 2: return "roll";
    case 3: return "insertion";
    default: return "-";
  }
}

const char* binding_name(pv::Condition c) {
  switch (c) {
    case pv::Condition::kNone: return "none";
    case pv::Condition::kIntegratorResidue: return "residue";
    case pv::Condition::kHighFrequencyGrowth: return "M Kp != Kp M";
    case pv::Condition::kLowFrequencyLimit: return "omega -> 0+";
    case pv::Condition::kHighFrequencyLimit: return "omega -> inf";
    case pv::Condition::kInteriorFrequency: return "interior omega";
    case pv::Condition::kAllFrequencies: return "every omega";
  }
  return "?";
}

void print_port(const char* name, const pv::PortResult<4, float>& r) {
  char line[200];
  (void)comanip::board::text::format(
      line, sizeof line, "    %s %-11s margin %.5g (bound %.5g), %s, joint %s, q2 %.3f q4 %.3f\n", name,
      r.passive ? "passive" : "NOT passive", static_cast<double>(r.margin), static_cast<double>(r.margin_bound),
      binding_name(r.binding), joint_name(r.joint), static_cast<double>(r.q(1)), static_cast<double>(r.q(3)));
  print(line);
}

struct Case {
  const char* name;
  Params params;
  bool passive_expected;
};

}  // namespace

int main() {
  char line[400];
  const std::uint32_t ten_nops = g_counter.calibrate();
  if (ten_nops != 10) {
    (void)comanip::board::text::format(
        line, sizeof line,
        "bench: TIM2 does not count instructions (10 nops measured %lu): run under -icount shift=0\n",
        static_cast<unsigned long>(ten_nops));
    print(line);
    comanip::board::semihosting::exit(4);
  }

  static Case cases[6];
  cases[0] = {"reference set", comanip::law::reference_rcm_params(), true};
  // The set the law's owner first ran: meets the paper's eq. 22, Y_u fails at omega -> inf.
  cases[1] = {"Kp 1, f_c 5 Hz, B 1/1/0.1/10 (Y_u fails, omega -> inf)", comanip::law::reference_rcm_params(), false};
  cases[1].params.gains.kp = {1.0f, 1.0f, 1.0f, 1.0f};
  cases[1].params.gains.filter_cutoff_Hz = {5.0f, 5.0f, 5.0f, 5.0f};
  cases[1].params.gains.damping = {1.0f, 1.0f, 0.1f, 10.0f};
  cases[2] = {"Ki 30, f_c 0.5 Hz (Y_u fails at 0+, Y_e fails)", comanip::law::reference_rcm_params(), false};
  cases[2].params.gains.ki_per_s = {30.0f, 30.0f, 30.0f, 30.0f};
  cases[2].params.gains.filter_cutoff_Hz = {0.5f, 0.5f, 0.5f, 0.5f};
  cases[3] = {"Kp roll 1 != Kp yaw 0.5 (Y_e: M Kp != Kp M)", comanip::law::reference_rcm_params(), false};
  cases[3].params.gains.kp = {0.5f, 0.5f, 1.0f, 0.5f};
  // An arm whose cradle COM is off the pitch plane couples yaw and pitch too (M12 != 0): a 3x3
  // block, the general eigenvalue routine at every point.
  cases[4] = {"cradle COM x 15 mm (M12 != 0: yaw, pitch, roll coupled)", comanip::law::reference_rcm_params(), true};
  cases[4].params.config.arm.pitch_com_m.x() = 0.015f;
  cases[5] = {"the same arm, Kp 1, f_c 5 Hz, B 1/1/0.1/10", cases[4].params, false};
  cases[5].params.gains.kp = {1.0f, 1.0f, 1.0f, 1.0f};
  cases[5].params.gains.filter_cutoff_Hz = {5.0f, 5.0f, 5.0f, 5.0f};
  cases[5].params.gains.damping = {1.0f, 1.0f, 0.1f, 10.0f};

  print("comanip passivity check on the emulated Cortex-M4F (float, board grid); instructions\n");
  int wrong = 0;
  std::uint32_t worst = 0, deepest = 0;
  for (const Case& c : cases) {
    std::uintptr_t sp = paint_stack();
    const std::uint32_t full = g_counter.count([&] { run_check(c.params, true, true); });
    const std::uint32_t stack_full = stack_used(sp);
    const Report full_report = g_report;
    sp = paint_stack();
    const std::uint32_t gate = g_counter.count([&] { run_check(c.params, false, true); });
    const std::uint32_t stack_gate = stack_used(sp);
    sp = paint_stack();
    const std::uint32_t all = g_counter.count([&] { run_check(c.params, true, false); });
    const std::uint32_t stack_all = stack_used(sp);
    // The same verdicts and margins (to float rounding: solving every point also lets a sweep value
    // a rounding below its limit through, where pruning keeps the limit).
    auto close = [](float a, float b) { return a == b || std::fabs(a - b) <= 1e-5f * (1.0f + std::fabs(a)); };
    const bool same = g_report.passive() == full_report.passive() &&
                      close(g_report.surgeon.margin, full_report.surgeon.margin) &&
                      close(g_report.surgeon.margin_bound, full_report.surgeon.margin_bound) &&
                      close(g_report.organ.margin, full_report.organ.margin) &&
                      close(g_report.organ.margin_bound, full_report.organ.margin_bound);
    worst = all > worst ? all : worst;
    deepest = stack_full > deepest ? stack_full : deepest;
    deepest = stack_all > deepest ? stack_all : deepest;
    (void)comanip::board::text::format(
        line, sizeof line,
        "  %s\n    check %lu (gate alone %lu; every point solved %lu%s); stack %lu B (gate %lu B)\n"
        "    points %ld: %ld in closed form, %ld by the general eigenvalue routine (%ld unpruned)\n",
        c.name, static_cast<unsigned long>(full), static_cast<unsigned long>(gate), static_cast<unsigned long>(all),
        same ? "" : ", RESULT DIFFERS", static_cast<unsigned long>(stack_full), static_cast<unsigned long>(stack_gate),
        full_report.work.points, full_report.work.closed_form, full_report.work.hermitian, g_report.work.hermitian);
    print(line);
    if (!same) ++wrong;
    if (full_report.error) {
      (void)comanip::board::text::format(line, sizeof line, "    input error: %s (%s)\n", full_report.error.what,
                                         pv::describe(full_report.error.code));
      print(line);
      ++wrong;
      continue;
    }
    print_port("Y_u", full_report.surgeon);
    print_port("Y_e", full_report.organ);
    (void)comanip::board::text::format(line, sizeof line,
                                       "    sampled: Y_u %.4g, passive below %.4g rad/s; Y_e %.4g, below %.4g rad/s\n",
                                       static_cast<double>(full_report.sampled_surgeon.margin),
                                       static_cast<double>(full_report.sampled_surgeon.passive_below_rad_s),
                                       static_cast<double>(full_report.sampled_organ.margin),
                                       static_cast<double>(full_report.sampled_organ.passive_below_rad_s));
    print(line);
    if (full_report.passive() != c.passive_expected) {
      print("    VERDICT NOT THE EXPECTED ONE\n");
      ++wrong;
    }
  }
  (void)comanip::board::text::format(line, sizeof line,
                                     "worst case (every point solved): %lu instructions (%.1f ms at 168 MHz and 1.3 cycles an "
                                     "instruction); deepest stack %lu B\n",
                                     static_cast<unsigned long>(worst), static_cast<double>(worst) * 1.3 / 168e3,
                                     static_cast<unsigned long>(deepest));
  print(line);
  comanip::board::semihosting::exit(wrong == 0 ? 0 : 5);
}
