"""Tests of the Python adapter on its own (the engine's side is tested by cli/tests/bridge.rs,
which also runs this file): python3 -m unittest discover -s adapters/python"""

import io
import json
import os
import socket
import subprocess
import sys
import time
import unittest

import lockbox_robot as robot

HERE = os.path.dirname(os.path.abspath(__file__))


def session(*requests):
    """The replies to `requests` (dicts or raw lines), as dicts."""
    lines = [r if isinstance(r, str) else json.dumps(r) for r in requests]
    out = []
    robot.serve(lines, out.append)
    return [json.loads(line) for line in out]


class Protocol(unittest.TestCase):
    def setUp(self):
        robot.BOX.__init__()

    def test_a_whole_session(self):
        replies = session(
            {"id": 0, "type": "hello", "protocol": 1},
            {"id": 1, "type": "reset", "seed": 18446744073709551615},
            {"id": 2, "type": "actuate", "joint": 2},
            {"id": 3, "type": "actuate", "joint": 0},
            {"id": 4, "type": "bye"},
            {"id": 5, "type": "bye"},
        )
        self.assertEqual([r["id"] for r in replies], [0, 1, 2, 3, 4], "nothing after bye")
        self.assertEqual([j["name"] for j in replies[0]["joints"]], ["bolt", "door", "lid"])
        self.assertEqual(replies[1]["positions"], [0.0, 0.0, 0.0])
        # The lid is locked while the door is closed; the bolt is free.
        self.assertEqual((replies[2]["locked"], replies[2]["positions"]), (True, [0.0, 0.0, 0.0]))
        self.assertEqual((replies[3]["locked"], replies[3]["positions"]), (False, [20.0, 0.0, 0.0]))
        self.assertIsNone(replies[3]["failed_phase"])
        self.assertGreaterEqual(replies[3]["seconds"], 0.0)
        self.assertEqual(replies[4], {"type": "bye", "id": 4})

    def test_state_is_version_two_and_moves_nothing(self):
        replies = session(
            {"id": 0, "type": "hello", "protocol": 1},
            {"id": 1, "type": "state"},
        )
        self.assertEqual(replies[0]["protocol"], 1, "the version asked for")
        self.assertIn("`state` is protocol version 2", replies[1]["message"])
        replies = session(
            {"id": 0, "type": "hello", "protocol": 2},
            {"id": 1, "type": "reset", "seed": None},
            {"id": 2, "type": "actuate", "joint": 0},
            {"id": 3, "type": "state"},
            {"id": 4, "type": "state"},
        )
        self.assertEqual(replies[0]["protocol"], 2)
        self.assertEqual(replies[3], {"type": "state", "positions": [20.0, 0.0, 0.0], "id": 3})
        self.assertEqual(replies[4]["positions"], [20.0, 0.0, 0.0], "asking moved nothing")

    def test_the_fake_box_opens_in_order(self):
        robot.BOX.reset(None)
        perceived = [robot.BOX.actuate(j)[0] for j in (1, 0, 1, 2)]
        self.assertEqual(perceived, [True, False, False, False])
        self.assertEqual(robot.BOX.positions, [20.0, 90.0, 120.0])

    def test_bad_requests_get_error_replies(self):
        replies = session(
            "garbage",
            "[1, 2]",
            {"id": 1, "type": "hello", "protocol": 3},
            {"id": 2, "type": "actuate", "joint": 3},
            {"id": 3, "type": "actuate", "joint": 0, "speed": 5},
            {"id": 4, "type": "dance"},
            {"type": "bye"},
        )
        self.assertTrue(all(r["type"] == "error" for r in replies))
        self.assertIn("not JSON", replies[0]["message"])
        self.assertIsNone(replies[0]["id"])
        self.assertIn("a JSON object", replies[1]["message"])
        self.assertIn("protocol version 3", replies[2]["message"])
        self.assertIn("joint 3 does not exist", replies[3]["message"])
        self.assertEqual(replies[3]["id"], 2)
        self.assertIn("unknown field `speed`", replies[4]["message"])
        self.assertIn("unknown request type 'dance'", replies[5]["message"])
        self.assertIn("`id`", replies[6]["message"])

    def test_a_fault_is_an_error_reply(self):
        def broken(joint):
            raise robot.RobotFault("emergency stop pressed")
        saved, robot.actuate = robot.actuate, broken
        try:
            replies = session({"id": 7, "type": "actuate", "joint": 0})
        finally:
            robot.actuate = saved
        self.assertEqual(replies, [{"type": "error", "message": "emergency stop pressed", "id": 7}])


    def test_hostile_lines_get_error_replies_and_the_session_goes_on(self):
        source = io.BytesIO(b"".join([
            b"x" * (3 * robot.MAX_LINE_BYTES) + b"\n",
            b"\xff\xfe{}\n",
            b"[" * 100000 + b"\n",
            b'{"id": 1, "type": "actuate", "joint": 0, "joint": 1}\n',
            b'{"id": 2, "type": "hello", "protocol": 1}\n',
        ]))
        reader = robot.LineReader(source.read)
        replies = []
        robot.serve(robot._lines(reader), replies.append)
        replies = [json.loads(r) for r in replies]
        self.assertEqual([r["type"] for r in replies], ["error"] * 4 + ["hello"])
        self.assertIn("longer than", replies[0]["message"])
        self.assertIn("not UTF-8", replies[1]["message"])
        self.assertIn("not JSON", replies[2]["message"])
        self.assertIn("the key `joint` appears twice", replies[3]["message"])
        self.assertLess(max(len(r["message"]) for r in replies[:4]), 1000)

    def test_an_overlong_line_is_never_held_whole(self):
        held = []

        def read(n):
            held.append(len(reader.buffer))
            return b"y" * n if len(held) < 400 else b"\nok\n"
        reader = robot.LineReader(read)
        self.assertIsInstance(reader.next_line(), robot.BadLine)  # 26 MB streamed past
        self.assertEqual(reader.next_line(), "ok")
        self.assertLess(max(held), robot.MAX_LINE_BYTES + 2 * 65536)


