"""Tracebacks the generated fuzz run (``make fuzz FUZZ_ARGS='--generated --fork'``, issue 20) found, one
test each: the input that showed it and the one documented line it must give instead."""

from __future__ import annotations

import resource
import subprocess
import sys
import threading
from pathlib import Path

from click.testing import CliRunner

from plev_cli.cli import main
from plev_cli.shop2 import prover, reader

ROOT = Path(__file__).resolve().parent.parent

DEEP = ("(defdomain d ((:- (down ?n) ((call > ?n 0) (assign ?m (- ?n 1)) (down ?m)))\n (:operator (!a) () () ())\n"
        " (:method (g) ((down 100000)) ((!a)))))\n(defproblem p d () ((g)))\n")


def _cap_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (2**30, 2**30))


def test_a_proof_that_fills_the_address_space_is_one_line(tmp_path):
    """Case 447 of seed 0 (show), and 13 more like it: an axiom recursing 100,000 deep under a 1 GB
    address space, with numpy loaded as in a command that evaluates.  Each proof thread's stack and the C
    library's malloc arena of each live thread fill the space near 2,750 goals (16 arenas on 2 cores);
    CPython 3.11 then failed calls with "SystemError: ... returned NULL without setting an exception".
    Now: one positioned line, the memory or (with more room) the documented depth limit of 20,000 goals."""
    path = tmp_path / "deep.lisp"
    path.write_text(DEEP)
    script = ("import sys, numpy\nfrom plev_cli.cli import main\n"
              f"sys.argv = ['plev', 'evaluate', '--domain', {str(path)!r}, '--problem', {str(path)!r}, '--time-limit', '60']\n"
              "main(prog_name='plev')\n")
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120,
                         preexec_fn=_cap_memory, cwd=ROOT)
    assert run.returncode == 2, run.stderr
    assert len(run.stderr.splitlines()) == 1, run.stderr
    first = run.stderr.splitlines()[0]
    assert first.startswith(f"{path}:1:") and ": a proof nested " in first, first
    assert first.endswith(("goals deep ran out of memory (an axiom that never ends?)",
                           "a proof nested deeper than 20000 goals (an axiom that never ends?)")), first


def test_a_failed_frame_in_a_proof_thread_is_the_memory_line(tmp_path, monkeypatch):
    """The same, deterministic: every call of ``seek`` in a proof thread fails as CPython 3.11's does when
    no frame can be allocated (a SystemError)."""
    path = tmp_path / "deep.lisp"
    path.write_text(DEEP)
    seek = prover.Prover.seek

    def failing(self, *args, **kwargs):
        if threading.current_thread().name == "plev-proof":
            raise SystemError("<function Prover.seek> returned NULL without setting an exception")
        return seek(self, *args, **kwargs)

    monkeypatch.setattr(prover.Prover, "seek", failing)
    result = CliRunner().invoke(main, ["find-plans", str(path), str(path)])
    assert result.exit_code == 2
    where, _, message = result.output.partition(": ")   # the goal that started the thread: line 1 of the file
    assert where.startswith(f"{path}:1:"), result.output
    assert message == "a proof nested 125 goals deep ran out of memory (an axiom that never ends?)\n"


def test_memory_running_out_anywhere_is_one_line(tmp_path, monkeypatch):
    """A MemoryError outside a proof (case 447's first run: in the Lisp compiler) ends with one line too."""
    path = tmp_path / "d.lisp"
    path.write_text(DEEP)

    def full(*args, **kwargs):
        raise MemoryError()

    monkeypatch.setattr(reader, "read_input_text", full)
    result = CliRunner().invoke(main, ["find-plans", str(path), str(path)])
    assert (result.exit_code, result.output) == (
        2, "plev: error: out of memory (does the domain's search or data grow without end?)\n")


def test_a_complex_float_power_is_a_positioned_error(tmp_path):
    """Case 172 of seed 0 (and 6 more): ``(expt -8.0 1/3)`` is a complex number in Common Lisp (CLHS
    expt), which plev does not support; Python's ``-8.0 ** (1/3)`` is complex too and was handed to the
    single-float rounding: "struct.error: required argument is not a float"."""
    path = tmp_path / "d.lisp"
    path.write_text("(defdomain d ((:operator (!go ?v) () () ()) (:method (g) ((assign ?v (expt -8.0 1/3))) ((!go ?v)))))\n"
                    "(defproblem p d () ((g)))\n")
    result = CliRunner().invoke(main, ["find-plans", str(path), str(path)])
    assert (result.exit_code, result.output) == (
        2, f"{path}:1:59: (EXPT -8.0 1/3): the result is a complex number, which plev does not support\n")


def test_what_a_finalizer_could_not_raise_after_running_out_of_memory_prints_nothing(capsys):
    """Case 164 of seed 0 (plan, 15 more like it): the proof above ran out of memory, plev said so in its
    line, and then a generator left by the proof ran out again while it was closed: Python printed
    'Exception ignored in: <generator ...>' and a MemoryError traceback.  The CLI's hook drops the
    MemoryError and RecursionError that finalizers cannot raise; anything else is still printed."""
    from plev_cli import cli

    CliRunner().invoke(main, ["--version"])
    assert sys.unraisablehook is cli._unraisable

    class Finalized:   # an object whose finalizer raises what it is given: Python hands that to the hook
        def __init__(self, error: BaseException) -> None:
            self.error = error

        def __del__(self) -> None:
            raise self.error

    Finalized(MemoryError())
    Finalized(RecursionError())
    assert capsys.readouterr().err == ""
    Finalized(ValueError("a bug"))
    assert "ValueError: a bug" in capsys.readouterr().err


def test_a_proof_thread_that_runs_out_of_memory_even_for_its_error_prints_nothing(capsys):
    """Case 350 of seed 0 (plan): near the 1 GB cap a proof thread's handler could not even build its
    error, and 'Exception in thread plev-proof' with a traceback came before plev's line.  The thread now
    only stores a ready-made outcome (the caller words the error), and the CLI's thread hook drops the
    MemoryError and RecursionError that end a thread; anything else is still printed."""
    from plev_cli import cli

    CliRunner().invoke(main, ["--version"])
    assert threading.excepthook is cli._thread_exception

    def fail(error: BaseException) -> None:
        raise error

    for error in (MemoryError(), RecursionError(), ValueError("a bug")):
        thread = threading.Thread(target=fail, args=(error,))
        thread.start()
        thread.join()
    err = capsys.readouterr().err
    assert "MemoryError" not in err and "RecursionError" not in err and "ValueError: a bug" in err
