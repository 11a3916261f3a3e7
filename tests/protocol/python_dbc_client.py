#!/usr/bin/env python3
"""An independent client of the simulated board: python-can's socketcand interface (Debian's
python3-can) for the bus and python3-canmatrix for the messages, from the committed DBC only; no
code of this repository. It reads the board's Version, reads beta, ramps it, and reads the
telemetry's beta settling at the new value.

usage: python_dbc_client.py DBC PORT_FILE      (exit 77: python3-can or python3-canmatrix missing)
"""
import sys
import time

try:
    import can
    import canmatrix.formats
except ImportError as e:  # skipped by ctest, with the reason
    print(f"SKIP: {e} (install Debian's python3-can and python3-canmatrix for /usr/bin/python3)")
    sys.exit(77)


def main():
    dbc_path, port_file = sys.argv[1], sys.argv[2]
    for _ in range(100):
        try:
            port = int(open(port_file).read())
            break
        except (OSError, ValueError):
            time.sleep(0.1)
    else:
        print("FAIL: the simulated board did not start")
        return 1
    db = canmatrix.formats.loadp_flat(dbc_path)
    by_name = {f.name: f for f in db.frames}
    by_id = {f.arbitration_id.id: f for f in db.frames}

    def encode(name, **signals):
        f = by_name[name]
        return can.Message(arbitration_id=f.arbitration_id.id, data=bytes(f.encode(signals)) if signals else b"", is_extended_id=False)

    def decode(msg):
        # python-can 4.1's socketcand client marks every id extended: compare the id only.
        f = by_id.get(msg.arbitration_id & 0x7FF)
        if f is None:
            return None, None
        values = {k: float(v.phys_value) for k, v in f.decode(bytearray(msg.data)).items()} if f.size else {}
        return f.name, values

    bus = can.Bus(interface="socketcand", host="127.0.0.1", port=port, channel="can0")

    def wait_for(name, seconds=5.0, keep_alive=True, pred=lambda v: True):
        end = time.time() + seconds
        next_beat = 0.0
        while time.time() < end:
            if keep_alive and time.time() >= next_beat:
                bus.send(encode("HostHeartbeat_Broadcast", counter=0))
                next_beat = time.time() + 0.1
            msg = bus.recv(0.05)
            if msg is None:
                continue
            n, v = decode(msg)
            if n == name and pred(v):
                return v
        print(f"FAIL: no {name} within {seconds} s")
        sys.exit(1)

    bus.send(encode("VersionRequest_Broadcast"))
    v = wait_for("Version")
    print("Version:", v)
    if int(v["protocol"]) != 1:
        print("FAIL: protocol version", v["protocol"])
        return 1

    bus.send(encode("ParamRead", index=0, source=0))
    r = wait_for("ParamReply", pred=lambda v: int(v["index"]) == 0)
    print("ParamReply beta:", r)
    if int(r["result"]) != 0 or abs(float(r["value"]) - 1.0) > 1e-6:
        print("FAIL: beta in force is not 1")
        return 1

    # Telemetry at 50 Hz, then beta to 0.4 over 0.5 s; the telemetry's beta must reach 0.4.
    bus.send(encode("ParamWrite", index=22, mode=0, value=50.0))
    r = wait_for("ParamReply", pred=lambda v: int(v["index"]) == 22)
    if int(r["result"]) != 0:
        print("FAIL: telemetry_rate 50 Hz refused:", r)
        return 1
    bus.send(encode("RampBeta", target=0.4, duration=0.5, token=42))
    r = wait_for("CommandReply", pred=lambda v: int(v["token"]) == 42)
    print("CommandReply:", r)
    if int(r["result"]) != 0:
        print("FAIL: the ramp was refused")
        return 1
    t = wait_for("TelemetryStatus", seconds=5.0, pred=lambda v: abs(float(v["beta"]) - 0.4) < 1e-4)
    print("TelemetryStatus after the ramp:", t)
    bus.shutdown()
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
