#!/usr/bin/env bash
# Configures (scripts/configure.sh) and builds both presets: the host (tests, simulation, tools)
# and the STM32F405 image. COMANIP_WERROR=ON makes warnings errors (CI sets it); unset, the build
# directories keep what they were configured with.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="$(nproc)"
bash scripts/configure.sh
cmake --build --preset host -j "$jobs"
cmake --build --preset stm32f405 -j "$jobs"
