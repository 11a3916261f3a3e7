#!/usr/bin/env bash
# `comanip-sim serve --log FILE` writes the bus in candump's log format, which `comanip-can decode`
# reads: serve one board with --log, run `status` and `get beta` against it, stop the simulator,
# then decode the log. Checked: decode takes every line (exit 0, no malformed line); the log has
# exactly the frames the simulator counted on the bus (its "frames from the host N, to the host
# M" at the end: N + M lines); the host's VersionRequest and ParamRead of beta (index 0) to node 1
# and the board's Version and ParamReply are there, decoded.
#   usage: serve_log.sh COMANIP_SIM COMANIP_CAN SCENARIO WORKDIR
set -euo pipefail
sim=$1 tool=$2 scenario=$3 work=$4
mkdir -p "$work"
port_file=$work/port log=$work/bus.log
rm -f "$port_file" "$log"
fail() { echo "FAIL: $*"; exit 1; }

"$sim" serve "$scenario" --port 0 --port-file "$port_file" --realtime --duration 120 --log "$log" \
  >"$work/serve.log" 2>&1 &
sim_pid=$!
trap 'kill $sim_pid 2>/dev/null || true; wait $sim_pid 2>/dev/null || true' EXIT
for _ in $(seq 100); do [[ -s $port_file ]] && break; sleep 0.1; done
[[ -s $port_file ]] || { cat "$work/serve.log"; fail "comanip-sim serve did not start"; }
can() { "$tool" --socketcand "127.0.0.1:$(cat "$port_file")" --bus can0 --timeout 300ms --node 1 "$@"; }
# The board answers once its node is up (it sends heartbeats from the start): wait for it.
for _ in $(seq 50); do can status >"$work/status.txt" 2>&1 && break; sleep 0.2; done
can status || fail "status"
can get beta || fail "get beta"

kill -TERM $sim_pid
wait $sim_pid || fail "comanip-sim serve exited $? on SIGTERM"
trap - EXIT
cat "$work/serve.log"
counts=$(grep -o 'frames from the host [0-9]*, to the host [0-9]*' "$work/serve.log") || fail "no frame counts"
from_host=$(awk '{print $5}' <<<"${counts//,/}")
to_host=$(awk '{print $9}' <<<"${counts//,/}")
lines=$(wc -l <"$log")
echo "log: $lines lines; the simulator counted $from_host from the host + $to_host to the host"
[[ $lines -eq $((from_host + to_host)) ]] || fail "the log has $lines frames, the bus carried $((from_host + to_host))"

"$tool" decode "$log" >"$work/decoded.txt" 2>"$work/decode_err.txt" || { cat "$work/decode_err.txt"; fail "decode exited $?"; }
[[ $(wc -l <"$work/decoded.txt") -eq $lines ]] || fail "decode printed $(wc -l <"$work/decoded.txt") lines for $lines frames"
head -3 "$work/decoded.txt"
grep -Eq '^\([0-9]+\.[0-9]{6}\) can0 04E \[0\]  node 1 VersionRequest$' "$work/decoded.txt" || fail "no VersionRequest to node 1"
grep -Eq ' node 1 Version protocol ' "$work/decoded.txt" || fail "no Version from node 1"
grep -Eq ' can0 046 \[2\] 00 00  node 1 ParamRead ' "$work/decoded.txt" || fail "no ParamRead of beta"
grep -Eq ' node 1 ParamReply .*beta' "$work/decoded.txt" || fail "no ParamReply for beta"
grep -Eq ' node 1 Heartbeat ' "$work/decoded.txt" || fail "no Heartbeat"
echo "PASS: $lines frames logged and decoded"
