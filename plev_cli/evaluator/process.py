"""An executor in another program: the executor protocol as JSON lines over a subprocess's stdin/stdout.

plev starts the command once per plan execution (``PLEV_PROTOCOL`` in its environment says the
protocol's version), writes one request per line to its stdin and reads one answer per line from its
stdout; its stderr is plev's.  When the plan is over plev closes the command's stdin and waits up to
:data:`CLOSE_WAIT` seconds for it to exit before ending it.

What makes the executor faulty (:class:`~dispatch.ExecutorFault`, one line naming the command and the
line of its output): a line that is not a message of the protocol, a request (start, cancel) where an
answer belongs, the command ending while steps run, and silence: no line for ``timeout`` seconds
(:data:`DEFAULT_TIMEOUT`) while steps run.  Blank lines are ignored.
"""

from __future__ import annotations

import os
import queue
import shlex
import subprocess
import threading
import time
from typing import IO

from plev_cli.evaluator.dispatch import ExecutorFault
from plev_cli.evaluator.protocol import (
    PROTOCOL_VERSION,
    Answer,
    Cancel,
    ProtocolError,
    Request,
    Start,
    decode,
    encode,
)

DEFAULT_TIMEOUT = 300.0  # seconds without a line from the executor while steps run
CLOSE_WAIT = 5.0  # seconds the command has to exit after its stdin is closed

_EOF = None  # what the reader thread queues when the command's stdout ends


class ProcessExecutor:
    """A :class:`~protocol.StepExecutor` that runs ``command`` (a shell-like string, split with shlex;
    no shell runs it).  Its clock (:meth:`now`) is the executor's as last reported (the ``time`` of its
    latest answer) plus the wall time since that answer came; before the first answer, the wall time
    since the command started."""

    def __init__(self, command: str, timeout: float = DEFAULT_TIMEOUT, cwd: str | None = None):
        if timeout <= 0:
            raise ValueError(f"timeout must be positive, not {timeout}")
        argv = shlex.split(command)
        if not argv:
            raise ExecutorFault("--executor: the command is empty")
        self.command, self.timeout = command, timeout
        env = dict(os.environ, PLEV_PROTOCOL=str(PROTOCOL_VERSION))
        try:
            self.process = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                                            encoding="utf-8", errors="replace", bufsize=1, env=env, cwd=cwd)
        except OSError as e:
            raise ExecutorFault(f"executor {command!r} could not start: {e.strerror or e}") from None
        self.t0 = time.monotonic()
        self.line = 0  # lines read from its stdout
        self.last = self.t0  # when the last line came
        self.reported = (0.0, self.t0)  # the executor's latest time, and when it came
        self.lines: queue.Queue[str | None] = queue.Queue()
        self.reader = threading.Thread(target=_read, args=(self.process.stdout, self.lines), daemon=True)
        self.reader.start()

    # ------------------------------------------------------------------ the StepExecutor methods

    def now(self) -> float:
        clock, at = self.reported
        return clock + (time.monotonic() - at)

    def send(self, request: Request) -> None:
        stdin = self.process.stdin
        assert stdin is not None
        try:
            stdin.write(encode(request) + "\n")
            stdin.flush()
        except (BrokenPipeError, OSError, ValueError):
            what = f"start of step {request.step}" if isinstance(request, Start) else f"cancel of step {request.step}"
            raise self._fault(f"ended before the {what} could be sent") from None

    def receive(self, until: float | None = None) -> Answer | None:
        while True:
            deadline = self.last + self.timeout
            wait = deadline - time.monotonic()
            if until is not None:
                wait = min(wait, until - self.now())
            try:
                text = self.lines.get(timeout=max(wait, 0.0))
            except queue.Empty:
                if until is not None and self.now() >= until - 1e-9 and time.monotonic() < deadline:
                    return None
                raise ExecutorFault(f"executor {self.command!r}: no answer for {self.timeout:g} s "
                                    f"after line {self.line} (the executor timeout)") from None
            if text is _EOF:
                raise self._fault(f"ended after line {self.line}")
            self.line += 1
            self.last = time.monotonic()
            if not text.strip():
                continue
            answer = self._answer(text)
            self.reported = (answer.time, self.last)
            return answer

    def close(self) -> None:
        process = self.process
        if process.stdin is not None:
            try:
                process.stdin.close()
            except (BrokenPipeError, OSError):
                pass
        try:
            process.wait(timeout=CLOSE_WAIT)
        except subprocess.TimeoutExpired:
            process.terminate()
            try:
                process.wait(timeout=CLOSE_WAIT)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
        if process.stdout is not None:
            process.stdout.close()

    def __enter__(self) -> ProcessExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ helpers

    def _answer(self, text: str) -> Answer:
        where = f"executor {self.command!r}: line {self.line}"
        try:
            message = decode(text)
        except ProtocolError as e:
            raise ExecutorFault(f"{where}: {e}") from None
        if isinstance(message, (Start, Cancel)):
            kind = "start" if isinstance(message, Start) else "cancel"
            raise ExecutorFault(f"{where}: a {kind} message goes from plev to the executor, not back")
        return message

    def _fault(self, what: str) -> ExecutorFault:
        try:
            status = self.process.wait(timeout=1.0)
            how = f" (exit status {status})"
        except subprocess.TimeoutExpired:
            how = ""
        return ExecutorFault(f"executor {self.command!r} {what}{how}")


def _read(stream: IO[str] | None, lines: queue.Queue[str | None]) -> None:
    """The reader thread: every line of the command's stdout, then :data:`_EOF`."""
    if stream is not None:
        try:
            for text in stream:
                lines.put(text.rstrip("\n"))
        except (OSError, ValueError):
            pass
    lines.put(_EOF)
