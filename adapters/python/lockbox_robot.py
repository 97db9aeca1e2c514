#!/usr/bin/env python3
"""A lockbox robot adapter: the robot side of the lockbox robot protocol, standard library only.

The protocol (docs/robot-protocol.md) is JSON lines: the engine sends one request per line and
this program answers each with one line. To connect a real robot, replace the three functions
marked "REPLACE" below -- describe(), reset(seed) and actuate(joint), and positions() if trials
on the robot are to be resumed -- and leave the rest alone. As shipped, they drive FakeLockbox, a three-joint box in memory, so the adapter can be
tried and tested without hardware:

    # over the child process's stdin/stdout: the engine starts the adapter itself
    lockbox run --robot "exec:python3 adapters/python/lockbox_robot.py" --goals lid --strategy maxce

    # over TCP: start the adapter, then point the engine at it
    python3 adapters/python/lockbox_robot.py --listen 127.0.0.1:5555
    lockbox run --robot tcp://127.0.0.1:5555 --lockbox adapters/python/fake.toml --strategy maxce

Over stdin/stdout, stdout belongs to the protocol: log to stderr (log() below does).
"""

import argparse
import json
import os
import random
import socket
import sys
import threading
import time

# The versions this adapter speaks; a session speaks the one the engine's hello asks for (1 for
# a trial from its start, 2 -- which adds `state` -- to resume one).
PROTOCOL_VERSIONS = (1, 2)
PROTOCOL_VERSION = PROTOCOL_VERSIONS[-1]
# The protocol's line limit: a longer line is skipped as it arrives, never held whole.
MAX_LINE_BYTES = 1 << 20
# A TCP session that sends no request for this long is closed (--idle-timeout).
IDLE_SECONDS = 60.0
# A reply the engine does not take within this long ends its session (--write-timeout).
WRITE_SECONDS = 10.0
# How often a waiting TCP session looks at its idle clock.
TICK_SECONDS = 0.1
ROBOT_NAME = "python fake lockbox"
PHASES = ("approach", "grasp", "actuate", "release", "retract")


def log(*words):
    """Prints to stderr: stdout may be the protocol channel."""
    print("lockbox_robot:", *words, file=sys.stderr, flush=True)


class FakeLockbox:
    """Three joints in memory: the door is locked while the bolt is closed, the lid while the
    door is closed. Everything starts closed. With `noise`, a perception is misread with that
    probability, drawn from the generator `reset` seeds."""

    JOINTS = [
        # name, kind, [lo, hi], location, open limit
        {"name": "bolt", "kind": "prismatic", "limits": [0.0, 20.0], "location": [0.0, 0.0], "open": "hi"},
        {"name": "door", "kind": "revolute", "limits": [0.0, 90.0], "location": [1.0, 0.0], "open": "hi"},
        {"name": "lid", "kind": "revolute", "limits": [0.0, 120.0], "location": [2.0, 0.0], "open": "hi"},
    ]
    # target -> locker: the target is locked while the locker is closed.
    LOCKED_WHILE_CLOSED = {1: 0, 2: 1}

    def __init__(self, noise=0.0):
        self.noise = noise
        self.rng = random.Random(0)
        self.positions = [j["limits"][0] for j in self.JOINTS]

    def is_open(self, j):
        lo, hi = self.JOINTS[j]["limits"]
        return self.positions[j] > (lo + hi) / 2

    def reset(self, seed):
        if seed is not None:
            self.rng = random.Random(seed)
        self.positions = [j["limits"][0] for j in self.JOINTS]
        return list(self.positions)

    def actuate(self, j):
        locker = self.LOCKED_WHILE_CLOSED.get(j)
        locked = locker is not None and not self.is_open(locker)
        if not locked:
            lo, hi = self.JOINTS[j]["limits"]
            self.positions[j] = lo if self.is_open(j) else hi
        if self.noise > 0 and self.rng.random() < self.noise:
            locked = not locked
        return locked, list(self.positions)


BOX = FakeLockbox()


# ---------------------------------------------------------------------------------------------
# REPLACE these three functions to connect a real robot.
# ---------------------------------------------------------------------------------------------

