"""The executor protocol's codec: every message survives a round trip, and bad lines say what is wrong."""

import pytest

from plev_cli.evaluator import protocol as p

MESSAGES = [
    p.Start(0, "!MOVE_BASE", ("A", "B"), 0.0),
    p.Cancel(3),
    p.Started(1, 2.5),
    p.Done(1, 3.0, "failed", 0.5, (("at", "robot", "a"),), "dropped"),
    p.Done(2, 4.0, "succeeded", 1.25),
    p.Log(1.0, "gripper closed", 2),
    p.Log(1.0, "hello"),
]


@pytest.mark.parametrize("message", MESSAGES, ids=lambda m: type(m).__name__)
def test_round_trip(message):
    line = p.encode(message)
    assert "\n" not in line
    assert p.decode(line) == message


@pytest.mark.parametrize("line, says", [
    ("x", "not JSON"),
    ("[]", "not a JSON object"),
    ('{"type": "zz"}', "unknown message type 'zz'"),
    ('{"type": "started"}', "needs 'step'"),
    ('{"type": "started", "step": -1, "time": 0}', "step must be a non-negative integer"),
    ('{"type": "started", "step": true, "time": 0}', "step must be a non-negative integer"),
    ('{"type": "started", "step": 1, "time": NaN}', "time must be a finite number"),
    ('{"type": "done", "step": 1, "time": 1, "outcome": "ok", "duration": 1}', "outcome must be"),
    ('{"type": "done", "step": 1, "time": 1, "outcome": "failed", "duration": -1}', "duration must not be negative"),
    ('{"type": "done", "step": 1, "time": 1, "outcome": "failed", "duration": 1, "facts": [[]]}', "facts must be"),
    ("[" * 100_000, "nested too deeply"),
])
def test_bad_lines(line, says):
    with pytest.raises(p.ProtocolError, match=None) as info:
        p.decode(line)
    assert says in str(info.value)


def test_encode_refuses_nan():
    with pytest.raises(ValueError):
        p.encode(p.Started(0, float("nan")))
