#!/usr/bin/env python3
"""The build targets the sanitize tree needs for the test presets it runs in CI.

scripts/test.sh runs only the unit and protocol tests (`ctest --preset sanitize`) and the fuzz
smokes (`ctest --preset fuzz`) in build/sanitize; the loop, virtual-board and benchmark targets
are built and run in build/host. Building every target a second time under ASan + UBSan cost
about a third of the sanitize stage, so this prints what those presets' tests run: each file of
the build tree that a test's command line names (the executable itself, or a `-DCMD=...` /
argument of a wrapper script) and that ninja knows how to build, plus the host tools the docs'
examples call through the build directory (tests/docs/check_doc_examples.py), plus the fuzz
harnesses. A test that needs an executable it does not name on its command line fails in CI
("not found"), which is the signal to name it.

usage: sanitize_targets.py BUILD_DIR PRESET...   (prints one ninja target per line)
"""
import json
import os
import re
import subprocess
import sys

# Called by path inside the build tree from scripts, not from a test's command line.
HOST_TOOLS = [
    "host_tools/can/tool/comanip-can",
    "sim_host/comanip-sim",
    "host_tools/passivity/comanip-passivity",
    "host_tools/can/comanip-can-dbc",
]


def ninja_outputs(build_dir):
    out = subprocess.run(["ninja", "-C", build_dir, "-t", "targets", "all"], check=True,
                         capture_output=True, text=True).stdout
    return {line.split(":", 1)[0] for line in out.splitlines() if ":" in line}


def test_names(preset):
    # ctest resolves the presets from the source tree (the build tree is the preset's binaryDir).
    # Before the build it lists the tests but not the commands of those whose executable does
    # not exist yet, so the commands come from the build tree's CTestTestfile.cmake files.
    src = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    out = subprocess.run(["ctest", "--preset", preset, "--show-only=json-v1"], cwd=src, check=True,
                         capture_output=True, text=True).stdout
    return {t["name"] for t in json.loads(out)["tests"]}


def add_test_commands(build_dir):
    """{test name: the text of its add_test(...) call} over every CTestTestfile.cmake of the tree
    (a call may span lines: an argument can hold a newline)."""
    commands = {}
    statement = re.compile(r"^(add_test|set_tests_properties|subdirs)\(", re.MULTILINE)
    name = re.compile(r"add_test\(\[=\[(.+?)\]=\]")
    for root, _, files in os.walk(build_dir):
        if "CTestTestfile.cmake" in files:
            with open(os.path.join(root, "CTestTestfile.cmake")) as f:
                text = f.read()
            starts = [m.start() for m in statement.finditer(text)] + [len(text)]
            for begin, end in zip(starts, starts[1:]):
                m = name.match(text, begin)
                if m:
                    commands[m.group(1)] = text[m.end():end]
    return commands


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    build_dir = os.path.abspath(sys.argv[1])
    outputs = ninja_outputs(build_dir)
    in_tree = re.compile(re.escape(build_dir) + r"/([^\s;=\"']+)")
    wanted = set(HOST_TOOLS)
    commands = add_test_commands(build_dir)
    for preset in sys.argv[2:]:
        for name in test_names(preset):
            if name not in commands:
                sys.exit(f"sanitize_targets.py: no add_test line for the test {name} in {build_dir}")
            wanted.update(m.group(1) for m in in_tree.finditer(commands[name]))
    targets = sorted(t for t in wanted if t in outputs)
    missing = [t for t in HOST_TOOLS if t not in outputs]
    if missing:
        sys.exit(f"sanitize_targets.py: {build_dir} has no target for {', '.join(missing)}")
    print("\n".join(targets + ["comanip_fuzz"]))


if __name__ == "__main__":
    main()
