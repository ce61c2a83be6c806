"""The house's rules, read from the source with ``ast``: arrows run one way, no circles, no imports
hidden inside functions (except the optional heavy ones, each with a comment why), commands that go
through ``plev_cli.api`` alone, and a start that loads no heavy module."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
PACKAGES = ("plev_cli", "sim")
# the repository's sim/ is installed as plev_sim (pyproject.toml's package-dir): one room, two spellings
ALIASES = {"plev_sim": "sim"}

# room → the rooms it may import (its own always allowed).  Base modules come first; plev_cli.records
# (value classes without dataclasses' cost at import) imports nothing of plev's and every room may use it.
BASE = ("plev_cli.records", "plev_cli.errors", "plev_cli.clock", "plev_cli.paths", "plev_cli.optional")
ALLOWED: dict[str, tuple[str, ...]] = {
    "plev_cli.records": (),
    "plev_cli.errors": ("plev_cli.records",),
    "plev_cli.clock": ("plev_cli.records", "plev_cli.errors"),   # the running command's --time-limit, read by every layer
    "plev_cli.paths": ("plev_cli.records", "plev_cli.errors"),
    "plev_cli.optional": ("plev_cli.records", "plev_cli.errors"),
    "plev_cli.shop2": ("plev_cli.records", "plev_cli.errors", "plev_cli.clock"),
    "plev_cli.evaluator": BASE + ("plev_cli.shop2",),
    "sim": BASE + ("plev_cli.evaluator",),
    "plev_cli.analysis": BASE + ("plev_cli.shop2", "plev_cli.evaluator"),
    "plev_cli.render": BASE + ("plev_cli.shop2", "plev_cli.evaluator", "plev_cli.analysis"),
    "plev_cli.api": BASE + ("plev_cli.shop2", "plev_cli.evaluator", "plev_cli.analysis", "plev_cli.render", "sim"),
    # a command parses options, calls the api, prints with render: it reaches nothing behind the api
    "plev_cli.commands": BASE + ("plev_cli.render", "plev_cli.api", "plev_cli"),
    "plev_cli.cli": BASE + ("plev_cli.commands", "plev_cli"),
    "plev_cli.entry": ("plev_cli",),   # the executable: plev --version, else plev_cli.cli (by name)
    "plev_cli": (),
}
# imported inside a function only because they are heavy and optional for most commands: pybullet (the
# simulator's engine, only plev execute/learn need it) and matplotlib (only --out figures).  numpy and
# plev_sim need no entry: they are imported at the top of the modules that use them, which the commands
# reach through plev_cli.api's lazy attributes and cli.py's lazy registry (below), never at start.
# importlib.metadata (a start's 0.04-0.06 s): extensions.py imports it only when an installed package
# may declare an entry point of plev.extensions, which a cheap look at sys.path decides first.
LAZY_OK = ("pybullet", "matplotlib", "importlib.metadata")
# the only modules that import by name at run time (importlib.import_module): cli.py loads the command that
# runs (entry loads cli unless the line is plev --version), plev_cli.api loads the module of the attribute
# asked for, extensions loads the user's --extensions,
# optional loads an extra's module (pybullet, matplotlib: the LAZY_OK ones) or says which extra installs it
DYNAMIC_IMPORTS = ("plev_cli.entry", "plev_cli.cli", "plev_cli.api", "plev_cli.shop2.extensions", "plev_cli.optional")
# modules a start (plev --version, plev --help, plev problems, plev find-plans) must never load
# (importlib.metadata: loaded only when an installed package may declare plev.extensions; this venv has none)
HEAVY = ("numpy", "pybullet", "matplotlib", "plev_sim", "plev_sim.world", "importlib.metadata")


def _modules() -> dict[str, Path]:
    found = {}
    for pkg in PACKAGES:
        for path in sorted((REPO / pkg).rglob("*.py")):
            parts = list(path.relative_to(REPO).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            found[".".join(parts)] = path
    return found


MODULES = _modules()


def _room(module: str) -> str:
    best = ""
    for room in ALLOWED:
        if (module == room or module.startswith(room + ".")) and len(room) > len(best):
            best = room
    return best


def _imports(module: str, path: Path) -> list[tuple[str, int, bool]]:
    """(imported module, line, inside a function?) for every plev/sim import of the file."""
    tree = ast.parse(path.read_text(), filename=str(path))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found: list[tuple[str, int, bool]] = []

    def visit(node: ast.AST, in_function: bool) -> None:
        for child in ast.iter_child_nodes(node):
            inner = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
            if isinstance(child, ast.Import):
                found.extend((_canonical(alias.name), child.lineno, in_function) for alias in child.names)
            elif isinstance(child, ast.ImportFrom):
                base = _canonical(child.module or "")
                if child.level:
                    anchor = package.split(".")[: len(package.split(".")) - child.level + 1]
                    base = ".".join(anchor + ([base] if base else []))
                names = [f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base for a in child.names]
                found.extend((n, child.lineno, in_function) for n in names)
            visit(child, inner)

    visit(tree, False)
    return found


def _canonical(name: str) -> str:
    head, dot, rest = name.partition(".")
    return ALIASES.get(head, head) + dot + rest


def _ours(name: str) -> bool:
    return name.split(".")[0] in PACKAGES


@pytest.mark.parametrize("module", sorted(MODULES))
def test_arrows_run_one_way(module):
    room = _room(module)
    assert room, f"{module} belongs to no room of the house"
    allowed = (room,) + ALLOWED[room]
    for name, line, _ in _imports(module, MODULES[module]):
        if not _ours(name):
            continue
        target = _room(name)
        ok = target in allowed or (target == "plev_cli" and name == "plev_cli")
        assert ok, f"{MODULES[module].relative_to(REPO)}:{line}: {room} may not import {name}"


@pytest.mark.parametrize("module", sorted(MODULES))
def test_no_function_level_imports(module):
    path = MODULES[module]
    lines = path.read_text().splitlines()
    for name, line, in_function in _imports(module, path):
        if not in_function:
            continue
        assert name in LAZY_OK or name.split(".")[0] in LAZY_OK, f"{path.relative_to(REPO)}:{line}: import of {name} inside a function"
        assert "#" in lines[line - 1], f"{path.relative_to(REPO)}:{line}: lazy import of {name} without a comment why"


def test_no_circles():
    graph = {m: {n for n, _, _ in _imports(m, p) if n in MODULES and n != m} for m, p in MODULES.items()}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    circles: list[list[str]] = []
    counter = [0]

    def strong(v: str) -> None:  # Tarjan, iterative enough for a few hundred modules
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                circles.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            strong(v)
    assert not circles, f"import circles: {circles}"


def test_the_rule_catches_a_wrong_arrow(tmp_path):
    """The checker itself can fail: an evaluator module importing render is reported."""
    fake = tmp_path / "bad.py"
    fake.write_text("from plev_cli.render import tables\n")
    imported = _imports("plev_cli.evaluator.bad", fake)
    assert imported and _room(imported[0][0]) == "plev_cli.render"
    assert "plev_cli.render" not in ALLOWED["plev_cli.evaluator"]


@pytest.mark.parametrize("module", sorted(MODULES))
def test_imports_by_name_only_where_the_house_says(module):
    """importlib.import_module hides an import from the rules above: only the lazy registries and
    --extensions use it."""
    tree = ast.parse(MODULES[module].read_text())
    calls = [n.lineno for n in ast.walk(tree) if isinstance(n, ast.Attribute) and n.attr == "import_module"]
    assert not calls or module in DYNAMIC_IMPORTS, f"{module}:{calls[0]}: import_module outside {DYNAMIC_IMPORTS}"


def test_the_command_rule_catches_a_command_reaching_past_the_api(tmp_path):
    fake = tmp_path / "bad.py"
    fake.write_text("from plev_cli.evaluator.pipeline import evaluate_problem\n")
    imported = _imports("plev_cli.commands.bad", fake)
    room = _room("plev_cli.commands.bad")
    assert _room(imported[0][0]) not in (room,) + ALLOWED[room]


def _loaded_after(code: str) -> list[str]:
    """The heavy modules in sys.modules after running ``code`` in a fresh interpreter."""
    probe = f"import sys\n{code}\nprint(' '.join(m for m in {HEAVY!r} if m in sys.modules))"
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=REPO, check=True)
    return done.stdout.split()


def test_importing_the_cli_loads_nothing_heavy():
    assert _loaded_after("import plev_cli.cli") == []


BASIC = "shop2_domains/basic.lisp"


@pytest.mark.parametrize("args", [["--version"], ["--help"], ["problems"], ["find-plans", BASIC, BASIC],
                                  ["find-plans", "race_restaurant", "door", "--which", "all", "--format", "json"]])
def test_a_start_that_needs_no_evaluator_loads_nothing_heavy(args):
    run = (f"import contextlib, io, plev_cli.cli\n"
           f"with contextlib.redirect_stdout(io.StringIO()):\n"
           f"    try:\n        plev_cli.cli.main({args!r})\n"
           f"    except SystemExit as e:\n        assert not e.code, e.code")
    assert _loaded_after(run) == []


def test_the_probe_sees_a_heavy_import():
    """The probe itself can fail: evaluating a problem does load numpy."""
    assert "numpy" in _loaded_after("from plev_cli import api\napi.evaluate('door')")
