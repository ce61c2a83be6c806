"""Which durations an evaluation used: the prior (a durations CSV, or none), the experience store (a path,
or none), and how many of the evaluated plans' distinct actions each supplied (the rest estimated or
unknown).  Every command that reads durations says it, in its text and its JSON."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from plev_cli.evaluator.choice.evaluation import Evaluation
from plev_cli.evaluator.durations.table import CSV, ESTIMATE, SOURCES, STORE, UNKNOWN_SOURCE


@dataclass(frozen=True, slots=True)
class DurationsUsed:
    prior: Path | None  # the durations CSV (None: --durations none)
    store: Path | None  # the TXX store (None: --store none)
    store_exists: bool  # False: a store that does not exist yet (nothing learned)
    actions: tuple[tuple[str, int], ...]  # (source, distinct actions of the plans it supplied), SOURCES' order

    def count(self, source: str) -> int:
        return dict(self.actions).get(source, 0)

    def to_json(self) -> dict[str, object]:
        return {"prior": None if self.prior is None else str(self.prior),
                "store": None if self.store is None else str(self.store), "store_exists": self.store_exists,
                "actions": dict(self.actions)}

    def text(self, full: bool = False) -> str:
        """One line: ``Durations: prior thesis.csv (6 actions), store exp.sqlite (2 actions)``; files by
        name (``full``: by path)."""
        def shown(path: Path) -> str:
            return str(path) if full else path.name

        prior = "prior none" if self.prior is None else f"prior {shown(self.prior)} ({_n(self.count(CSV))})"
        if self.store is None:
            store = "store none"
        elif not self.store_exists:
            store = f"store {shown(self.store)} (not there yet: nothing learned)"
        else:
            store = f"store {shown(self.store)} ({_n(self.count(STORE))})"
        rest = [f"{self.count(s)} {label}" for s, label in ((ESTIMATE, "estimated"), (UNKNOWN_SOURCE, "unknown"))
                if self.count(s)]
        return "Durations: " + ", ".join([prior, store] + rest)


def _n(count: int) -> str:
    return f"{count} action{'' if count == 1 else 's'}"


def durations_used(ev: Evaluation, prior: Path | None, store: Path | None) -> DurationsUsed:
    sources: dict[tuple[str, tuple[str, ...]], str] = {}
    for plan in ev.plans:
        for a in plan.actions:
            sources[(a.op, a.args)] = a.source
    counts = {s: 0 for s in SOURCES}
    for source in sources.values():
        counts[source] = counts.get(source, 0) + 1
    exists = store is not None and store.exists()
    return DurationsUsed(prior, store, exists, tuple((s, n) for s, n in counts.items()))
