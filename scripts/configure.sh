#!/usr/bin/env bash
# Configures both presets (host, stm32f405) as build.sh, and so run.sh and test.sh, do. Every
# README command configures the same way, so that each reuses what another built:
# COMANIP_WERROR=ON or OFF in the environment sets warnings-as-errors; unset, the build directory
# keeps the value it has (OFF on a fresh one), so `bash scripts/run.sh` after CI's `.ci/run`
# (COMANIP_WERROR=ON) reuses CI's build instead of recompiling everything with other flags.
set -euo pipefail
cd "$(dirname "$0")/.."
args=()
if [ -n "${COMANIP_WERROR:-}" ]; then args+=("-DCOMANIP_WERROR=$COMANIP_WERROR"); fi
for preset in host stm32f405; do
  cmake --preset "$preset" "${args[@]}" >/dev/null
done
