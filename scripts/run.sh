#!/usr/bin/env bash
# The main job: install what is missing, build the firmware image and the host programs, and run
# the paper's experiment (the beta switch) in the host simulation, printing the results and
# writing the plots. Extra arguments go to the demo (see --help).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh
bash scripts/build.sh
echo
echo "== firmware image =="
ls -l build/stm32f405/board/joint_ctrl_f405/comanip_joint_ctrl_f405.{elf,bin,hex}
echo
echo "== the paper's experiment, host simulation =="
./build/host/sim_host/comanip-core-demo --out out/core_demo "$@"
