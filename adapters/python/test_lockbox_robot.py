"""Tests of the Python adapter on its own (the engine's side is tested by cli/tests/bridge.rs,
which also runs this file): python3 -m unittest discover -s adapters/python"""

import json
import unittest

import lockbox_robot as robot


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

    def test_the_fake_box_opens_in_order(self):
        robot.BOX.reset(None)
        perceived = [robot.BOX.actuate(j)[0] for j in (1, 0, 1, 2)]
        self.assertEqual(perceived, [True, False, False, False])
        self.assertEqual(robot.BOX.positions, [20.0, 90.0, 120.0])

    def test_bad_requests_get_error_replies(self):
        replies = session(
            "garbage",
            "[1, 2]",
            {"id": 1, "type": "hello", "protocol": 2},
            {"id": 2, "type": "actuate", "joint": 3},
            {"id": 3, "type": "actuate", "joint": 0, "speed": 5},
            {"id": 4, "type": "dance"},
            {"type": "bye"},
        )
        self.assertTrue(all(r["type"] == "error" for r in replies))
        self.assertIn("not JSON", replies[0]["message"])
        self.assertIsNone(replies[0]["id"])
        self.assertIn("a JSON object", replies[1]["message"])
        self.assertIn("protocol version 2", replies[2]["message"])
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


if __name__ == "__main__":
    unittest.main()
