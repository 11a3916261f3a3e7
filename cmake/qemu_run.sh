#!/bin/sh
# Runs a firmware image on QEMU 7.2's netduinoplus2 (an STM32F405) as the target tests do:
#
#   sh cmake/qemu_run.sh [--timeout SECONDS] [--serial FILE] IMAGE.elf
#
#   qemu-system-arm -M netduinoplus2 -nographic -monitor none \
#     -semihosting-config enable=on,target=native -icount shift=0,sleep=off -kernel IMAGE.elf
#
# USART1 (serial0) goes to stdout, or to FILE with --serial; semihosting output goes to stderr.
# `-icount shift=0,sleep=off` makes the run deterministic (one instruction per nanosecond of
# virtual time; no wall-clock sleep). The exit status is the image's (SYS_EXIT_EXTENDED), 124 on a
# timeout (default 60 s), 1 if the image or QEMU is missing: never a silent skip.
set -u
timeout_s=60
serial=""
while [ $# -gt 1 ]; do
  case "$1" in
    --timeout) timeout_s="$2"; shift 2 ;;
    --serial) serial="$2"; shift 2 ;;
    *) break ;;
  esac
done
if [ $# -ne 1 ]; then
  echo "usage: $0 [--timeout SECONDS] [--serial FILE] IMAGE.elf" >&2
  exit 1
fi
image="$1"
if [ ! -f "$image" ]; then
  echo "qemu_run.sh: $image does not exist: build the stm32f405 preset first" >&2
  echo "  (cmake --preset stm32f405 && cmake --build --preset stm32f405, or scripts/build.sh)" >&2
  exit 1
fi
if ! command -v qemu-system-arm >/dev/null 2>&1; then
  echo "qemu_run.sh: qemu-system-arm not found: install Debian's qemu-system-arm (scripts/bootstrap.sh)" >&2
  exit 1
fi
if [ -n "$serial" ]; then
  rm -f "$serial"
  set -- -serial "file:$serial"
else
  set --
fi
timeout "$timeout_s" qemu-system-arm -M netduinoplus2 -nographic -monitor none "$@" \
  -semihosting-config enable=on,target=native -icount shift=0,sleep=off \
  -kernel "$image" </dev/null
status=$?
if [ "$status" -eq 124 ]; then
  echo "qemu_run.sh: $image timed out after ${timeout_s} s (a fault waits in safe_stop(): QEMU has no watchdog)" >&2
elif [ "$status" -ne 0 ]; then
  echo "qemu_run.sh: $image exited with status $status" >&2
fi
exit "$status"
