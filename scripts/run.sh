#!/usr/bin/env bash
# The main job: install what is missing, build the firmware image and the host programs, and run
# the paper's experiment (the beta switch, scenarios/paper_beta_switch.toml) in the host
# simulation, printing the summary and writing the signals, the summary and the plots to
# out/paper_beta_switch/. Extra arguments go to `comanip-sim run` (see --help).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh
bash scripts/build.sh
echo
echo "== firmware image =="
ls -l build/stm32f405/board/joint_ctrl_f405/comanip_joint_ctrl_f405.{elf,bin,hex}
echo
echo "== the paper's experiment, host simulation =="
./build/host/sim_host/comanip-sim run scenarios/paper_beta_switch.toml --out out/paper_beta_switch "$@"
