#!/usr/bin/env bash
# The whole test suite: install what is missing, build both presets (a cross-build break fails
# here), then run every host test through ctest. Then the preset sanitize (clang-14, ASan + UBSan
# at -O1): the unit and protocol tests again under the sanitizers (its loop tests are the longer
# run of README.md), and the fuzz harnesses' bounded smoke runs (docs/fuzzing.md). A sanitizer
# report or a fuzzer crash fails the suite.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="$(nproc)"
bash scripts/bootstrap.sh
bash scripts/build.sh
ctest --preset host -j "$jobs"
# The sanitize build has its own flags (clang's warnings are not held as errors there: docs/fuzzing.md).
# It builds only what its two test presets run (scripts/sanitize_targets.py): the loop and
# virtual-board tests and the benchmarks ran in build/host above.
cmake --preset sanitize -DCOMANIP_WERROR=OFF >/dev/null
targets="$(python3 scripts/sanitize_targets.py build/sanitize sanitize fuzz)"
mapfile -t sanitize_targets <<<"$targets"
cmake --build build/sanitize -j "$jobs" --target "${sanitize_targets[@]}"
ctest --preset sanitize -j "$jobs"
ctest --preset fuzz -j "$jobs"
