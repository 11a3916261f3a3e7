#!/usr/bin/env python3
"""`comanip-can scope` in a real browser (Debian's chromium, headless) against a simulated board.

Run by with_sim_board.sh (the board is up, PORT_FILE holds its socketcand port). What is checked:
  - the tool serves its page on 127.0.0.1 and refuses a control without the page's header and a
    request for another Host (the guards against a foreign web page arming the robot);
  - the page loads in chromium, dygraphs with it, and shows the board's state (idle);
  - the plots move: the page's counter of plotted rows (the DOM's #points) and the end of the
    joint panel's time axis both grow;
  - β set from the page (typed in its field, its button clicked) reaches the board: `comanip-can
    get beta` in another process reads the value typed; β ramped from the page shows in the
    board's telemetry (the page's live β) at the ramp's target;
  - arm from the page: the board is armed and stays armed for 1.5 s of its own uptime (three host
    timeouts: the scope's heartbeat keeps it alive); a second arm is refused and the page shows the
    board's reason; disarm from the page: idle;
  - SIGTERM ends the scope with exit 0 and telemetry_rate back at its value before the scope;
  - the tool's ring is bounded (--history 256): asked for everything, it gives the latest 256
    samples, consecutive at the telemetry rate, and counts those that left it;
  - docs/can-tool.md's "Live scope" example gives the rate the tool turns telemetry on at.
Every wait is for a state, bounded by a timeout (a loaded CI machine); none is a fixed sleep.
Exit 77 (skipped) only if chromium is not installed. The browser is driven through the DevTools
protocol over a WebSocket written here with the standard library (no selenium on the machine).

usage: scope_browser.py COMANIP_CAN WORKDIR CAN_TOOL_MD PORT_FILE
"""
import base64
import json
import os
import re
import shutil
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.parse
import urllib.request

TIMEOUT_S = 40.0  # any one wait; a 2-core CI machine building in parallel is slow
HISTORY = 256     # --history: the ring the tool keeps (2.56 s at 100 Hz), filled early in the test


def fail(msg):
    print(f"FAIL: {msg}", flush=True)
    sys.exit(1)


def wait_until(what, predicate, timeout_s=TIMEOUT_S, period_s=0.1):
    deadline = time.monotonic() + timeout_s
    last = None
    while time.monotonic() < deadline:
        last = predicate()
        if last:
            return last
        time.sleep(period_s)
    fail(f"timed out after {timeout_s} s waiting for {what} (last: {last!r})")


class WebSocket:
    """The client side of RFC 6455, text frames only: enough for the DevTools protocol."""

    def __init__(self, url):
        u = urllib.parse.urlparse(url)
        self.sock = socket.create_connection((u.hostname, u.port), timeout=TIMEOUT_S)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f"GET {u.path} HTTP/1.1\r\nHost: {u.hostname}:{u.port}\r\nUpgrade: websocket\r\n"
                           f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n")
                          .encode())
        self.buf = bytearray()
        while b"\r\n\r\n" not in self.buf:
            chunk = self.sock.recv(4096)
            if not chunk:
                fail("DevTools closed the WebSocket handshake")
            self.buf += chunk
        head, _, rest = bytes(self.buf).partition(b"\r\n\r\n")
        if b" 101 " not in head.split(b"\r\n")[0]:
            fail(f"DevTools refused the WebSocket: {head[:200]!r}")
        self.buf = bytearray(rest)

    def _read(self, n):
        while len(self.buf) < n:
            chunk = self.sock.recv(65536)
            if not chunk:
                fail("DevTools closed the WebSocket")
            self.buf += chunk
        out = bytes(self.buf[:n])
        del self.buf[:n]
        return out

    def _send_frame(self, opcode, payload):
        mask = os.urandom(4)
        n = len(payload)
        head = bytes([0x80 | opcode])
        if n < 126:
            head += bytes([0x80 | n])
        elif n < 65536:
            head += bytes([0x80 | 126]) + struct.pack(">H", n)
        else:
            head += bytes([0x80 | 127]) + struct.pack(">Q", n)
        self.sock.sendall(head + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))

    def send(self, text):
        self._send_frame(0x1, text.encode())

    def recv(self):
        message = bytearray()
        while True:
            b0, b1 = self._read(2)
            opcode, n = b0 & 0x0F, b1 & 0x7F
            if n == 126:
                n = struct.unpack(">H", self._read(2))[0]
            elif n == 127:
                n = struct.unpack(">Q", self._read(8))[0]
            mask = self._read(4) if b1 & 0x80 else None
            payload = self._read(n)
            if mask:
                payload = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
            if opcode == 0x8:
                fail("DevTools closed the WebSocket")
            if opcode == 0x9:
                self._send_frame(0xA, payload)
                continue
            message += payload
            if b0 & 0x80:
                return message.decode()


