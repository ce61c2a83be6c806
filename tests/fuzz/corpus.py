"""The seeded fuzz corpus: case ``i`` of seed ``s`` is always the same input and the same commands.

A case is one or more seed files, mutated (tests/fuzz/mutate.py), written to a fresh directory
and run through plev's commands in order.  Three kinds:

- ``shop2``: a mutated domain or problem through ``find-plans`` (or ``evaluate``);
- ``csv``:   a mutated durations CSV through ``evaluate``/``plan --durations``;
- ``log``:   a mutated execution log through ``txx import`` into a new or an existing store,
             then ``txx show``, ``txx export -o`` and ``evaluate --store`` on the result.

Arguments hold ``{dir}`` (the case's directory) and ``{repo}`` (the checkout) placeholders."""

from __future__ import annotations

import random
from dataclasses import dataclass, field
from pathlib import Path

from .mutate import CSV_MUTATIONS, CSV_WEIGHTS, LISP_MUTATIONS, LISP_WEIGHTS, mutate

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
SEEDS = HERE / "seeds"
# Options that keep a mutated domain's search bounded (the harness also has a per-case timeout).
BOUNDED = ("--time-limit", "3", "--plan-limit", "50", "--depth-limit", "400")


@dataclass(frozen=True, slots=True)
class Step:
    """One plev invocation and what must hold if it fails (exit 2).

    ``unchanged``: a file whose content must be the same after a failure as before it;
    ``absent``: files that must not exist after a failure (a store or output not yet created)."""

    args: tuple[str, ...]
    json_out: bool = False
    unchanged: str | None = None
    absent: tuple[str, ...] = ()
    stop_on_error: bool = False


@dataclass(frozen=True, slots=True)
class Case:
    """One fuzz input: the files to write, the commands to run, and how it was made."""

    index: int
    kind: str
    seed_file: str
    mutations: tuple[str, ...]
    files: dict[str, bytes]
    steps: tuple[Step, ...]
    target: str = field(default="")   # the name in ``files`` that was mutated

    def size(self) -> int:
        return len(self.files.get(self.target, b""))


def _seed(path: Path) -> bytes:
    return path.read_bytes()


# (seed name, file holding the domain, file holding the problem, which of them to mutate)
SHOP2_SEEDS = [
    ("pantry", SEEDS / "pantry.lisp", None),
    ("basic", REPO / "shop2_domains" / "basic.lisp", None),
    ("warm_dish", REPO / "tests" / "data" / "warm_dish.lisp", None),
    ("door", REPO / "shop2_domains" / "race_restaurant.lisp", REPO / "problems" / "door.lisp"),
]
SHOP2_SEED_WEIGHTS = [5, 3, 1, 1]


def _count(rnd: random.Random) -> int:
    return rnd.choices((1, 2, 3, 4), weights=(6, 3, 2, 1))[0]


def _find_plans_args(rnd: random.Random, domain: str, problem: str, bounded: bool) -> tuple[tuple[str, ...], bool]:
    fmt = rnd.choice(("text", "json"))
    args = ["-q", "find-plans", domain, problem, "--which", rnd.choice(("first", "all")), "--format", fmt]
    if fmt == "json" and rnd.random() < 0.3:
        args.append("--tree")
    if bounded:
        args.extend(BOUNDED)
    return tuple(args), fmt == "json"


def _evaluate_args(rnd: random.Random, domain: str, problem: str, durations: str | None) -> tuple[tuple[str, ...], bool]:
    fmt = rnd.choice(("text", "json"))
    args = ["-q", rnd.choice(("evaluate", "evaluate", "plan")), "--domain", domain, "--problem", problem,
            "--format", fmt]
    if durations:
        args.extend(("--durations", durations))
    if rnd.random() < 0.3:
        args.extend(("--unknown", "skip"))
    if rnd.random() < 0.2:
        args.extend(("--schedule", "earliest"))
    return tuple(args), fmt == "json"


def shop2_case(index: int, rnd: random.Random, bounded: bool) -> Case:
    name, domain_path, problem_path = rnd.choices(SHOP2_SEEDS, weights=SHOP2_SEED_WEIGHTS)[0]
    files = {"domain.lisp": _seed(domain_path)}
    if problem_path is not None:
        files["problem.lisp"] = _seed(problem_path)
    target = rnd.choice(sorted(files))
    files[target], names = mutate(files[target], rnd, LISP_MUTATIONS, LISP_WEIGHTS, _count(rnd))
    domain = "{dir}/domain.lisp"
    problem = "{dir}/problem.lisp" if problem_path is not None else domain
    if rnd.random() < 0.8:
        args, json_out = _find_plans_args(rnd, domain, problem, bounded)
    else:
        durations = "{repo}/tests/fuzz/seeds/pantry.csv" if name == "pantry" else None
        args, json_out = _evaluate_args(rnd, domain, problem, durations)
    return Case(index, "shop2", name, names, files, (Step(args, json_out),), target)


