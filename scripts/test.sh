#!/usr/bin/env bash
# The whole test suite: install what is missing, build both presets (a cross-build break fails
# here), then run every host test through ctest; the unit and protocol tests again under ASan and
# UBSan; then the fuzz harnesses (preset fuzz, clang-14
# with ASan and UBSan) and their bounded smoke runs (docs/fuzzing.md): a crash fails the suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh
bash scripts/build.sh
ctest --preset host -j "$(nproc)"
# The host tree again under ASan and UBSan (preset host-sanitize: GCC, Debug): its unit and
# protocol labels. Its loop tests take minutes each under the sanitizers: they are the longer run,
# `ctest --preset host-sanitize-loop` (README, "Building by hand").
cmake --preset host-sanitize ${COMANIP_WERROR:+-DCOMANIP_WERROR=$COMANIP_WERROR} >/dev/null
cmake --build --preset host-sanitize -j "$(nproc)"
ctest --preset host-sanitize -j "$(nproc)"
# The fuzz build has its own flags (clang's warnings are not held as errors there: docs/fuzzing.md).
cmake --preset fuzz -DCOMANIP_WERROR=OFF >/dev/null
cmake --build --preset fuzz -j "$(nproc)"
ctest --preset fuzz
