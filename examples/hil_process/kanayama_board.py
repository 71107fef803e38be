#!/usr/bin/python3
"""A stand-in board for `hil.mode: controller_on_board`, in standard-library Python.

It speaks the board's side of the trackbench HIL protocol (docs/hil-protocol.md, version 2) and
runs Kanayama's tracking law (Kanayama et al., ICRA 1990) with the arithmetic of
controllers/kanayama.cpp, so a run against it writes the trajectory.csv of the all-simulated
`kanayama` run byte for byte (tests/hil/external_process_test.py checks it):

    examples/hil_process/kanayama_board.py --port 47810 &
    build/apps/trackbench run examples/hil_process/circle_kanayama_external.yaml --out runs/ext

Template for another language: keep the message handling (ARM -> ACK, STATE -> WHEEL_COMMAND,
DISARM -> ACK, a HEARTBEAT every 100 ms) and replace kanayama() by your law. It needs only UDP,
big-endian packing and zlib's CRC-32. docs/writing-a-controller-hil-process.md walks through it.
"""
import argparse, math, os, signal, socket, struct, sys, time, zlib

MAGIC, VERSION = 0x5442484C, 2  # "TBHL", protocol version 2
STATE, WHEEL_COMMAND, HEARTBEAT, ARM, DISARM, ACK, HELLO, CHALLENGE, BUSY = 1, 2, 4, 5, 6, 7, 8, 9, 10
SIZE = {1: 128, 2: 68, 3: 100, 4: 48, 5: 52, 6: 48, 7: 60, 8: 60, 9: 64, 10: 52}  # bytes, one per type
HEADER = struct.Struct(">IHHId")  # magic, version, type, sequence, sender_time: 20 bytes, big-endian
BODY = {STATE: ">11d", ARM: ">Id", DISARM: ">II", HELLO: ">I"}  # what we read of the testbed's payloads
# This stand-in board holds no session key: its tags are 16 zero bytes and it does not check the
# testbed's (a testbed with hil.key_file refuses it). docs/hil-protocol.md, "Sessions and keys".
NO_TAG = bytes(16)


def log(text):
    print("kanayama_board: " + text, file=sys.stderr, flush=True)


def wrap_angle(a):  # core/kinematics.cpp: remainder() into [-pi, pi], -pi folded onto +pi
    w = math.remainder(a, 2.0 * math.pi)
    return w + 2.0 * math.pi if w <= -math.pi else w


def kanayama(g, x, y, th, x_r, y_r, th_r, v_r, w_r):
    """Robot-frame error, Kanayama's law, inverse kinematics: desired wheel speeds [rad/s]. The
    operations and their order are those of controllers/{frame_error,kanayama}.cpp and
    core/kinematics.cpp; math.sin/cos/remainder give the C library's results, so the bits agree."""
    dx, dy, c, s = x_r - x, y_r - y, math.cos(th), math.sin(th)
    ex, ey, eth = c * dx + s * dy, -s * dx + c * dy, wrap_angle(th_r - th)
    v = v_r * math.cos(eth) + g.k_x * ex
    w = w_r + v_r * (g.k_y * ey + g.k_theta * math.sin(eth))
    return (v - g.half_track * w) / g.wheel_radius, (v + g.half_track * w) / g.wheel_radius


