#!/usr/bin/env bash
# Regenerates the seed corpora of tests/fuzz/corpus/ (docs/fuzzing.md): the binary seeds from
# make_corpus.cpp (the project's own encoders), the text seeds copied from the repository's own
# TOML files. Needs the preset sanitize configured (cmake --preset sanitize).
set -euo pipefail
cd "$(dirname "$0")/../.."
cmake --build build/sanitize --target fuzz_make_corpus >/dev/null
out=tests/fuzz/corpus
rm -rf "$out"
mkdir -p "$out"/{can_node,can_codec,socketcand,param_store,config_file,scenario_file,gains_file}
build/sanitize/tests/fuzz/fuzz_make_corpus "$out"
cp scenarios/*.toml tests/sim/testdata/*.toml "$out/scenario_file/"
cp host_tools/passivity/testdata/*.toml "$out/gains_file/"
cp tests/host/can_tool/testdata/*.toml "$out/config_file/" 2>/dev/null || true
echo "make_corpus: $(find "$out" -type f | wc -l) files, $(du -sk "$out" | cut -f1) KiB in $out"
