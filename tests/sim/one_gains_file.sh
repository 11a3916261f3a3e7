#!/usr/bin/env bash
# One gains file for the three tools (docs/scenarios.md, "One file for the three tools"): the file
# GAINS ([gains] + [controller]) is taken by `comanip-sim check`, `comanip-passivity --gains` and
# `comanip-can load-config --check`, alone and inside a file that is also a scenario and the board's
# whole configuration (`comanip-can config-template`'s output with GAINS and scenario tables
# appended). Each reads what it needs: the simulator and comanip-passivity report the file's beta
# 0.5 and K_p 0.6 (not the reference set's 1 and 0.5), load-config its 22 gain values (beta, 5 gains
# x 4 joints, organ_force_limit) and, in the whole file, its configuration. A misspelt key inside
# [gains] and a misspelt table are refused by all three (exit 2), at the file's line.
#   usage: one_gains_file.sh COMANIP_SIM COMANIP_PASSIVITY COMANIP_CAN GAINS WORKDIR
set -uo pipefail
sim=$1 passivity=$2 can=$3 gains=$4 work=$5
mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
run() {  # run WANT_RC command...: the output in $out
  local want=$1; shift
  out=$("$@" 2>&1); local rc=$?
  echo "\$ ${*##*/}  -> exit $rc"; echo "$out" | sed 's/^/    /' | head -6
  [[ $rc == "$want" ]] || fail "expected exit $want, got $rc"
}
all=$work/all.toml
{ "$can" config-template; echo; cat "$gains"; printf '\n[scenario]\nname = "one_file"\nduration_s = 2\n\n[surgeon]\nstiffness_N_per_m = 2000.0\n'; } >"$all"

for f in "$gains" "$all"; do
  run 0 "$sim" check "$f"
  grep -q "PASSIVE (Y_u margin [0-9.]* at beta 0.5" <<<"$out" || fail "comanip-sim did not take beta 0.5 from $f"
  run 0 "$passivity" --gains "$f"
  grep -q "^gain set: beta = 0.5, kp = \[0.6 0.6 0.6 0.6\]" <<<"$out" || fail "comanip-passivity did not read $f's gains"
  run 0 "$can" load-config --check "$f"
  grep -Eq "22 values in range" <<<"$out" || fail "load-config did not read $f's 22 gain values"
done
grep -q "^$all: 175 fields, valid alone" <<<"$out" || fail "load-config did not read the whole file's configuration"

sed 's/^kp = /kp_joint = /' "$gains" >"$work/misspelt_key.toml"
printf '[gainz]\nbeta = 0.5\n' >"$work/misspelt_table.toml"
for f in misspelt_key misspelt_table; do
  line=$([[ $f == misspelt_key ]] && grep -n '^kp_joint' "$work/$f.toml" | cut -d: -f1 || echo "[12]")
  run 2 "$sim" check "$work/$f.toml";               grep -Eq "$f.toml:$line: " <<<"$out" || fail "comanip-sim: no line"
  run 2 "$passivity" --gains "$work/$f.toml";       grep -Eq "$f.toml:$line: " <<<"$out" || fail "comanip-passivity: no line"
  run 2 "$can" load-config --check "$work/$f.toml"; grep -Eq "$f.toml:$line: " <<<"$out" || fail "comanip-can: no line"
done
echo "PASS: one gains file, three tools"
