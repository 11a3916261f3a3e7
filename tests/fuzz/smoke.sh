#!/usr/bin/env bash
# The fuzz targets' ctests (tests/fuzz/CMakeLists.txt, docs/fuzzing.md).
#   smoke.sh smoke  FUZZER SEEDS WORK SECONDS   fuzz for SECONDS from the seeds; new inputs go to
#                                               WORK (never into the repository's corpus); fails
#                                               on any crash, leak, timeout or broken invariant
#   smoke.sh replay FUZZER SEEDS CRASHES        run every seed and every saved reproducer once
set -euo pipefail
mode=$1 fuzzer=$2 seeds=$3
case "$mode" in
  smoke)
    work=$4 seconds=$5
    rm -rf "$work" && mkdir -p "$work/new" "$work/artifacts"
    # -timeout: one input over 10 s is a hang; -rss_limit_mb: the board's memory is bounded.
    exec "$fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="$work/artifacts/" "$work/new" "$seeds"
    ;;
  replay)
    crashes=$4
    inputs=("$seeds"/*)
    if [ -d "$crashes" ]; then inputs+=("$crashes"/*); fi
    exec "$fuzzer" -runs=1 "${inputs[@]}"
    ;;
  *) echo "smoke.sh: unknown mode $mode" >&2; exit 2 ;;
esac
