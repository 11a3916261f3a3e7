#!/usr/bin/env bash
# Runs a command against a simulated board on a bus: starts `comanip-sim serve SCENARIO --port 0
# --realtime` in the background, waits for it to listen, runs COMMAND... PORT_FILE (the file holds
# the port), stops the simulator and exits with the command's status (77: skipped).
#   usage: with_sim_board.sh COMANIP_SIM SCENARIO WORKDIR COMMAND...
set -uo pipefail
sim=$1 scenario=$2 work=$3
shift 3
mkdir -p "$work"
port_file=$work/port
rm -f "$port_file"
"$sim" serve "$scenario" --port 0 --port-file "$port_file" --realtime --duration 120 >"$work/serve.log" 2>&1 &
sim_pid=$!
trap 'kill $sim_pid 2>/dev/null; wait $sim_pid 2>/dev/null' EXIT
for _ in $(seq 100); do [[ -s $port_file ]] && break; sleep 0.1; done
[[ -s $port_file ]] || { echo "FAIL: comanip-sim serve did not start"; cat "$work/serve.log"; exit 1; }
"$@" "$port_file"