def describe():
    """REPLACE: the robot's joints, in index order, each a dict with
    name (unique), kind ("revolute": degrees, or "prismatic": millimetres),
    limits [lo, hi] with lo < hi, location [x, y] or [x, y, z] (any unit; only distances
    between joints are used), and open ("lo" or "hi": which limit counts as open)."""
    return [dict(j) for j in FakeLockbox.JOINTS]


def reset(seed):
    """REPLACE: bring the box to its starting positions and return every joint's position, in
    joint order. `seed` (an int, or None) is for a robot with randomness of its own; a real
    robot usually ignores it."""
    return BOX.reset(seed)


def actuate(joint):
    """REPLACE: approach joint `joint`, grasp it, try to move it to its other limit, release,
    retract. Return a dict:
      locked: True if the joint was perceived as locked, False if it moved freely, None if a
              phase failed (then nothing was perceived);
      positions: every joint's position afterwards, in joint order;
      failed_phase: None, or the phase that failed ("approach", "grasp", "actuate",
                    "release", "retract").
    Raise RobotFault("why") if the robot cannot act at all (an e-stop, say): the engine
    records the fault and ends the trial."""
    locked, positions = BOX.actuate(joint)
    return {"locked": locked, "positions": positions, "failed_phase": None}


def positions():
    """REPLACE (only to resume trials): every joint's position now, in joint order, read from
    the sensors without moving anything. The engine asks when it resumes a trial that stopped
    part way, and goes on only if the joints are where the trial left them. Raise
    RobotFault("why") if the robot cannot tell."""
    return list(BOX.positions)


# ---------------------------------------------------------------------------------------------
# The protocol: nothing below needs changing for a new robot.
# ---------------------------------------------------------------------------------------------

class RobotFault(Exception):
    """The robot cannot carry out a request; the message goes to the engine."""


class BadRequest(Exception):
    """A request this adapter cannot read."""


def _fields(request, allowed):
    unknown = sorted(set(request) - set(allowed))
    if unknown:
        raise BadRequest("unknown field `%s` in a %s request" % (unknown[0], request.get("type")))


def handle(request, n_joints, delay=0.0, session=None):
    """The reply (a dict) to one request (a dict); raises BadRequest or RobotFault. `session`
    (a dict) keeps the version the session's hello asked for."""
    session = {} if session is None else session
    kind = request.get("type")
    if kind == "hello":
        _fields(request, ("id", "type", "protocol"))
        asked = request.get("protocol")
        if isinstance(asked, bool) or asked not in PROTOCOL_VERSIONS:
            raise BadRequest(
                "the engine speaks protocol version %s, this adapter versions %d to %d"
                % (asked, PROTOCOL_VERSIONS[0], PROTOCOL_VERSIONS[-1]))
        session["protocol"] = asked
        return {"type": "hello", "protocol": asked, "robot": ROBOT_NAME, "joints": describe()}
    if kind == "state":
        _fields(request, ("id", "type"))
        if session.get("protocol", 1) < 2:
            raise BadRequest("`state` is protocol version 2; this session's hello asked for "
                             "version %s" % session.get("protocol", 1))
        return {"type": "state", "positions": [float(q) for q in positions()]}
    if kind == "reset":
        _fields(request, ("id", "type", "seed"))
        seed = request.get("seed")
        if seed is not None and (not isinstance(seed, int) or isinstance(seed, bool) or seed < 0):
            raise BadRequest("`seed` must be a whole number >= 0 or null, not %r" % (seed,))
        return {"type": "reset", "positions": [float(q) for q in reset(seed)]}
    if kind == "actuate":
        _fields(request, ("id", "type", "joint"))
        joint = request.get("joint")
        if not isinstance(joint, int) or isinstance(joint, bool) or not 0 <= joint < n_joints:
            raise BadRequest("joint %r does not exist: the robot has %d joints (0 to %d)"
                             % (joint, n_joints, n_joints - 1))
        started = time.monotonic()
        if delay:
            time.sleep(delay)
        outcome = actuate(joint)
        failed = outcome.get("failed_phase")
        if failed is not None and failed not in PHASES:
            raise RobotFault("actuate() returned failed_phase %r, not one of %s" % (failed, PHASES))
        return {"type": "actuate", "joint": joint,
                "locked": None if failed is not None else bool(outcome["locked"]),
                "positions": [float(q) for q in outcome["positions"]],
                "failed_phase": failed, "seconds": time.monotonic() - started}
    if kind == "bye":
        _fields(request, ("id", "type"))
        return {"type": "bye"}
    raise BadRequest("unknown request type %r; protocol %d has hello, reset, actuate, state, bye"
                     % (kind, PROTOCOL_VERSION))


