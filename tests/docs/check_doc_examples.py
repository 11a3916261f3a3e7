#!/usr/bin/env python3
"""Runs the examples of the docs and compares what each program prints with what the doc shows.

An example is a fenced block with lines `$ COMMAND`; the lines after a command, up to the next
`$` line, are the output the doc promises. Each block runs on its own: in a fresh directory with
the build's programs first on PATH, and, unless the block says otherwise, against a fresh
simulated board (`comanip-sim serve scenarios/bench_serve.toml`, README.md's bench) reached as
`comanip-can` with no option: a wrapper adds `--socketcand 127.0.0.1:PORT`, and the program's
`socketcand 127.0.0.1:PORT bus can0` is read as the `socketcan can0` the docs show (the tool's
default bus). The test waits for the board to reach idle (a state, not a time) before the block.

Matching, token by token (whitespace is not significant, so a doc may wrap a long line):
  - `…` matches anything (within the output of that command);
  - a number the block lists in `example-any` matches any number (an uptime, a receive time, a
    live value: what varies run to run);
  - every other token is equal, numbers included (a count of parameters, bytes, samples; a
    value read back; a version).
The doc's output must be found in the command's output (stdout and stderr together) as one run
of tokens; the output may hold more before or after (a doc shows what matters). The exit status
follows the doc too: a command whose shown output has a line starting `comanip-…:` (the tools'
prefix for their notes and errors) that says `refused`, `error` or `cannot` must fail, every
other command must exit 0, and so must the `example-before` commands.

HTML comments just before the fence (on the lines above it) steer a block, and stay invisible in
the rendered doc:
  <!-- example: not checked: WHY -->  not run; WHY is printed (the block must say why)
  <!-- example-board: none -->        no simulated board (a command that needs none)
  <!-- example-before: COMMAND -->    run first, output not compared (may repeat; bash syntax)
  <!-- example-any: 400 4.300 -->     numbers that may differ run to run
  <!-- example-cwd: DIR -->           run in DIR (relative to the source tree) instead of a fresh one

Every block with a `$` line is either checked or says why not: a new example is checked from the
moment it is written.
   usage: check_doc_examples.py SOURCE_DIR HOST_BINARY_DIR WORK_DIR DOC.md...
"""
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import time

PROGRAMS = {  # name on PATH -> path in the host build
    "comanip-can": "host_tools/can/tool/comanip-can",
    "comanip-sim": "sim_host/comanip-sim",
    "comanip-passivity": "host_tools/passivity/comanip-passivity",
    "comanip-can-dbc": "host_tools/can/comanip-can-dbc",
}
NUMBER = r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?"
COMMAND_TIMEOUT_S = 90


class Block:
    def __init__(self, doc, line):
        self.doc, self.line = doc, line
        self.steps = []  # (command, [expected output lines])
        self.directives = {"before": [], "any": set()}

    def where(self):
        return f"{self.doc}:{self.line}"


def parse(doc_path, rel):
    """The example blocks of one doc, with their directives."""
    lines = open(doc_path, encoding="utf-8").read().split("\n")
    blocks, i = [], 0
    while i < len(lines):
        fence = re.match(r"^(\s*)```", lines[i])
        if not fence:
            i += 1
            continue
        indent = fence.group(1)
        start, body, i = i, [], i + 1
        while i < len(lines) and not re.match(r"^\s*```\s*$", lines[i]):
            body.append(lines[i][len(indent):] if lines[i].startswith(indent) else lines[i])
            i += 1
        i += 1
        if not any(b.startswith("$ ") for b in body):
            continue
        block = Block(rel, start + 1)
        j = start - 1
        while j >= 0 and (lines[j].strip() == "" or lines[j].strip().startswith("<!-- example")):
            m = re.match(r"^\s*<!-- example(-[a-z]+)?: (.*) -->\s*$", lines[j])
            if m:
                key, value = (m.group(1) or "-")[1:], m.group(2).strip()
                if key == "":
                    block.directives["check"] = value
                elif key == "before":
                    block.directives["before"].insert(0, value)
                elif key == "any":
                    block.directives["any"].update(value.replace(",", " ").split())
                elif key in ("board", "cwd"):
                    block.directives[key] = value
                else:
                    raise SystemExit(f"{rel}:{j + 1}: unknown directive 'example-{key}'")
            elif lines[j].strip():
                raise SystemExit(f"{rel}:{j + 1}: malformed example directive: {lines[j].strip()}")
            j -= 1
        for b in body:
            if b.startswith("$ "):
                command = re.sub(r"\s+#\s.*$", "", b[2:]).strip()
                block.steps.append((command, []))
            elif block.steps:
                block.steps[-1][1].append(b)
            elif b.strip():
                raise SystemExit(f"{block.where()}: output before the block's first `$` line: {b}")
        blocks.append(block)
    return blocks


