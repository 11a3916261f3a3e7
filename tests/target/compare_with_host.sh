#!/bin/sh
# ctest target_emulated_board_matches_host: run the emulated board image in QEMU, keep its USART1
# output, and compare it with the host build of the law on the same inputs.
#   compare_with_host.sh COMPARATOR QEMU_RUN IMAGE USART1_LOG
set -u
comparator="$1"; qemu_run="$2"; image="$3"; log="$4"
sh "$qemu_run" --serial "$log" "$image"
status=$?
if [ "$status" -ne 0 ]; then
  echo "compare_with_host.sh: the emulated image failed (status $status); last lines of its USART1 output:" >&2
  [ -f "$log" ] && tail -n 3 "$log" >&2
  exit 1
fi
exec "$comparator" "$log"
