"""``plev plan``, ``plev evaluate`` and ``plev show`` as functions: plan, cost, parallelize and choose
(thesis Algorithm 2), the ``--metric`` vocabulary, one plan inside out.  Problems and domains are shipped
names (``door``, ``race_restaurant``) or paths; ``None`` means the shipped default."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from plev_cli import paths
from plev_cli.analysis.decomposition import TreeNode, first_decomposition
from plev_cli.analysis.drives import world_geometry
from plev_cli.analysis.provenance import DurationsUsed
from plev_cli.analysis.provenance import durations_used as provenance_of
from plev_cli.analysis.views import plan_number
from plev_cli.api.vocabulary import MetricName
from plev_cli.errors import DataError, Loc
from plev_cli.evaluator.choice import metrics as metric_mod
from plev_cli.evaluator.choice.choose import Choice
from plev_cli.evaluator.choice.choose import choose as choose_by
from plev_cli.evaluator.choice.evaluation import LARGE_SPACE, Evaluation, PlanResult, Settings
from plev_cli.evaluator.choice.metrics import DEFAULT_SAMPLES, METRICS, VOCABULARY, Metric, MetricError, ThesisMetric
from plev_cli.evaluator.choice.stochastic import StochasticChoice
from plev_cli.evaluator.durations.estimate import Geometry
from plev_cli.evaluator.durations.sources import prior_path, store_or_none
from plev_cli.evaluator.parallel.parallelize import ResourceModel, load_resources
from plev_cli.evaluator.parallel.resources import fallback_warning
from plev_cli.evaluator.pipeline import Sources, evaluate_problem, plan_problem

__all__ = ["Choice", "DEFAULT_SAMPLES", "Evaluation", "Geometry", "LARGE_SPACE", "METRICS", "METRIC_NAMES",
           "Metric", "MetricError", "PlanResult", "ResourceModel", "Settings", "Shown",
           "StochasticChoice", "ThesisMetric", "TreeNode", "VOCABULARY", "choose", "deterministic_name", "evaluate",
           "parse_metric", "plan", "resource_model", "resource_warning", "show", "DurationsUsed", "durations_used", "with_deadline", "world_geometry"]


METRIC_NAMES: dict[str, str] = {m.value: m.alias for m in METRICS}  # steps → M1, sequential → M2, parallel → M3


def _sources(problem: str | None, domain: str | None, durations: str | None, store: str | None,
             resources: str | None) -> Sources:
    return Sources(problem, str(paths.resolve_domain(domain)) if domain else None, durations, store, resources)


def evaluate(problem: str | None = None, *, domain: str | None = None, durations: str | None = None,
             store: str | None = None, resources: str | None = None, settings: Settings = Settings(),
             geometry: Geometry | None = None) -> Evaluation:
    """Plan, cost, parallelize and choose (``plev evaluate``), thesis Algorithm 2.

    ``durations`` (a CSV, ``"none"`` for no prior) and ``store`` (a TXX store) are where the durations
    come from (docs/txx.md); ``resources``: the robot's resource model; ``settings``: the unknown-action
    policy, the schedule the parallel metric uses, which metrics to optimise exactly (``prune``);
    ``geometry`` (:func:`world_geometry`): estimate unknown drives from their path lengths.
    ``ev.chosen(metric)`` is each metric's plan (``"steps"``, ``"sequential"``, ``"parallel"``)."""
    return evaluate_problem(_sources(problem, domain, durations, store, resources), settings, world=geometry)


def plan(problem: str | None = None, *, domain: str | None = None, durations: str | None = None,
         store: str | None = None, resources: str | None = None, settings: Settings = Settings(),
         geometry: Geometry | None = None) -> list[PlanResult]:
    """Every distinct plan, sorted by parallel duration as ``plev plan`` lists them (arguments as
    :func:`evaluate`'s)."""
    return evaluate(problem, domain=domain, durations=durations, store=store, resources=resources,
                    settings=settings, geometry=geometry).ranking()


def parse_metric(text: str, where: str = "--metric") -> Metric:
    """``"M3"``, ``"parallel"``, ``"quantile:0.95"``, ``"deadline:50"`` → a Metric (:data:`VOCABULARY`);
    anything else raises :class:`MetricError` located at ``where``."""
    return metric_mod.parse_metric(text, where)


def with_deadline(metric: Metric | None, deadline: float | None) -> Metric | None:
    """``--deadline D``: ``deadline:D``; given with a different ``metric`` it is a MetricError."""
    return metric_mod.with_deadline(metric, deadline)


def deterministic_name(metric: Metric | None, command: str) -> MetricName:
    """The metric's name for what chooses by M1–M3 only (default ``parallel``), else a MetricError
    naming ``command``."""
    name = metric_mod.thesis_metric(metric, command)
    return "steps" if name == "steps" else "sequential" if name == "sequential" else "parallel"


def choose(ev: Evaluation, metric: Metric | str = "parallel", samples: int = DEFAULT_SAMPLES,
           seed: int = 0) -> Choice:
    """The plan ``metric`` (a Metric or its text) chooses among ``ev``'s plans; a deviation-aware metric
    also scores every eligible plan (Monte Carlo with ``samples`` and ``seed`` where no closed form
    exists)."""
    return choose_by(ev, parse_metric(metric) if isinstance(metric, str) else metric, samples, seed)


def resource_model(path: str | Path | None = None) -> ResourceModel:
    """The robot's resource model (``--resources``; default the shipped durations/resources.json)."""
    return load_resources(path)


def durations_used(ev: Evaluation, durations: str | None = None, store: str | None = None) -> DurationsUsed:
    """Which durations ``ev`` was evaluated with (the ``durations`` and ``store`` given to :func:`evaluate`):
    the prior CSV (None: ``"none"``), the store (None: ``"none"``) and how many of its plans' distinct
    actions each supplied."""
    return provenance_of(ev, prior_path(durations), store_or_none(store))


def resource_warning(ev: Evaluation, resources: str | Path | None = None) -> str | None:
    """One line naming the operators of ``ev``'s plans that hold every resource only because the resource
    model (``resources``; default the shipped one) does not list them — or None when there are none."""
    return fallback_warning(load_resources(resources), {a.op for p in ev.plans for a in p.actions})


@dataclass(frozen=True, slots=True)
class Shown:
    """One plan inside out (``plev show``): its evaluation, the plan, how the planner decomposed the
    tasks into it (task → method and branch → subtasks), and the resource model its schedule uses."""

    evaluation: Evaluation
    plan: PlanResult
    roots: tuple[TreeNode, ...]
    model: ResourceModel


def show(problem: str | None = None, number: int = 1, *, domain: str | None = None, durations: str | None = None,
         store: str | None = None, resources: str | None = None, settings: Settings = Settings()) -> Shown:
    """Plan ``number`` (as ``plev plan`` numbers the distinct plans, from 1) of ``problem``; a number the
    problem does not have raises :class:`plev_cli.errors.DataError`."""
    sources = _sources(problem, domain, durations, store, resources)
    planned = plan_problem(sources)
    ev = evaluate_problem(sources, settings, planned=planned)
    chosen = next((p for p in ev.plans if plan_number(p) == number), None)
    roots = first_decomposition(planned.loaded, number) if chosen is not None else None
    if chosen is None or roots is None:
        raise DataError(f"{ev.problem} has {len(ev.plans)} distinct plans; there is no plan #{number}",
                        Loc("--plan", 1, 1))
    return Shown(ev, chosen, roots, load_resources(resources))