def pattern(expected, any_numbers):
    """The regex a command's output must contain for the doc's expected lines."""
    parts = []
    for token in " ".join(expected).split():
        if token == "…":
            parts.append(r".*?")
            continue
        out, pos = "", 0
        for m in re.finditer(r"…|\d+(?:\.\d+)*", token):
            out += re.escape(token[pos:m.start()])
            text = m.group(0)
            if text == "…":
                out += r".*?"
            elif text in any_numbers:
                out += NUMBER
            else:
                # a number is itself, not the head or tail of a longer one (26 is not 260 or 26.5)
                out += r"(?<![\d.])" + re.escape(text) + r"(?![\d]|\.\d)"
            pos = m.end()
        parts.append(out + re.escape(token[pos:]))
    return r"\s+".join(parts)


class Board:
    """A simulated board for one block: comanip-sim serve, idle before the block runs."""

    def __init__(self, src, binary_dir, work, comanip_can):
        try:
            self._start(src, binary_dir, work, comanip_can)
        except BaseException:
            self.stop()  # never leave a board running behind a failed start
            raise

    def _start(self, src, binary_dir, work, comanip_can):
        self.port_file = os.path.join(work, "board.port")
        self.log = open(os.path.join(work, "board.log"), "w")
        self.proc = subprocess.Popen(
            [os.path.join(binary_dir, PROGRAMS["comanip-sim"]), "serve",
             os.path.join(src, "scenarios/bench_serve.toml"), "--port", "0", "--port-file",
             self.port_file, "--realtime", "--duration", "600"],
            stdout=self.log, stderr=subprocess.STDOUT, cwd=work)
        deadline = time.monotonic() + 30
        while not (os.path.exists(self.port_file) and os.path.getsize(self.port_file)):
            if time.monotonic() > deadline or self.proc.poll() is not None:
                raise RuntimeError("comanip-sim serve did not start (board.log)")
            time.sleep(0.05)
        self.port = open(self.port_file).read().strip()
        for _ in range(240):  # bring-up: homing and tare, to idle
            r = subprocess.run([comanip_can, "--socketcand", f"127.0.0.1:{self.port}", "status"],
                               capture_output=True, text=True, timeout=COMMAND_TIMEOUT_S)
            if re.search(r"state\s+idle", r.stdout):
                return
            time.sleep(0.25)
        raise RuntimeError("the simulated board did not reach idle")

    def stop(self):
        proc = getattr(self, "proc", None)
        if proc is not None and proc.poll() is None:
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
        if getattr(self, "log", None):
            self.log.close()


