#!/usr/bin/env bash
# A long run of one fuzz target (docs/fuzzing.md): from its seeds, up to RUNS executions or
# SECONDS, whichever comes first; the corpus it grows is kept in build/sanitize/long/TARGET/corpus (a
# second run continues from it), a crash is written to build/sanitize/long/TARGET/ and fails the run.
#   bash tests/fuzz/long_run.sh TARGET [RUNS [SECONDS]]     defaults: 10^7 runs, 24 h
# Needs the harnesses built (cmake --preset sanitize && cmake --build --preset fuzz).
set -euo pipefail
cd "$(dirname "$0")/../.."
target=$1 runs=${2:-10000000} seconds=${3:-86400}
dir=build/sanitize/long/$target
mkdir -p "$dir/corpus"
exec build/sanitize/tests/fuzz/fuzz_"$target" -runs="$runs" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
  -print_final_stats=1 -artifact_prefix="$dir/" "$dir/corpus" tests/fuzz/corpus/"$target"
