#!/usr/bin/env bash
# A long run of one fuzz target (docs/fuzzing.md): from its seeds, up to RUNS executions or
# SECONDS, whichever comes first, with the harness of the preset fuzz-long (-O2, UBSan, no ASan:
# several times the executions a second of the sanitize build). Then every input of the corpus the
# run grew is replayed once under ASan + UBSan (the preset sanitize's harness), so that a memory
# error the fast build cannot see still fails the run. The corpus is kept in
# build/fuzz-long/long/TARGET/corpus (a second run continues from it); a crash is written to
# build/fuzz-long/long/TARGET/ and fails the run.
#   bash tests/fuzz/long_run.sh TARGET [RUNS [SECONDS]]     defaults: 10^7 runs, 24 h
# Needs both harnesses built: cmake --preset fuzz-long && cmake --build --preset fuzz-long, and
# cmake --preset sanitize && cmake --build --preset fuzz.
set -euo pipefail
cd "$(dirname "$0")/../.."
target=$1 runs=${2:-10000000} seconds=${3:-86400}
dir=build/fuzz-long/long/$target
mkdir -p "$dir/corpus"
build/fuzz-long/tests/fuzz/fuzz_"$target" -runs="$runs" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
  -print_final_stats=1 -artifact_prefix="$dir/" "$dir/corpus" tests/fuzz/corpus/"$target"
echo "long_run.sh: replaying $(find "$dir/corpus" -type f | wc -l) corpus inputs under ASan + UBSan"
build/sanitize/tests/fuzz/fuzz_"$target" -runs=0 -timeout=60 -rss_limit_mb=2048 -artifact_prefix="$dir/asan-" \
  "$dir/corpus"
