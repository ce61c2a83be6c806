"""Grammar-generated domains in the test suite (issue 20, "keep fuzzing wider"): a few of the cases
``make fuzz FUZZ_ARGS=--generated`` runs by the thousand (tests/fuzz/generate.py, docs/fuzz.md).

Each generated case goes through every command that plans, with ``--time-limit``; what must hold is
worker.py's rules (no traceback, exit 0 or 2, one located error line, strict JSON), checked in
worker processes capped at 1 GB that survive a crash or a hang; two cases also run as real ``plev``
processes the way the long run does (subproc.py).  No case is left out for a known bug."""

from __future__ import annotations

import random
import re
import subprocess
import sys

from fuzz.corpus import Case, Step, nesting_depth
from fuzz.generate import generated_domain
from fuzz.harness import Pool
from fuzz.subproc import MEMORY_MB, PLANNING_COMMANDS, TRIVIAL, command_lines, run_generated, run_plev

FAST_CASES = 30
TIME_LIMIT = 0.5


def _case(index: int) -> Case:
    rnd = random.Random(f"plev-gen-run:0:{index}")
    lines = command_lines("{dir}/gen.lisp", rnd, TIME_LIMIT)
    steps = tuple(Step(line, json_out="json" in line) for line in lines)
    return Case(index, "generated", "grammar", (), {"gen.lisp": generated_domain(0, index).encode()}, steps, "gen.lisp")


def test_generated_cases_through_every_planning_command_break_no_rule():
    pool = Pool(jobs=1, timeout=60)   # the default cap: an in-process worker has imported every command (matplotlib…)
    try:
        report = pool.run(_case(i) for i in range(FAST_CASES))
    finally:
        pool.close()
    assert report.cases == FAST_CASES
    found = {name: (c.first.index if c.first else None, c.detail) for name, c in report.causes.items()}
    assert found == {}


def test_the_commands_are_every_planning_command_each_with_the_time_limit():
    lines = command_lines("x.lisp", random.Random(1), 2.0)
    assert tuple(line[1] for line in lines) == PLANNING_COMMANDS
    assert all(line[line.index("--time-limit") + 1] == "2" for line in lines)


def test_a_generated_case_as_plev_processes_keeps_time_and_memory():
    outcomes = run_generated(0, 5, commands=("find-plans", "evaluate"))
    assert [o.args[1] for o in outcomes] == ["find-plans", "evaluate"]
    for o in outcomes:
        assert o.status in (0, 2), o.why()
        assert not o.failed, o.why()
        assert 0 < o.peak_mb < MEMORY_MB


def test_a_trivial_domain_plans_under_the_cap(tmp_path):
    path = tmp_path / "t.lisp"
    path.write_text(TRIVIAL)
    o = run_plev(("-q", "find-plans", str(path), str(path), "--time-limit", "5"), str(tmp_path), 5.0)
    assert (o.status, o.traceback, o.over_memory) == (0, False, False), o.why()


def test_the_generator_is_reproducible_and_varies():
    assert generated_domain(3, 7) == generated_domain(3, 7)
    assert len({generated_domain(0, i) for i in range(20)}) == 20


def test_generated_files_are_well_formed():
    """Balanced, and nested no deeper than the reader's documented 200 levels (docs/lisp.md)."""
    for i in range(200):
        text = generated_domain(0, i)
        assert text.count("(") == text.count(")"), i   # no string or symbol of the grammar holds a parenthesis
        assert nesting_depth(text.encode()) <= 200, i


CONSTRUCTS = {
    "axiom": r"\(:- ", "axiom cut": r"\(:- .* ! ", "forall": r"\(forall ", "call": r"\(call ", "eval": r"\(eval ",
    "nested eval": r"\(eval '\(\+ 1 \(eval", "defun": r"\(defun ", "loop": r"\(loop ", "dolist": r"\(dolist ",
    "dotimes": r"\(dotimes ", ":sort-by": r":sort-by", "defun comparator in :sort-by": r":sort-by \?w #'fn",
    "recursive defun": r"\(defun (fn\d+) .*\(\1 ", "recursive axiom": r"\(:- \((ax\d+)[^)]*\).*\(\1[ )]",
    "assign": r"\(assign ", "setof/bagof": r"\((setof|bagof) ", "imply": r"\(imply ", ":first": r"\(:first ",
    ":unordered": r":unordered ", ":immediate": r"\(:immediate ", "big integer": r"\d{40}",
    "float near overflow": r"3\.4e38", "ratio": r"\b1/3\b", "string cost": r'\) "a string"\)',
    "deep value": r"\({100}", "value doubling": r"\(append l l\)",
}


def test_the_first_200_cases_cover_every_construct():
    texts = [generated_domain(0, i) for i in range(200)]
    missing = [name for name, pattern in CONSTRUCTS.items()
               if not any(re.search(pattern, line) for t in texts for line in t.splitlines())]
    assert missing == []


# Found by the generated cases in a worker capped at 1 GB: reading any input file asked for
# MAX_INPUT_BYTES + 1 (128 MiB) of address space at once (FileIO.read(n) allocates n bytes first), a
# MemoryError traceback where memory is tight.  Now files are read in chunks.
READ_UNDER_A_TIGHT_CAP = """
import resource, sys
from plev_cli.shop2.inputs import read_input
pages = int(open("/proc/self/statm").read().split()[0])
limit = pages * resource.getpagesize() + 48 * 2**20     # what the process has, and 48 MiB more
resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
print(len(read_input(sys.argv[1])))
"""


def test_reading_a_small_input_needs_no_more_memory_than_its_size(tmp_path):
    path = tmp_path / "d.lisp"
    path.write_text(TRIVIAL)
    done = subprocess.run([sys.executable, "-c", READ_UNDER_A_TIGHT_CAP, str(path)], capture_output=True, text=True,
                          timeout=60)
    assert (done.returncode, done.stdout, done.stderr) == (0, f"{len(TRIVIAL)}\n", "")