class Processes(unittest.TestCase):
    """The adapter as a program: over stdin/stdout, and over TCP with clients that stall."""

    def start_tcp(self, *extra):
        process = subprocess.Popen(
            [sys.executable, os.path.join(HERE, "lockbox_robot.py"), "--listen", "127.0.0.1:0",
             *extra], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        self.addCleanup(process.wait)
        self.addCleanup(process.kill)
        first = process.stdout.readline()
        host, port = first.split("tcp://")[1].split()[0].rsplit(":", 1)
        return (host, int(port))

    def test_stdio_survives_bytes_that_are_not_text(self):
        out = subprocess.run(
            [sys.executable, os.path.join(HERE, "lockbox_robot.py")],
            input=b"\xff\xfe\x00\n" + b"{" * 100000 + b'\n{"id": 0, "type": "bye"}\n',
            capture_output=True, timeout=60)
        self.assertEqual(out.returncode, 0, out.stderr)
        replies = [json.loads(line) for line in out.stdout.decode().splitlines()]
        self.assertEqual([r["type"] for r in replies], ["error", "error", "bye"])

    def test_a_stalled_client_blocks_no_one_and_is_closed(self):
        at = self.start_tcp("--idle-timeout", "0.5")
        stalled = socket.create_connection(at, timeout=10)
        self.addCleanup(stalled.close)
        stalled_lines = stalled.makefile()
        self.addCleanup(stalled_lines.close)
        # One request answered: it holds the robot now; then it goes silent.
        stalled.sendall(b'{"id": 0, "type": "hello", "protocol": 1}\n')
        self.assertEqual(json.loads(stalled_lines.readline())["type"], "hello")
        other = socket.create_connection(at, timeout=10)
        self.addCleanup(other.close)
        with other.makefile() as other_lines:
            busy = json.loads(other_lines.readline())
        self.assertIn("busy", busy["message"], "told at once, not kept waiting")
        notice = json.loads(stalled_lines.readline())
        self.assertIn("no request for 0.5 s", notice["message"])
        self.assertEqual(stalled_lines.readline(), "", "then closed, the robot released")
        # The robot is free again.
        fresh = socket.create_connection(at, timeout=10)
        self.addCleanup(fresh.close)
        fresh.sendall(b'{"id": 0, "type": "hello", "protocol": 1}\n')
        with fresh.makefile() as fresh_lines:
            self.assertEqual(json.loads(fresh_lines.readline())["type"], "hello")


if __name__ == "__main__":
    unittest.main()