class Page:
    def __init__(self, ws_url):
        self.ws = WebSocket(ws_url)
        self.next_id = 0

    def call(self, method, params=None):
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params or {}}))
        while True:
            reply = json.loads(self.ws.recv())
            if reply.get("id") == self.next_id:
                return reply

    def eval(self, expression):
        """The value of a JavaScript expression in the page (a promise is awaited)."""
        reply = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True, "awaitPromise": True})
        result = reply.get("result", {})
        if "exceptionDetails" in result:
            fail(f"the page threw on {expression!r}: {result['exceptionDetails']}")
        return result.get("result", {}).get("value")


def main():
    tool, work, doc, port_file = sys.argv[1:5]
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        print("SKIP: chromium is not installed (apt-get install chromium): the scope's browser test needs it")
        sys.exit(77)
    os.makedirs(work, exist_ok=True)
    address = "127.0.0.1:" + open(port_file).read().strip()
    base = [tool, "--socketcand", address, "--bus", "can0", "--timeout", "300ms"]

    def can(*args):
        r = subprocess.run(base + list(args), capture_output=True, text=True, timeout=TIMEOUT_S)
        return r.returncode, r.stdout + r.stderr

    wait_until("the simulated board to be idle", lambda: "state     idle" in can("status")[1])
    rc, out = can("get", "telemetry_rate")
    m = re.search(r"telemetry_rate = ([0-9.]+)", out)
    if rc != 0 or not m:
        fail(f"get telemetry_rate: exit {rc}: {out}")
    rate_before = float(m.group(1))
    print(f"board idle, telemetry_rate = {rate_before} before the scope")

    # The scope on any free port; its first line says which.
    scope_err = open(os.path.join(work, "scope.stderr"), "w")
    scope = subprocess.Popen(base + ["scope", "--port", "0", "--history", str(HISTORY)], stdout=subprocess.PIPE, stderr=scope_err, text=True)
    scope_out = []
    first_line = threading.Event()

    def read_scope():
        for line in scope.stdout:
            scope_out.append(line)
            first_line.set()

    threading.Thread(target=read_scope, daemon=True).start()
    browser = None
    try:
        if not first_line.wait(TIMEOUT_S):
            fail(f"the scope printed no URL (exit {scope.poll()}): {open(scope_err.name).read()}")
        m = re.search(r"http://127\.0\.0\.1:(\d+)/", scope_out[0])
        if not m:
            fail(f"no URL in the scope's first line: {scope_out[0]!r}")
        port = int(m.group(1))
        url = f"http://127.0.0.1:{port}/"
        print(f"scope serving {url}")
        doc_rate = re.findall(r"telemetry_rate = (\d+) Hz while this scope runs", open(doc).read())
        tool_rate = re.findall(r"telemetry_rate = (\d+) Hz while this scope runs", open(scope_err.name).read())
        if not doc_rate or len(tool_rate) != 1 or set(doc_rate) != set(tool_rate):
            fail(f"docs/can-tool.md says telemetry_rate {doc_rate} while a scope runs, the tool {tool_rate}")

        # The server alone: the page, dygraphs, and the two guards.
        html = urllib.request.urlopen(url, timeout=TIMEOUT_S).read().decode()
        if "comanip scope" not in html:
            fail("GET / is not the scope's page")
        js = urllib.request.urlopen(url + "dygraphs/dygraph.min.js", timeout=TIMEOUT_S).read()
        if b"Dygraph" not in js:
            fail("/dygraphs/dygraph.min.js is not dygraphs")

        def status_of(req):
            try:
                return urllib.request.urlopen(req, timeout=TIMEOUT_S).status
            except urllib.error.HTTPError as e:
                return e.code

        if status_of(urllib.request.Request(url + "api/arm", data=b"", method="POST")) != 403:
            fail("a POST without the page's header was not refused")
        if status_of(urllib.request.Request(url, headers={"Host": f"evil.example:{port}"})) != 403:
            fail("a request for another Host was not refused")
        print("server: page and dygraphs served; header-less control and foreign Host refused (403)")

        # The tool's memory is bounded: once more than HISTORY samples came, a page asking for
        # everything gets the latest HISTORY, consecutive, and the count of those it missed.
        def poll(after):
            return json.loads(urllib.request.urlopen(f"{url}api/poll?after={after}", timeout=TIMEOUT_S).read())

        wait_until(f"{HISTORY + 100} samples", lambda: poll(0)["state"]["samples"] >= HISTORY + 100)
        d = poll(0)
        rows, times = d["rows"], [r[0] for r in d["rows"]]
        gaps = sorted(b - a for a, b in zip(times, times[1:]))
        if len(rows) != HISTORY or d["skipped"] != d["next"] - HISTORY:
            fail(f"poll after 0: {len(rows)} rows, next {d['next']}, skipped {d['skipped']} (ring of {HISTORY})")
        if gaps[0] <= 0 or any(r[3] != 0 for r in rows[1:]) or not 0.008 <= gaps[len(gaps) // 2] <= 0.012:
            fail(f"the ring's rows are not consecutive samples at 100 Hz: median gap {gaps[len(gaps) // 2]} s")
        tail = poll(d["next"] - 10)
        if tail["skipped"] != 0 or tail["rows"][:10] != rows[-10:]:
            fail("a poll after row next-10 does not continue the ring's rows")
        print(f"ring: {len(rows)} rows of {d['next']} kept (skipped {d['skipped']}), median spacing "
              f"{gaps[len(gaps) // 2] * 1000:.1f} ms; a poll after next-10 continues them")

        profile = os.path.join(work, "chromium-profile")
        shutil.rmtree(profile, ignore_errors=True)
        browser_log = open(os.path.join(work, "chromium.log"), "w")
        browser = subprocess.Popen([chromium, "--headless=new", "--no-sandbox", "--disable-gpu",
                                    "--no-first-run", "--no-default-browser-check", "--disable-dev-shm-usage",
                                    "--remote-debugging-port=0",
                                    "--window-size=1400,1100",
                                    f"--user-data-dir={profile}", url],
                                   stdout=browser_log, stderr=subprocess.STDOUT)
        active = os.path.join(profile, "DevToolsActivePort")
        wait_until("chromium's DevToolsActivePort",
                   lambda: os.path.exists(active) and len(open(active).read().split()) >= 2)
        devtools_port = int(open(active).read().split()[0])

        def page_target():
            try:
                targets = json.loads(urllib.request.urlopen(f"http://127.0.0.1:{devtools_port}/json/list",
                                                            timeout=TIMEOUT_S).read())
            except (urllib.error.URLError, ConnectionError):
                return None
            return next((t for t in targets if t.get("type") == "page" and t.get("url", "").startswith(url)), None)

        target = wait_until("the scope's page in chromium", page_target)
        page = Page(target["webSocketDebuggerUrl"])

        wait_until("the page to load and poll the tool",
                   lambda: page.eval("document.readyState === 'complete' && !!window.scope && scope.polls > 0"))
        if not page.eval("typeof Dygraph === 'function' && scope.graphs.length === 5"):
            fail(f"dygraphs did not load or the 5 panels are missing: {page.eval('document.body.innerText')}")
        wait_until("the page to show the board idle", lambda: page.eval("document.getElementById('state').textContent") == "idle")
        print("page loaded in chromium: dygraphs, 5 panels, state idle")

        # The plots move: rows plotted (the DOM) and the time axis's end, twice over a while.
        def dom_points():
            return int(page.eval("document.getElementById('points').textContent"))

        wait_until("the first telemetry rows", lambda: dom_points() > 0)
        p1, x1 = dom_points(), page.eval("scope.graphs[1].xAxisRange()[1]")
        wait_until("50 more rows plotted", lambda: dom_points() >= p1 + 50)
        wait_until("the time axis to advance 0.5 s", lambda: page.eval("scope.graphs[1].xAxisRange()[1]") >= x1 + 0.5)
        p2, x2 = dom_points(), page.eval("scope.graphs[1].xAxisRange()[1]")
        rows_in_panel = page.eval("scope.graphs[1].numRows()")
        print(f"plots move: {p1} -> {p2} rows plotted, time axis end {x1:.2f} -> {x2:.2f} s, "
              f"{rows_in_panel} rows in joint 1's panel")

        def press(button, fields=None):
            """Types `fields` into the page's inputs, clicks `button`, waits for the tool's reply."""
            n = page.eval("scope.commands")
            for field, value in (fields or {}).items():
                page.eval(f"document.getElementById({json.dumps(field)}).value = {json.dumps(value)}")
            page.eval(f"document.getElementById({json.dumps(button)}).click()")
            wait_until(f"the reply to {button}", lambda: page.eval("scope.commands") > n)
            return page.eval("scope.lastResult"), page.eval("document.getElementById('result').textContent")

        # β set from the page reaches the board: read back by another comanip-can.
        result, shown = press("beta-set", {"beta-value": "0.3"})
        if not result["ok"]:
            fail(f"set beta 0.3 from the page: {result}")
        rc, out = can("get", "beta")
        if rc != 0 or not re.search(r"^beta = 0\.3\b", out, re.M):
            fail(f"after set beta 0.3 from the page, get beta says (exit {rc}): {out}")
        print(f"beta set from the page: the page shows {shown!r}; comanip-can get beta: {out.strip()}")

        # β ramped from the page: the board's telemetry (the page's live β) reaches the target.
        result, shown = press("ramp", {"ramp-value": "0.7", "ramp-over": "500ms"})
        if not result["ok"]:
            fail(f"ramp beta 0.7 --over 500ms from the page: {result}")
        # Within the telemetry's resolution of beta (2e-5 a count, docs/can-protocol.md).
        wait_until("the telemetry's beta at 0.7", lambda: abs(page.eval("scope.beta") - 0.7) <= 2e-5)
        live = page.eval("document.getElementById('beta').textContent")
        print(f"beta ramped from the page: {shown!r}; telemetry beta {live}")

        # Arm from the page; the scope's heartbeat keeps it armed over 3 host timeouts of board time.
        result, shown = press("arm")
        if not result["ok"]:
            fail(f"arm from the page: {result}")
        wait_until("the page to show armed", lambda: page.eval("document.getElementById('state').textContent") == "armed")
        up0 = page.eval("scope.state.uptime_s")
        wait_until("1.5 s of board uptime", lambda: page.eval("scope.state.uptime_s") >= up0 + 1.5)
        if page.eval("scope.state.state") != "armed":
            fail(f"the board left armed while the scope ran: {page.eval('scope.state')}")
        rc, out = can("status")
        if "state     armed" not in out:
            fail(f"comanip-can status after arming from the page: {out}")
        print(f"armed from the page ({shown!r}); still armed {page.eval('scope.state.uptime_s') - up0:.1f} s later")

        # A command the board refuses: its reason in the page, as the CLI prints it.
        result, shown = press("arm")
        if result["ok"] or result["exit"] != 6 or "refused" not in shown:
            fail(f"a second arm was not shown refused (exit 6): {result}, page: {shown!r}")
        print(f"second arm refused, the page shows: {shown!r}")

        # The page as a user sees it, for whoever reads the test's output (not checked).
        shot = page.call("Page.captureScreenshot", {"format": "png"}).get("result", {}).get("data")
        if shot:
            with open(os.path.join(work, "scope.png"), "wb") as f:
                f.write(base64.b64decode(shot))
        result, shown = press("disarm")
        if not result["ok"]:
            fail(f"disarm from the page: {result}")
        wait_until("the page to show idle", lambda: page.eval("document.getElementById('state').textContent") == "idle")
        print(f"disarmed from the page: {shown!r}")
    finally:
        if browser is not None:
            browser.terminate()
            try:
                browser.wait(TIMEOUT_S)
            except subprocess.TimeoutExpired:
                browser.kill()

    # SIGTERM: a clean end, the rate put back.
    scope.send_signal(signal.SIGTERM)
    try:
        rc = scope.wait(TIMEOUT_S)
    except subprocess.TimeoutExpired:
        scope.kill()
        fail("the scope did not end within the timeout after SIGTERM")
    print("".join(scope_out).rstrip())
    if rc != 0:
        fail(f"the scope exited {rc} on SIGTERM: {open(scope_err.name).read()}")
    rc, out = can("get", "telemetry_rate")
    m = re.search(r"telemetry_rate = ([0-9.]+)", out)
    if rc != 0 or not m or float(m.group(1)) != rate_before:
        fail(f"telemetry_rate after the scope: {out} (was {rate_before})")
    print(f"SIGTERM: scope exit 0, telemetry_rate back to {rate_before}")
    print("PASS")


if __name__ == "__main__":
    main()
