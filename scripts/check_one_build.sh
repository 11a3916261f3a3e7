#!/usr/bin/env bash
# Checks that the README's two commands share one build: after `bash scripts/test.sh` (or CI's
# `.ci/run`), `bash scripts/run.sh` must compile and link nothing. Configures and builds both
# presets as run.sh does when a user types it (scripts/build.sh, COMANIP_WERROR unset) and fails
# if ninja compiled or linked anything. The build-id steps run at every build by design: they
# rewrite their header only when the git state changes (cmake/build_id.cmake), so they are no
# work on an unchanged tree. (`ninja -n` cannot tell: a dry run takes every always-run step as
# changing its output, so it would list the build id's dependents.)
#   usage: scripts/check_one_build.sh        (after a build of both presets, same git state)
set -euo pipefail
cd "$(dirname "$0")/.."
log=$(mktemp)
trap 'rm -f "$log"' EXIT
start_ms=$(($(date +%s%N) / 1000000))
env -u COMANIP_WERROR bash scripts/build.sh >"$log" 2>&1 || { cat "$log"; echo "check_one_build: FAIL: the build failed"; exit 1; }
elapsed_ms=$(($(date +%s%N) / 1000000 - start_ms))
work=$(grep -E '^\[[0-9]+/[0-9]+\] (Building|Linking) ' "$log" || true)
if [ -n "$work" ]; then
  echo "check_one_build: FAIL: scripts/build.sh as run.sh runs it compiled or linked $(wc -l <<<"$work") things, e.g.:"
  head -5 <<<"$work"
  echo "(only sim_board.cpp / firmware_info.cpp and their links: the git state changed since the previous"
  echo " build, which the build id records; anything more: a cache value differs, see build/*/CMakeCache.txt)"
  exit 1
fi
printf 'check_one_build: run.sh after this build compiles and links nothing (its build step took %d.%03d s)\n' \
  $((elapsed_ms / 1000)) $((elapsed_ms % 1000))