class LineReader:
    """Lines from a byte source `read(n)` (b"" at the end), never holding more than
    MAX_LINE_BYTES of one line: an overlong line is skipped as it streams in and reported as
    an error. Yields str lines (without their end) or BadLine errors; a line that is not UTF-8
    is a BadLine too. A read that times out (socket.timeout) propagates, with the part of a
    line already read kept for the next call."""

    def __init__(self, read):
        self.read = read
        self.buffer = b""
        self.skipping = None  # the start of an overlong line being skipped
        self.ended = False

    def next_line(self):
        """The next line (str), a BadLine, or None at the end."""
        while True:
            newline = self.buffer.find(b"\n")
            if newline >= 0:
                line, self.buffer = self.buffer[:newline], self.buffer[newline + 1:]
                return self._finish(line)
            if self.skipping is None and len(self.buffer) > MAX_LINE_BYTES:
                self.skipping = self.buffer[:80]
            if self.skipping is not None:
                self.buffer = b""
            if self.ended:
                if self.skipping is None and not self.buffer:
                    return None
                line, self.buffer = self.buffer, b""
                return self._finish(line)
            chunk = self.read(65536)
            if not chunk:
                self.ended = True
            self.buffer += chunk

    def _finish(self, line):
        if self.skipping is not None:
            start, self.skipping = self.skipping, None
            return BadLine("a line longer than %d bytes: received `%s…`"
                           % (MAX_LINE_BYTES, start.decode("utf-8", "replace")))
        if len(line) > MAX_LINE_BYTES:
            return BadLine("a line longer than %d bytes: received `%s…`"
                           % (MAX_LINE_BYTES, line[:80].decode("utf-8", "replace")))
        try:
            return line.rstrip(b"\r").decode("utf-8")
        except UnicodeDecodeError:
            return BadLine("a line that is not UTF-8: received `%s`"
                           % line[:80].decode("utf-8", "replace"))


class BadLine:
    """A line that cannot be read; `message` says why."""

    def __init__(self, message):
        self.message = message


def _unique_keys(pairs):
    """An object's keys, each once: `{"joint": 0, "joint": 1}` must not mean joint 1."""
    seen = {}
    for key, value in pairs:
        if key in seen:
            raise BadRequest("the key `%s` appears twice in one object; write it once" % key)
        seen[key] = value
    return seen


def reply_to(line, n_joints, delay=0.0, session=None):
    """The reply (a dict, with its id) to one request line (str or BadLine)."""
    if isinstance(line, BadLine):
        return {"type": "error", "message": line.message, "id": None}
    request_id = None
    try:
        request = json.loads(line, object_pairs_hook=_unique_keys)
        if not isinstance(request, dict):
            raise BadRequest("a request is a JSON object, not %s" % type(request).__name__)
        request_id = request.get("id")
        if not isinstance(request_id, int) or isinstance(request_id, bool) or request_id < 0:
            request_id = None
            raise BadRequest("missing or bad field `id` (a whole number >= 0)")
        reply = handle(request, n_joints, delay, session)
    except RecursionError:
        reply = {"type": "error", "message": "a line that is not JSON (nested too deeply)"}
    except ValueError as e:  # not JSON
        reply = {"type": "error", "message": "a line that is not JSON (%s): received `%s`"
                 % (e, line.strip()[:200])}
    except (BadRequest, RobotFault) as e:
        reply = {"type": "error", "message": str(e)}
    return dict(reply, id=request_id)


def serve(lines_in, write_line, delay=0.0):
    """Answers requests from the iterable `lines_in` (str lines, or BadLine) through
    `write_line(text)` until `bye` or the end of input. Returns True after a bye."""
    n_joints = len(describe())
    session = {}
    for line in lines_in:
        if isinstance(line, str) and not line.strip():
            continue
        reply = reply_to(line, n_joints, delay, session)
        write_line(json.dumps(reply))
        if reply["type"] == "bye":
            return True
    return False