def csv_case(index: int, rnd: random.Random) -> Case:
    data, names = mutate(_seed(SEEDS / "pantry.csv"), rnd, CSV_MUTATIONS, CSV_WEIGHTS, _count(rnd))
    pantry = "{repo}/tests/fuzz/seeds/pantry.lisp"
    args, json_out = _evaluate_args(rnd, pantry, pantry, "{dir}/durations.csv")
    steps = [Step(args, json_out)]
    if rnd.random() < 0.15:   # a chart: on error the --out file must not exist
        steps.append(Step(("-q", "gantt", "--domain", pantry, "--problem", pantry, "--durations", "{dir}/durations.csv",
                           "--out", "{dir}/chart.svg"), absent=("{dir}/chart.svg",)))
    return Case(index, "csv", "pantry.csv", names, {"durations.csv": data}, tuple(steps), "durations.csv")


def log_case(index: int, rnd: random.Random) -> Case:
    seed_name = rnd.choice(("pantry_log.csv", "pantry_log2.csv"))
    data, names = mutate(_seed(SEEDS / seed_name), rnd, CSV_MUTATIONS, CSV_WEIGHTS, _count(rnd))
    store = "{dir}/store.sqlite"
    steps = []
    existing = rnd.random() < 0.5
    if existing:  # a store that already holds the other seed log: a failed import must leave it as it was
        other = "pantry_log2.csv" if seed_name == "pantry_log.csv" else "pantry_log.csv"
        steps.append(Step(("-q", "txx", "import", f"{{repo}}/tests/fuzz/seeds/{other}", "--store", store)))
    steps.append(Step(("-q", "txx", "import", "{dir}/log.csv", "--store", store, "--format", rnd.choice(("text", "json"))),
                      json_out=False, unchanged=store if existing else None, absent=() if existing else (store,),
                      stop_on_error=True))
    pantry = "{repo}/tests/fuzz/seeds/pantry.lisp"
    if rnd.random() < 0.15:   # the log's other reader: a chart of the measured schedule
        steps.insert(0, Step(("-q", "gantt", "--domain", pantry, "--problem", pantry, "--log", "{dir}/log.csv",
                              "--out", "{dir}/chart.svg"), absent=("{dir}/chart.svg",)))
    steps.extend((
        Step(("-q", "txx", "show", "--store", store)),
        Step(("-q", "txx", "show", "--store", store, "--format", "json"), json_out=True),
        Step(("-q", "txx", "export", "--store", store, "-o", "{dir}/export.csv"), absent=("{dir}/export.csv",)),
        Step(("-q", "evaluate", "--domain", pantry, "--problem", pantry, "--store", store, "--format", "json"),
             json_out=True),
    ))
    return Case(index, "log", seed_name, names, {"log.csv": data}, tuple(steps), "log.csv")


KINDS = ("shop2", "csv", "log")
KIND_WEIGHTS = (6, 2, 2)


def make_case(seed: int, index: int, bounded: bool = True) -> Case:
    """Case ``index`` of the corpus with ``seed``: the same bytes and commands on every machine."""
    rnd = random.Random(f"plev-fuzz:{seed}:{index}")
    kind = rnd.choices(KINDS, weights=KIND_WEIGHTS)[0]
    unbounded = rnd.random() < 0.1   # drawn always, so case i is the same input with or without ``bounded``
    if kind == "shop2":
        return shop2_case(index, rnd, bounded or not unbounded)
    if kind == "csv":
        return csv_case(index, rnd)
    return log_case(index, rnd)


def nesting_depth(data: bytes) -> int:
    """The deepest parenthesis or quote-chain nesting in ``data`` (a quote counts as one level)."""
    deepest = depth = quotes = 0
    for byte in data:
        if byte == 0x28:
            depth += 1
        elif byte == 0x29:
            depth = max(depth - 1, 0)
        quotes = quotes + 1 if byte == 0x27 else 0
        deepest = max(deepest, depth + quotes)
    return deepest
