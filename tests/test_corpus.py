"""The differential corpus (tests/corpus, issue 17): public SHOP2/SHOP3 files exactly as their authors
left them, each problem's plans recorded from SHOP3 4.3.1.  The files themselves are not in this
repository: each source of manifest.json is a git checkout that the user provides (tests/corpus/README.md),
found by PLEV_CORPUS_<SOURCE> (e.g. PLEV_CORPUS_SHOP3) or as PLEV_CORPUS_DIR/<source>."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from test_conformance import _problems, _program, same_value

from plev_cli.errors import PlanningError, PlevError
from plev_cli.shop2.search import SearchOptions, cost_json, find_plans, step_json

CORPUS = Path(__file__).resolve().parent / "corpus"
DIR_ENV = "PLEV_CORPUS_DIR"


def _manifest() -> dict:
    return json.loads((CORPUS / "manifest.json").read_text())


def _entries() -> list[dict]:
    return _manifest()["entries"]


def source_env(source: str) -> str:
    """The environment variable naming one source's checkout: PLEV_CORPUS_SHOP3 for ``shop3``."""
    return "PLEV_CORPUS_" + "".join(c if c.isalnum() else "_" for c in source).upper()


def _checkout(source: str) -> Path | None:
    own = os.environ.get(source_env(source))
    if own:
        return Path(own)
    folder = os.environ.get(DIR_ENV)
    if folder and (Path(folder) / source).is_dir():
        return Path(folder) / source
    return None


def _plans(root: Path, entry: dict, which: str, encoding: str) -> list:
    program = _program(str(root / entry["domain_file"]))
    problem = _problems(str(root / entry["problem_file"]))[entry["problem"]]
    return list(find_plans(program, problem, SearchOptions(which=which, encoding=encoding)))


def test_every_entry_has_a_recording():
    manifest = _manifest()
    entries = manifest["entries"]
    assert len(entries) >= 150
    files = {(e["source"], e["domain_file"]) for e in entries} | {(e["source"], e["problem_file"]) for e in entries}
    assert len(files) >= 20
    assert len({e["id"] for e in entries}) == len(entries)
    for e in entries:
        assert e["source"] in manifest["sources"]
        exp = json.loads((CORPUS / "expected" / f"{e['id']}.json").read_text())
        assert (exp["problem"], exp["problem_file"]) == (e["problem"], e["problem_file"])
        assert exp["plan_count"] == len(exp["plans"])
        assert exp["status"] in ("complete", "error")


def test_at_least_150_entries_from_20_files_match():
    """The acceptance figure: entries that plev must match (not refused), and the files they come from."""
    matching = [e for e in _entries() if "refused" not in e]
    assert len(matching) >= 150
    assert len({(e["source"], e["domain_file"]) for e in matching}
               | {(e["source"], e["problem_file"]) for e in matching}) >= 20


@pytest.mark.parametrize("encoding", ["indexed", "plain"])
@pytest.mark.parametrize("entry", _entries(), ids=lambda e: e["id"])
def test_matches_shop3(entry, encoding):
    root = _checkout(entry["source"])
    if root is None:
        pytest.skip(f"no checkout of source {entry['source']}: set {source_env(entry['source'])} or {DIR_ENV} "
                    f"(see tests/corpus/README.md)")
    exp = json.loads((CORPUS / "expected" / f"{entry['id']}.json").read_text())
    if "refused" in entry:   # plev refuses the file by policy (README): one line, saying why
        with pytest.raises(PlevError) as refusal:
            _plans(root, entry, exp["which"], encoding)
        assert entry["refused"] in str(refusal.value) and "\n" not in str(refusal.value)
        return
    if exp["status"] == "error":   # SHOP3 signalled an error while planning: plev must stop with one too
        with pytest.raises(PlanningError):
            _plans(root, entry, exp["which"], encoding)
        return
    plans = _plans(root, entry, exp["which"], encoding)
    assert len(plans) == exp["plan_count"], f"{len(plans)} plans, SHOP3 found {exp['plan_count']}"
    for n, (got, want) in enumerate(zip(plans, exp["plans"])):
        assert [step_json(s) for s in got.steps] == want["steps"], f"plan {n}: steps differ from SHOP3's"
        assert same_value([cost_json(c) for c in got.costs], want["costs"]), f"plan {n}: costs differ"
        assert same_value(cost_json(got.total_cost), want["total_cost"]), f"plan {n}: total cost differs"
