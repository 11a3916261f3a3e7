#!/usr/bin/env bash
# The whole test suite: install what is missing, build both presets (a cross-build break fails
# here), then run every host test through ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh
bash scripts/build.sh
ctest --preset host -j "$(nproc)"
