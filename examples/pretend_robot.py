#!/usr/bin/env python3
"""A pretend robot that speaks plev's executor protocol (version 1, docs/executor.md) on stdin/stdout.

    plev execute --problem door --executor 'python3 examples/pretend_robot.py durations.csv'

Each action takes the time a durations table gives it (the CSV plev reads: operator,arguments,mean,std,n;
arguments ``*`` match any), drawn with seeded Gaussian noise (the row's std, else --noise times its mean),
and actions run side by side as plev starts them.  Its clock runs --scale times faster than the wall clock
(``--scale 100``: a 10 s action answers after 0.1 s), and every time it reports is on that clock.  A
``cancel`` stops the action at once.  Only the standard library: copy it, and replace ``duration_of`` and
the waiting by your robot's calls.
"""

from __future__ import annotations

import argparse
import csv
import json
import queue
import random
import sys
import threading
import time


def read_table(path: str) -> dict[tuple[str, str], tuple[float, float | None]]:
    """(OPERATOR, ARGUMENTS) → (mean, std or None)."""
    table = {}
    with open(path, newline="", encoding="utf-8") as stream:
        for row in csv.DictReader(stream):
            if not (row.get("mean") or "").strip():
                continue  # a template row not filled in
            std = (row.get("std") or "").strip()
            key = (row["operator"].strip().upper(), " ".join(row.get("arguments", "").upper().split()))
            table[key] = (float(row["mean"]), float(std) if std else None)
    return table


class Robot:
    def __init__(self, table, seed: int, noise: float, default: float | None, scale: float):
        self.table, self.noise, self.default, self.scale = table, noise, default, scale
        self.rng = random.Random(seed)
        self.t0 = time.monotonic()
        self.running: dict[int, tuple[float, float]] = {}  # step → (start, end) on this robot's clock

    def now(self) -> float:
        return (time.monotonic() - self.t0) * self.scale

    def duration_of(self, action: str, arguments: list[str]) -> float | None:
        args = " ".join(a.upper() for a in arguments)
        found = self.table.get((action.upper(), args))
        if found is None:  # a row whose arguments are all *
            found = self.table.get((action.upper(), " ".join("*" for _ in arguments)))
        if found is None:
            return self.default
        mean, std = found
        spread = std if std is not None else self.noise * mean
        return max(0.0, self.rng.gauss(mean, spread))

    def handle(self, message: dict) -> None:
        now = self.now()
        if message["type"] == "start":
            step = message["step"]
            seconds = self.duration_of(message["action"], message["arguments"])
            if seconds is None:
                say({"type": "done", "step": step, "time": now, "outcome": "failed", "duration": 0.0,
                     "message": f"no duration for {message['action']}"})
                return
            say({"type": "started", "step": step, "time": now})
            self.running[step] = (now, now + seconds)
        elif message["type"] == "cancel" and message["step"] in self.running:
            start, _ = self.running.pop(message["step"])
            say({"type": "done", "step": message["step"], "time": now, "outcome": "cancelled",
                 "duration": now - start})

    def finish_due(self) -> None:
        for step, (start, end) in sorted(self.running.items(), key=lambda item: item[1][1]):
            if end <= self.now():
                del self.running[step]
                say({"type": "done", "step": step, "time": end, "outcome": "succeeded", "duration": end - start})

    def wait(self) -> float | None:
        """Wall seconds until the next action ends (None: nothing runs)."""
        if not self.running:
            return None
        return max(0.0, (min(end for _, end in self.running.values()) - self.now()) / self.scale)


def say(message: dict) -> None:
    sys.stdout.write(json.dumps(message) + "\n")
    sys.stdout.flush()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("durations", help="durations CSV: operator,arguments,mean,std,n")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--noise", type=float, default=0.05, help="std as a fraction of the mean (rows without std)")
    parser.add_argument("--default", type=float, default=None, help="seconds for an action the table lacks "
                        "(default: fail it)")
    parser.add_argument("--scale", type=float, default=1.0, help="robot seconds per wall second")
    options = parser.parse_args()
    robot = Robot(read_table(options.durations), options.seed, options.noise, options.default, options.scale)
    lines: queue.Queue[str | None] = queue.Queue()

    def read() -> None:
        for line in sys.stdin:
            lines.put(line)
        lines.put(None)

    threading.Thread(target=read, daemon=True).start()
    while True:
        try:
            line = lines.get(timeout=robot.wait())
        except queue.Empty:
            robot.finish_due()
            continue
        if line is None:  # plev closed our stdin: the plan is over
            return
        if line.strip():
            robot.handle(json.loads(line))
        robot.finish_due()


if __name__ == "__main__":
    main()
