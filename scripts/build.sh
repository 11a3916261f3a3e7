#!/usr/bin/env bash
# Configures and builds both presets: the host (tests, simulation, tools) and the STM32F405 image.
# COMANIP_WERROR=ON makes warnings errors (CI sets it).
set -euo pipefail
cd "$(dirname "$0")/.."
werror="${COMANIP_WERROR:-OFF}"
jobs="$(nproc)"
cmake --preset host -DCOMANIP_WERROR="$werror" >/dev/null
cmake --build --preset host -j "$jobs"
cmake --preset stm32f405 -DCOMANIP_WERROR="$werror" >/dev/null
cmake --build --preset stm32f405 -j "$jobs"
