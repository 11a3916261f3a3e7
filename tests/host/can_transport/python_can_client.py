"""python-can's socketcand client against the simulated bus's server (python_can_interop.cpp runs
this script with the server's host, port and bus). Exit 0: passed; 1: failed; 77: skipped (no
python3-can for this interpreter).

Checks: the handshake python-can 4.1 insists on (each reply in one recv, no newline), a frame
each way with and without data, and a burst of frames received complete and in order (python-can
4.1 loses a character after the last message of each 1 KiB read; the server's framing must make
that harmless)."""
import logging
import sys

try:
    import can
except ImportError as e:
    print(f"skipped: python3-can is not installed for {sys.executable} ({e}); apt-get install -y python3-can")
    sys.exit(77)

BURST = 400  # must match python_can_interop.cpp


class Count(logging.Handler):
    """Counts python-can's warnings (bad data, invalid frames) instead of printing each."""

    def __init__(self):
        super().__init__(logging.WARNING)
        self.messages = []

    def emit(self, record):
        self.messages.append(record.getMessage())


def fail(why):
    print(f"FAILED: {why}")
    sys.exit(1)


def main():
    host, port, channel = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    warnings = Count()
    log = logging.getLogger("can")
    log.addHandler(warnings)
    log.propagate = False
    print(f"python-can {can.__version__} on {host}:{port} bus {channel}")

    bus = can.Bus(interface="socketcand", host=host, port=port, channel=channel)
    try:
        bus.send(can.Message(arbitration_id=0x123, data=[1, 2, 0xAB], is_extended_id=False))
        bus.send(can.Message(arbitration_id=0x125, data=[], is_extended_id=False))

        got = []
        while len(got) < 2 + BURST:
            m = bus.recv(timeout=10.0)
            if m is None:
                fail(f"only {len(got)} of {2 + BURST} frames within 10 s; python-can warnings: {warnings.messages[:5]}")
            got.append(m)
        reply, empty, burst = got[0], got[1], got[2:]
        if reply.arbitration_id != 0x124 or list(reply.data) != [0xAB, 2, 1]:
            fail(f"reply: {reply}")
        if abs(reply.timestamp - 1.5) > 1e-6:
            fail(f"reply timestamp {reply.timestamp}, expected the server's 1.5")
        if empty.arbitration_id != 0x126 or len(empty.data) != 0:
            fail(f"empty frame: {empty}")
        seq = [m.data[0] | (m.data[1] << 8) for m in burst]
        if seq != list(range(BURST)) or any(m.arbitration_id != 0x200 for m in burst):
            lost = sorted(set(range(BURST)) - set(seq))
            fail(f"burst not complete and in order: {len(burst)} frames, missing {lost[:10]}")
        bad = [w for w in warnings.messages if "Invalid Frame" in w or "Could not parse" in w]
        if bad:
            fail(f"python-can could not parse {len(bad)} messages: {bad[:3]}")
        print(f"ok: 2 frames sent, {len(got)} received ({BURST} in one burst), "
              f"{len(warnings.messages)} python-can warnings")
    finally:
        bus.shutdown()


main()
