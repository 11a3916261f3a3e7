#!/usr/bin/env bash
# README.md's block "Tuning β live on the simulated board", run line by line as a user types it:
# every command must exit 0. Only what a test on a shared machine needs is changed: the simulated
# board listens on a free port (`--port 0`) instead of 29536, and the test waits for it to listen
# and reach idle (a state, not a time) before the block's first `status`. Then it checks what the
# block promises, each against the figure the README or docs/can-tool.md gives:
#   - `monitor` turned telemetry on by itself (the board starts with telemetry_rate 0) and said so;
#   - the board stayed armed through the whole block (the monitor's heartbeat): `disarm` finds it
#     armed and leaves it idle, no host_silent anywhere;
#   - `set beta 0.5` and `set kp[1]=0.6 kp[3]=0.6` took, and the ramp ended at 0.8;
#   - the record holds 10 s at 100 Hz (1000 samples, fewer if the simulator falls behind the wall
#     clock, none lost), the plot its two figures;
#   - `kill $mon` ended the monitor normally (exit 0) and it put telemetry_rate back to 0.
#   usage: readme_live_tuning.sh README SOURCE_DIR HOST_BINARY_DIR WORKDIR     (exit 77: no gnuplot)
set -euo pipefail
readme=$1 src=$2 bin=$3 work=$4
fail() { echo "FAIL: $*"; exit 1; }
command -v gnuplot >/dev/null || { echo "SKIP: no gnuplot (Debian's gnuplot-nox): the block ends with a plot"; exit 77; }
rm -rf "$work"
mkdir -p "$work/build"
cd "$work"
ln -s "$bin" build/host  # the block's build/host/... paths, from a clone's top directory
ln -s "$src/scenarios" scenarios

block=$(awk '/^## Tuning β live/ { f = 1 } f && /^```sh$/ { g = 1; next } g && /^```$/ { exit } g' "$readme")
[[ -n $block ]] || fail "no sh block under '## Tuning β live' in $readme"
serve=$(sed -n 1p <<<"$block")
grep -q 'comanip-sim serve .*&' <<<"$serve" || fail "the block's first line does not start comanip-sim serve: $serve"
grep -q '127\.0\.0\.1:29536' <<<"$block" || fail "the block does not name 127.0.0.1:29536"

# The script: the block's lines without their comments, each checked for exit 0 (also the first
# command of an `a && b`, which `set -e` would let pass).
{
  echo 'trap '\''kill $sim_pid 2>/dev/null; wait $sim_pid 2>/dev/null'\'' EXIT'
  echo "${serve%%&*} --port 0 --port-file port --duration 600 > serve.log 2>&1 &"
  echo 'sim_pid=$!'
  echo 'for _ in $(seq 100); do [[ -s port ]] && break; sleep 0.1; done'
  echo '[[ -s port ]] || { echo "FAIL: comanip-sim serve did not start"; cat serve.log; exit 1; }'
  echo 'port=$(cat port)'
  n=0
  while IFS= read -r line; do
    n=$((n + 1))
    [[ $n == 1 ]] && continue
    cmd=$(sed -E 's/[[:space:]]+#.*$//; s/^#.*$//' <<<"$line" | sed 's/127\.0\.0\.1:29536/127.0.0.1:$port/g')
    [[ -z ${cmd// /} ]] && continue
    printf 'echo %q\n' "\$ $line"
    if [[ $cmd =~ \&[[:space:]]*[a-z_]+=\$\!$ || $cmd =~ \&$ ]]; then
      echo "$cmd"  # started in the background, as typed
    else
      printf '{ %s; } || { rc=$?; echo %q; exit 1; }\n' "$cmd" "FAIL: README line $n exited \$rc: $line"
    fi
    # Before the block's first status: the board must be listening and idle (homed, tared).
    if [[ $cmd == can=* ]]; then
      echo 'for _ in $(seq 120); do $can status 2>/dev/null | grep -q "state     idle" && break; sleep 0.25; done'
    fi
  done <<<"$block"
  # After `kill $mon`: the monitor ends normally and puts telemetry_rate back.
  echo 'set +e; wait $mon; mon_rc=$?; set -e'
  echo 'echo "monitor exited $mon_rc"'
  echo '[[ $mon_rc == 0 ]] || { echo "FAIL: the monitor did not end normally on kill (exit $mon_rc)"; exit 1; }'
  echo '$can get telemetry_rate beta kp[1] kp[3]'
} >block.sh
echo "== the README block as run (block.sh) =="
cat block.sh
echo "== run =="
set +e
bash block.sh 2>&1 | tee block.log
rc=${PIPESTATUS[0]}
set -e
[[ $rc == 0 ]] || fail "the README block failed (exit $rc); serve.log: $(tail -3 serve.log)"

echo "== checks =="
grep -q "telemetry was off; telemetry_rate = 50 Hz while this monitor runs" monitor.log block.log ||
  fail "monitor did not say it turned telemetry on"
grep -q "telemetry: 50 Hz (was off" monitor.log || fail "monitor's view does not show 50 Hz"
grep -q "board: armed" monitor.log || fail "monitor never saw the board armed"
! grep -q "host_silent" monitor.log block.log || fail "host_silent during the block"
grep -q "disarm done, state idle" block.log || fail "disarm did not find the board armed (state after it not idle)"
grep -qx "beta = 0.8" block.log || fail "beta in force is not 0.8 after the ramp"
grep -qx "kp\[1\] = 0.6" block.log || fail "kp[1] is not 0.6"
grep -qx "telemetry_rate = 0 Hz" block.log || fail "the monitor did not put telemetry_rate back to 0"
rows=$(($(wc -l <run.csv) - 1))
echo "run.csv: $rows samples"
# `record` exited 0, so no sample was lost: the count is the board's time in the 10 s of the
# wall clock, 1000 (+-1 where the ends fall) when the simulator keeps up with real time, a few
# per cent fewer on a loaded machine (it paces itself to the wall clock and never runs ahead).
((rows >= 950 && rows <= 1001)) || fail "run.csv holds $rows samples, not 10 s at 100 Hz"
[[ -s run_torques.png && -s run_error.png ]] || fail "plot did not write run_torques.png and run_error.png"
echo "PASS"