def _lines(reader):
    while True:
        line = reader.next_line()
        if line is None:
            return
        yield line


def serve_stdio(delay):
    def write_line(text):
        sys.stdout.write(text + "\n")
        sys.stdout.flush()
    stdin = sys.stdin.fileno()
    serve(_lines(LineReader(lambda n: os.read(stdin, n))), write_line, delay)


class _Session:
    """One TCP session: its reads tick, so that an idle client is noticed and closed."""

    def __init__(self, connection, idle, write_timeout):
        self.connection = connection
        self.idle = idle
        self.write_timeout = write_timeout
        self.heard = time.monotonic()
        self.reader = LineReader(self._read)

    def _read(self, n):
        while True:
            self.connection.settimeout(TICK_SECONDS)
            try:
                return self.connection.recv(n)
            except socket.timeout:
                if time.monotonic() - self.heard >= self.idle:
                    raise _Idle()

    def lines(self):
        while True:
            line = self.reader.next_line()
            if line is None:
                return
            self.heard = time.monotonic()
            yield line

    def write_line(self, text):
        self.connection.settimeout(self.write_timeout)
        self.connection.sendall((text + "\n").encode("utf-8"))


class _Idle(Exception):
    """No request came for the idle limit."""


def serve_tcp(address, delay, idle=IDLE_SECONDS, write_timeout=WRITE_SECONDS):
    """Serves sessions on a thread each. There is one robot, so one session drives it at a
    time: a client that connects meanwhile is told the robot is busy and closed (it is never
    left waiting), and a session that goes idle or stops reading is closed, freeing the robot."""
    host, _, port = address.rpartition(":")
    server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    server.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    server.bind((host, int(port)))
    server.listen(16)
    # The first line of stdout says where (port 0 picks a free one).
    print("listening on tcp://%s:%d" % server.getsockname()[:2], flush=True)
    robot = threading.Lock()
    while True:
        connection, peer = server.accept()
        threading.Thread(target=_serve_connection,
                         args=(connection, peer, robot, delay, idle, write_timeout),
                         daemon=True).start()


def _serve_connection(connection, peer, robot, delay, idle, write_timeout):
    who = "%s:%d" % (peer[0], peer[1])
    with connection:
        connection.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        session = _Session(connection, idle, write_timeout)
        if not robot.acquire(blocking=False):
            try:
                session.write_line(json.dumps({
                    "id": None, "type": "error",
                    "message": "the robot is busy with another session; try again when it ends"}))
            except OSError:
                pass
            log("%s: refused (the robot is busy)" % who)
            return
        try:
            ended = serve(session.lines(), session.write_line, delay)
            log("%s: session ended (%s)" % (who, "bye" if ended else "closed"))
        except _Idle:
            try:
                session.write_line(json.dumps({
                    "id": None, "type": "error",
                    "message": "no request for %g s: the robot closes this session" % idle}))
            except OSError:
                pass
            log("%s: no request for %g s, session closed" % (who, idle))
        except OSError as e:
            log("%s: connection failed: %s" % (who, e))
        finally:
            robot.release()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--listen", metavar="HOST:PORT",
                        help="serve over TCP (default: over stdin/stdout)")
    parser.add_argument("--delay", type=float, default=0.0, metavar="SECONDS",
                        help="wait this long in every actuate, like a slow arm (for tests)")
    parser.add_argument("--noise", type=float, default=0.0, metavar="P",
                        help="the fake box misreads a perception with probability P")
    parser.add_argument("--idle-timeout", type=float, default=IDLE_SECONDS, metavar="SECONDS",
                        help="close a TCP session that sends no request for this long")
    parser.add_argument("--write-timeout", type=float, default=WRITE_SECONDS, metavar="SECONDS",
                        help="end a TCP session that does not take a reply within this long")
    args = parser.parse_args(argv)
    BOX.noise = args.noise
    try:
        if args.listen:
            serve_tcp(args.listen, args.delay, args.idle_timeout, args.write_timeout)
        else:
            serve_stdio(args.delay)
    except KeyboardInterrupt:
        pass


if __name__ == "__main__":
    main()
