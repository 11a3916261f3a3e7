#!/usr/bin/env python3
"""Where the instructions of one control step go, exactly, from a QEMU execution trace.

    python3 board/qemu_netduinoplus2/profile_step.py \
        build/stm32f405/board/qemu_netduinoplus2/comanip_qemu_bench.elf [--first 601 --last 700]

Runs the benchmark image once under `-icount shift=0,sleep=off -d exec,nochain,in_asm` (QEMU
logs every translation block it translates and every one it executes), follows each call of
`ComanipLaw<RcmArm4<float>, float>::step` from its entry until execution is back in the caller,
and attributes the instructions of every block executed in between to the function that holds
it (self instructions, from the image's symbol table). Prints, for the mean of the calls
--first..--last (the benchmark's measured window by default), the instructions per function and
per piece of the law. The total agrees with the benchmark's TIM2 count (which also counts the
call instruction itself). A development tool (docs/target-benchmarks.md), not a ctest.
"""
import argparse
import bisect
import collections
import os
import re
import subprocess
import sys
import tempfile

STEP = "comanip::law::ComanipLaw<comanip::arm::RcmArm4<float>, float>::step"

# Functions (by demangled-name pattern) grouped into the pieces of the law, in the step's order.
PIECES = [
    ("sinf/cosf (newlib; the step uses math::sincos, inline in pose)", r"^(sinf|cosf|__kernel_sinf|__kernel_cosf|__ieee754_rem_pio2f|fabsf|__kernel_rem_pio2f|floorf|scalbnf)$"),
    ("pose: 3 sincos, R_ins (RcmArm4::pose)", r"RcmArm4<float>::pose|RcmArm4<float>::kinematics|math::sincos"),
    ("sensor pipelines x2 (read_folded: 6x6 on centred counts, the carried weight, in F_ins)", r"read_folded|read_wrench|carried_weight_wrench|rotate_wrench|gauge_volts|gauge_saturated"),
    ("J^T closed form in F_ins: tau_s, tau_e (RcmArm4::joint_torques, when not inline)", r"joint_torques|transport_o2_to_o1|call_dense_assignment_loop|dense_assignment_loop|Product<"),
    ("organ-force ceiling (closed-form |f_d|)", r"commanded_tip_force|organ_force_ceiling|computeInverseWithCheck|compute_inverse"),
    ("gravity + Coriolis (RcmArm4::feedforward_torque)", r"feedforward_torque|gravity_torque|coriolis_torque|axisymmetric_torque"),
    ("memset/memcpy (Outputs zeroed, copies)", r"^(memset|memcpy|memmove)$"),
    ("step itself: encoders, pose, T12, G(s), the ceiling, the joints' PI, range and duty, telemetry", re.escape(STEP) + r"\(|swap_in_committed_set"),
]