class Board:
    def __init__(self, args):
        self.args, self.seq, self.t0, self.states, self.sessions = args, 0, time.monotonic(), 0, 0
        self.peer, self.armed, self.newest, self.heard = None, False, 0, 0.0  # the session
        self.challenged, self.received = None, 0  # who got our CHALLENGE; STATEs this session
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind((args.bind, args.port))
        self.sock.settimeout(0.02)  # wake at least every 20 ms: heartbeats, session timeout

    def send(self, mtype, fmt, *fields):
        """Header + payload + zero tag + CRC-32 of all three (big-endian U32), to the session's testbed."""
        self.send_to(self.peer, mtype, fmt, *fields)

    def send_to(self, to, mtype, fmt, *fields):
        self.seq = (self.seq + 1) & 0xFFFFFFFF  # one counter over all our datagrams, from 1
        d = HEADER.pack(MAGIC, VERSION, mtype, self.seq, time.monotonic() - self.t0) + struct.pack(fmt, *fields)
        d += NO_TAG
        self.sock.sendto(d + struct.pack(">I", zlib.crc32(d)), to)

    def end_session(self, why):
        log(f"session with {self.peer[0]}:{self.peer[1]} ended: {why}")
        self.peer, self.armed = None, False
        return self.args.once  # True: exit

    def handle(self, d, sender):
        """One datagram, checked in the protocol's order. Returns True when the board should exit."""
        if self.peer is not None and sender != self.peer:
            return False  # another address or port while a session is live: dropped unread
        if len(d) < 40:
            return False  # shorter than a header, a tag and a CRC
        magic, version, mtype, seq, t = HEADER.unpack_from(d)
        if magic != MAGIC or version != VERSION or zlib.crc32(d[:-4]) != struct.unpack_from(">I", d, len(d) - 4)[0]:
            return False  # not trackbench HIL, another protocol version, or corrupted
        if SIZE.get(mtype) != len(d):
            return False  # unknown type, or not that type's size
        body = struct.unpack_from(BODY[mtype], d, 20) if mtype in BODY else ()
        if not all(map(math.isfinite, (t,) + body)):
            return False  # every number must be finite
        if mtype == HELLO:  # (token, nonce): answered with CHALLENGE (flags 0: no key), our nonce
            if self.peer is None and sender[0] != self.args.peer:
                return False
            self.challenged = sender
            self.send_to(sender, CHALLENGE, ">II16s", body[0], 0, os.urandom(16))
            return False
        if mtype == ARM:  # (token, watchdog_timeout): starts a session, or restarts ours
            if self.peer is None and sender[0] != self.args.peer:
                return False  # only the allowed testbed address may start a session
            if self.challenged != sender and self.peer != sender:  # a HELLO first (or a resent ARM): else result 2
                self.send_to(sender, ACK, ">IIIII", ARM, seq, body[0], 2, 0)
                return False
            self.challenged = None
            self.sessions += self.peer is None
            self.peer, self.newest, self.heard = sender, seq, time.monotonic()  # a new sequence window
            self.received = 0
            ok = 0 < body[1] <= 10.0  # a watchdog timeout in (0, 10] s, else refused (result 1)
            self.armed = self.armed or ok
            self.send(ACK, ">IIIII", ARM, seq, body[0], 0 if ok else 1, 0)  # acked type, sequence, token, result, received
            log(f"session with {sender[0]}:{sender[1]} " + ("armed" if ok else "ARM refused"))
            return False
        step = (seq - self.newest) & 0xFFFFFFFF  # serial-number arithmetic (RFC 1982)
        if self.peer is None or not 0 < step <= 4096:
            return False  # no session; or a duplicate, a late datagram, a jump past 4096
        self.newest, self.heard = seq, time.monotonic()
        if mtype == DISARM:  # (token, reason): the end of the run
            self.send(ACK, ">IIIII", DISARM, seq, body[0], 0, self.received)
            return self.end_session("DISARM")
        if mtype == STATE:
            self.received += 1  # the STATEs accepted this session, reported back (issue 19)
        if mtype == STATE and self.armed:  # t, pose, reference pose, v_r, omega_r, measured wheels
            self.states += 1
            left, right = kanayama(self.args, *body[1:9])
            # answers seq; kind 0: wheel speeds; the STATEs received so far
            self.send(WHEEL_COMMAND, ">IIIdd", seq, 0, self.received, left, right)
        return False

    def serve(self):
        log(f"controller_on_board listening on {self.args.bind}:{self.sock.getsockname()[1]}")
        next_heartbeat = start = time.monotonic()
        while time.monotonic() - start < self.args.duration:
            try:
                if self.handle(*self.sock.recvfrom(512)):
                    return
            except socket.timeout:
                pass
            now = time.monotonic()
            if self.peer is not None and now - self.heard > self.args.session_timeout:
                if self.end_session(f"no valid datagram for {self.args.session_timeout} s"):
                    return  # a testbed that was killed sends no DISARM
            if now >= next_heartbeat:  # state 1 ARMED or 0 DISARMED, fault flags 0
                if self.peer is not None:
                    self.send(HEARTBEAT, ">II", 1 if self.armed else 0, 0)
                next_heartbeat = now + 0.1


def main():
    fmt = type("Fmt", (argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter), {})
    p = argparse.ArgumentParser(description=__doc__, formatter_class=fmt)
    p.add_argument("--port", type=int, default=47810, help="UDP port to listen on, 0: any (printed)")
    p.add_argument("--bind", default="127.0.0.1", help="local IPv4 address")
    p.add_argument("--peer", default="127.0.0.1", help="the testbed's address, the only one that may arm")
    p.add_argument("--k-x", type=float, default=1.0, help="along-track gain [1/s], the built-in's")
    p.add_argument("--k-y", type=float, default=64.0, help="lateral gain [1/m^2], the built-in's")
    p.add_argument("--k-theta", type=float, default=16.0, help="heading gain [1/m], the built-in's")
    p.add_argument("--wheel-radius", type=float, default=0.06, help="r [m], models/diffbot.urdf's")
    p.add_argument("--half-track", type=float, default=0.275, help="b [m], models/diffbot.urdf's")
    p.add_argument("--session-timeout", type=float, default=1.0, help="silence that ends a session [s]")
    p.add_argument("--duration", type=float, default=math.inf, help="exit after this long [s]")
    p.add_argument("--once", action="store_true", help="exit when the first session ends")
    board = Board(p.parse_args())
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))  # SIGTERM: a clean exit, like Ctrl-C
    try:
        board.serve()
    except KeyboardInterrupt:
        pass
    finally:
        board.sock.close()
        log(f"{board.sessions} sessions, {board.states} states answered")


if __name__ == "__main__":
    main()
