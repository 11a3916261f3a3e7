#!/usr/bin/env bash
# The whole test suite: install what is missing, build both presets (a cross-build break fails
# here), then run every host test through ctest; then the fuzz harnesses (preset fuzz, clang-14
# with ASan and UBSan) and their bounded smoke runs (docs/fuzzing.md): a crash fails the suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh
bash scripts/build.sh
ctest --preset host -j "$(nproc)"
# The fuzz build has its own flags (clang's warnings are not held as errors there: docs/fuzzing.md).
cmake --preset fuzz -DCOMANIP_WERROR=OFF >/dev/null
cmake --build --preset fuzz -j "$(nproc)"
ctest --preset fuzz