def symbols(elf, nm):
    out = subprocess.run([nm, "-C", "-S", "--defined-only", elf], check=True, capture_output=True,
                         text=True).stdout
    syms = []
    for line in out.splitlines():
        m = re.match(r"^([0-9a-f]+) ([0-9a-f]+) [TtWw] (.*)$", line)
        if m:
            syms.append((int(m.group(1), 16) & ~1, int(m.group(2), 16), m.group(3)))
    syms.sort()
    return syms


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("elf")
    ap.add_argument("--first", type=int, default=601, help="first call of step() to average (1-based)")
    ap.add_argument("--last", type=int, default=700, help="last call of step() to average")
    ap.add_argument("--nm", default="arm-none-eabi-nm")
    ap.add_argument("--qemu", default="qemu-system-arm")
    ap.add_argument("--trace", help="use this trace file instead of running QEMU")
    ap.add_argument("--keep-trace", help="keep the trace in this file (for --trace later)")
    ap.add_argument("--annotate", metavar="NAME",
                    help="also print the disassembly of the functions whose name contains NAME, each "
                         "instruction with its mean executions per step (where the self count goes)")
    ap.add_argument("--objdump", default="arm-none-eabi-objdump")
    ap.add_argument("--step", default=STEP,
                    help="the function whose calls are followed (demangled name, without arguments); "
                         "e.g. comanip::app::JointController::step with comanip_qemu_app_bench.elf")
    args = ap.parse_args()

    syms = symbols(args.elf, args.nm)
    starts = [s[0] for s in syms]

    def function_of(pc):
        i = bisect.bisect_right(starts, pc) - 1
        if i >= 0 and pc < syms[i][0] + max(syms[i][1], 2):
            return syms[i][2]
        return "?"

    # The record-writing step(sample, out), which the interrupt calls (step(sample) wraps it).
    step_syms = [s for s in syms if s[2].startswith(args.step + "(") and (args.step != STEP or "Outputs" in s[2])]
    if not step_syms:
        sys.exit(f"{args.elf}: no {args.step}")
    step_lo, step_size, step_name = step_syms[0]

    trace = args.trace
    tmp = None
    if trace is None:
        if args.keep_trace:
            trace = args.keep_trace
        else:
            tmp = tempfile.NamedTemporaryFile(suffix=".log", delete=False)
            tmp.close()
            trace = tmp.name
        subprocess.run(["timeout", "300", args.qemu, "-M", "netduinoplus2", "-nographic", "-monitor", "none",
                        "-semihosting-config", "enable=on,target=native", "-icount", "shift=0,sleep=off",
                        "-d", "exec,nochain,in_asm", "-D", trace, "-kernel", args.elf],
                       stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    # Parse: "IN:" blocks give each translation's instruction count; the next "Trace" of that pc
    # names its host address, by which later executions are known.
    size_by_host = {}
    pcs_by_host = {}  # host address -> the block's instruction addresses
    pending = {}  # pc -> instruction addresses of the latest translation not yet executed
    calls = []  # per call of step: Counter(function -> instructions)
    pc_calls = []  # per call of step: Counter(instruction address -> executions)
    current_pcs = None
    current = None
    caller_pc = None
    in_block = None
    last_counted = None
    last_outside = None
    with open(trace, errors="replace") as f:
        for line in f:
            if line.startswith("IN:"):
                in_block = []
                continue
            if in_block is not None:
                m = re.match(r"^0x([0-9a-f]+):", line)
                if m:
                    in_block.append(int(m.group(1), 16))
                    continue
                if in_block:
                    pending[in_block[0]] = in_block
                in_block = None
            if line.startswith("Stopped execution of TB chain before"):
                # The block logged last did not run (QEMU left the chain before it, e.g. at the
                # end of an icount budget); it is logged again when it does.
                m = re.match(r"^Stopped execution of TB chain before (0x[0-9a-f]+)", line)
                if m and last_counted is not None and last_counted[0] == m.group(1):
                    _, counter, fn_undo, n_undo, pcs_undo = last_counted
                    counter[fn_undo] -= n_undo
                    if current_pcs is not None:
                        current_pcs.subtract(pcs_undo)
                last_counted = None
                continue
            if line.startswith("Trace"):
                m = re.match(r"^Trace \d+: (0x[0-9a-f]+) \[[0-9a-f]+/([0-9a-f]+)/", line)
                if not m:
                    continue
                host, pc = m.group(1), int(m.group(2), 16)
                if pc in pending:
                    pcs_by_host[host] = pending.pop(pc)
                    size_by_host[host] = len(pcs_by_host[host])
                n = size_by_host.get(host)
                if n is None:
                    continue
                if current is None:
                    if pc == step_lo:
                        current = collections.Counter()
                        current_pcs = collections.Counter()
                        caller_pc = None
                    else:
                        last_outside = pc
                        continue
                # Inside a call of step: back in the caller's function ends it.
                fn = function_of(pc)
                if caller_pc is None:
                    caller_pc = function_of(last_outside)
                if fn == caller_pc and not (step_lo <= pc < step_lo + step_size):
                    calls.append(current)
                    pc_calls.append(current_pcs)
                    current = None
                    current_pcs = None
                    last_outside = pc
                    continue
                current[fn] += n
                current_pcs.update(pcs_by_host[host])
                last_counted = (host, current, fn, n, pcs_by_host[host])
    if tmp is not None:
        os.unlink(tmp.name)

    if len(calls) < args.last:
        sys.exit(f"only {len(calls)} calls of step() in the trace")
    window = calls[args.first - 1:args.last]
    mean = collections.Counter()
    for c in window:
        mean.update(c)
    k = len(window)
    totals = [sum(c.values()) for c in window]
    print(f"step() calls {args.first}..{args.last} of {len(calls)}: "
          f"instructions min {min(totals)}, max {max(totals)}, mean {sum(totals) / k:.1f}")
    print("\nper function (self instructions, mean per step):")
    for fn, n in sorted(mean.items(), key=lambda x: -x[1]):
        short = re.sub(r"\(.*", "", fn)
        print(f"  {n / k:8.1f}  {short[:110]}")
    print("\nper piece of the law (mean per step):")
    assigned = set()
    for name, pattern in PIECES:
        n = sum(v for fn, v in mean.items() if fn not in assigned and re.search(pattern, fn))
        assigned |= {fn for fn in mean if re.search(pattern, fn)}
        print(f"  {n / k:8.1f}  {name}")
    rest = sum(v for fn, v in mean.items() if fn not in assigned)
    if rest:
        print(f"  {rest / k:8.1f}  other: {', '.join(sorted(re.sub(r'[(].*', '', f) for f in mean if f not in assigned))[:300]}")
    print(f"  {sum(mean.values()) / k:8.1f}  total")

    if args.annotate:
        pc_mean = collections.Counter()
        for c in pc_calls[args.first - 1:args.last]:
            pc_mean.update(c)
        dis = subprocess.run([args.objdump, "-d", "-C", "--no-show-raw-insn", args.elf], check=True,
                             capture_output=True, text=True).stdout
        inside = False
        for line in dis.splitlines():
            m = re.match(r"^[0-9a-f]+ <(.*)>:$", line)
            if m:
                inside = args.annotate in m.group(1)
                if inside:
                    print(f"\n{line}")
                continue
            if not inside:
                continue
            m = re.match(r"^ *([0-9a-f]+):", line)
            if m:
                n = pc_mean.get(int(m.group(1), 16), 0) / k
                print(f"{n:6.2f} {line}" if n else f"       {line}")


if __name__ == "__main__":
    main()