def run_block(block, src, binary_dir, work_root):
    """None if the block's outputs match, else what differs."""
    work = os.path.join(work_root, re.sub(r"[^A-Za-z0-9]+", "_", block.where()))
    shutil.rmtree(work, ignore_errors=True)
    bindir = os.path.join(work, "bin")
    os.makedirs(bindir)
    os.symlink(os.path.join(src, "scenarios"), os.path.join(work, "scenarios"))
    board = None
    try:
        if block.directives.get("board") != "none":
            board = Board(src, binary_dir, work, os.path.join(binary_dir, PROGRAMS["comanip-can"]))
        for name, rel in PROGRAMS.items():
            real = os.path.join(binary_dir, rel)
            extra = ""
            if name == "comanip-can" and board:
                extra = f" --socketcand 127.0.0.1:{board.port}"
            with open(os.path.join(bindir, name), "w") as f:
                f.write(f'#!/bin/sh\nexec {shlex.quote(real)}{extra} "$@"\n')
            os.chmod(os.path.join(bindir, name), 0o755)
        # $EDITOR is `true`: an example that edits a file goes on with the file as written.
        env = dict(os.environ, PATH=bindir + os.pathsep + os.environ.get("PATH", ""), EDITOR="true")
        cwd = os.path.join(src, block.directives["cwd"]) if "cwd" in block.directives else work

        def sh(command):
            # In a session of its own: a timeout kills the command's background children too.
            proc = subprocess.Popen(["bash", "-c", command], cwd=cwd, env=env, stdout=subprocess.PIPE,
                                    stderr=subprocess.PIPE, text=True, start_new_session=True)
            try:
                stdout, stderr = proc.communicate(timeout=COMMAND_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.communicate()
                raise
            r = subprocess.CompletedProcess(proc.args, proc.returncode, stdout, stderr)
            out = r.stdout + r.stderr
            if board:
                out = out.replace(f"socketcand 127.0.0.1:{board.port} bus can0", "socketcan can0")
            return r.returncode, out

        for command in block.directives["before"]:
            rc, out = sh(command)
            print(f"  (before) $ {command}   -> exit {rc}")
            if rc != 0:
                return f"example-before `{command}` exited {rc}:\n{out}"
        for command, expected in block.steps:
            rc, out = sh(command)
            print(f"  $ {command}   -> exit {rc}")
            for line in out.rstrip("\n").split("\n"):
                print(f"    | {line}")
            shown = [e for e in expected if e.strip()]
            refused = any(re.match(r"^\s*comanip-[a-z-]+: .*\b(refused|error|cannot)\b", e) for e in shown)
            if refused and rc == 0:
                return f"`{command}`: the doc shows an error or a refusal, but it exited 0:\n{out}"
            if not refused and rc != 0:
                return f"`{command}` exited {rc}, and the doc shows no error:\n{out}"
            if not shown:
                continue
            if not re.search(pattern(shown, block.directives["any"]), out, re.S):
                return (f"`{command}`: the doc shows\n" + "\n".join("    " + e for e in shown) +
                        "\n  the program printed\n" + "\n".join("    " + o for o in out.rstrip().split("\n")))
        return None
    finally:
        if board:
            board.stop()


def main():
    if len(sys.argv) < 5:
        raise SystemExit(__doc__.split("usage:")[1])
    src, binary_dir, work_root = sys.argv[1:4]
    failures, checked, skipped = [], 0, []
    for doc in sys.argv[4:]:
        rel = os.path.relpath(doc, src)
        for block in parse(doc, rel):
            check = block.directives.get("check", "")
            if check.startswith("not checked"):
                why = check.partition(":")[2].strip()
                if not why:
                    failures.append(f"{block.where()}: 'not checked' without a reason")
                skipped.append(f"{block.where()}: not checked: {why}")
                continue
            if check:
                failures.append(f"{block.where()}: unknown example directive '{check}'")
                continue
            print(f"== {block.where()}")
            try:
                why = run_block(block, src, binary_dir, work_root)
            except (RuntimeError, subprocess.TimeoutExpired) as e:
                why = f"could not run: {e}"
            checked += 1
            if why:
                failures.append(f"{block.where()}: {why}")
    for s in skipped:
        print(s)
    print(f"{checked} example blocks checked, {len(skipped)} not checked (reasons above), "
          f"{len(failures)} failing")
    for f in failures:
        print(f"FAIL {f}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
