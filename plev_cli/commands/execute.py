"""``plev execute`` and ``plev learn``: run plans — in the PyBullet restaurant or on your robot through an
executor command (``--executor``, docs/executor.md) — and learn their durations (the closed loop of thesis
fig. 5.2, ``plev_cli.api.execute`` / ``api.learn``): parse the options, call the library, print."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import click
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from plev_cli import api
from plev_cli.commands import common, output
from plev_cli.commands.metric_options import metric_option, prune_option
from plev_cli.commands.options import (
    F,
    FiniteRange,
    domain_option,
    durations_option,
    format_option,
    problem_option,
    resources_option,
    schedule_option,
    seed_option,
    store_option,
    unknown_option,
    world_option,
)
from plev_cli.render.json import plan_fields
from plev_cli.render.listing import plan_label
from plev_cli.render.tables import distinct_count, search_note

dt_option = click.option("--dt", "dt", type=FiniteRange(0.001, 0.2), default=0.02, show_default=True,
                         help="Physics step in simulated seconds.")
noise_option = click.option("--noise/--no-noise", "noise", default=True, show_default=True,
                            help="Seeded noise (planning time, speed jitter) so runs differ like real ones.")
executor_option = click.option(
    "--executor", "executor", default="sim", show_default=True, metavar="sim|COMMAND",
    help="What executes the plan: 'sim', the PyBullet simulator, or a command that speaks plev's executor "
    "protocol on its stdin/stdout (JSON lines; `plev docs executor`), e.g. 'python3 pretend_robot.py "
    "durations.csv'. It is started once per plan.")
executor_timeout_option = click.option(
    "--executor-timeout", "executor_timeout", type=click.FloatRange(0, min_open=True), default=300.0,
    show_default=True, metavar="SECONDS",
    help="An executor command that sends no line for this long while steps run is faulty.")
log_option = click.option("--log", "log", default=None, type=click.Path(dir_okay=False), metavar="RUN.csv",
                          help="Write the execution log (the CSV `plev txx import` reads).")


def _shared(f: F) -> F:
    for option in (noise_option, dt_option, seed_option, world_option, log_option, format_option, schedule_option,
                   unknown_option, resources_option, store_option, durations_option, domain_option, prune_option,
                   executor_timeout_option, executor_option):
        f = option(f)
    return f


def _metric(value: api.Metric | None) -> api.MetricName:
    """steps, sequential or parallel (M1, M2, M3); a deviation-aware metric has no executor."""
    return api.deterministic_name(value, "plev execute/learn")


def _progress() -> Progress:
    """A transient bar on a terminal's stderr; nothing at all when stderr is not a terminal."""
    console = Console(stderr=True, highlight=False)
    return Progress(TextColumn("{task.description}"), BarColumn(), TextColumn("{task.percentage:>3.0f}%"),
                    TimeElapsedColumn(), console=console, transient=True,
                    disable=not console.is_terminal or common.verbosity() == common.QUIET)


# --------------------------------------------------------------------------- plev execute


@click.command("execute")
@click.option("--sim", "use_sim", is_flag=True, help="The same as --executor sim (the default).")
@click.option("--plan", "plan_no", type=click.IntRange(1), default=None, metavar="N",
              help="Execute plan #N (as `plev plan` numbers them) instead of the metric's choice.")
@click.option("--gui", is_flag=True, help="Show the PyBullet GUI (runs in real time).")
@click.option("--record", "record", default=None, type=click.Path(file_okay=False), metavar="DIR",
              help="Write a top-down PNG of the driven path, a Gantt chart of the measured schedule, and "
              "report.html: the run as one self-contained page (planned and executed schedule, why the plan).")
@metric_option
@problem_option
@_shared
def execute_command(use_sim: bool, plan_no: int | None, gui: bool, record: str | None, metric: api.Metric | None,
                    problem: str | None, domain: str | None, durations: str | None, store: str | None,
                    resources: str | None, unknown: api.Unknown, schedule: api.Schedule, fmt: str, log: str | None,
                    world: str | None, seed: int, dt: float, noise: bool, prune: bool, executor: str,
                    executor_timeout: float) -> None:
    """Execute the chosen plan (or plan N) in simulation or on your robot; print predicted against measured durations.

    The simulator executes (--executor sim), or a command of yours that speaks plev's executor protocol
    (--executor 'COMMAND', `plev docs executor`). The measured durations go straight into the TXX store
    (the user's store, or --store; one transaction), so the next evaluate uses them; with --log the same
    rows are also written as a CSV that `plev txx import` reads. If the executor breaks, what it
    measured before is recorded all the same.

    A plan space of more than 10,000 decompositions (or --prune) is not enumerated: the exact
    optimiser chooses, as in `plev evaluate`, and only the metrics' choices can be executed.

    \b
    Examples:
      plev execute --sim --problem door --metric parallel --log run.csv
      plev execute --problem attend_table4 --plan 2 --store exp.sqlite --seed 3
      plev execute --problem door --schedule earliest --record out/
      plev execute --problem door --executor 'python3 pretend_robot.py pr2.csv --default 10 --scale 50' --store exp.sqlite
    """
    if use_sim and executor != api.SIM:
        raise click.UsageError("--sim and --executor name two executors: give one")
    name = _metric(metric)
    with _progress() as progress:
        task = progress.add_task("executing", total=None)
        done = api.execute(problem, plan=plan_no, metric=name, domain=domain, durations=durations, store=store,
                           resources=resources, settings=_settings(unknown, schedule, name, prune),
                           executor=executor, executor_timeout=executor_timeout, world=world, dt=dt, seed=seed,
                           noise=noise, gui=gui, log=log, record=record,
                           on_tick=lambda t, total: progress.update(task, completed=t, total=max(total, 1.0)))
    common.warn_resources(api.resource_warning(done.evaluation, resources))
    used = done.durations or api.durations_used(done.evaluation, durations, store)
    _report_execution(done, name, schedule, fmt, used)
    for picture in done.pictures:
        common.wrote(picture, "record")
    if record:
        common.wrote(api.write_report(Path(record), done, name, domain), "record")
    if done.log is not None:
        common.wrote(done.log, f"execution log, {done.recorded} rows")
    _say_recorded(done.store, done.recorded)
    if not done.succeeded:
        sys.exit(1)


def _settings(unknown: api.Unknown, schedule: api.Schedule, metric: api.MetricName, prune: bool) -> api.Settings:
    return api.Settings(unknown=unknown, schedule=schedule, prune=(metric,) if prune else ())


def _search_json(ev: api.Evaluation) -> dict[str, object] | None:
    """How the plans were found, as ``plev evaluate --format json`` says it (its ``search``)."""
    return None if ev.search is None else ev.search.to_json()


def _print_search_note(console: Console, ev: api.Evaluation) -> None:
    """The note ``plev evaluate`` prints when the plans were optimised, not enumerated."""
    note = search_note(ev)
    if note:
        console.print(note)


def _say_recorded(store: object, rows: int) -> None:
    """Where the measured rows went: the store's "wrote" line, or that there is none."""
    if store is None:
        common.inform(f"plev: recorded nowhere: --store none ({rows} measured rows not kept)")
    else:
        common.wrote(store, f"experience store, {rows} measured rows")


def _report_execution(done: api.Execution, metric: api.MetricName, mode: api.Schedule, fmt: str,
                      used: api.DurationsUsed) -> None:
    plan, ev = done.plan, done.evaluation
    predicted_total = plan.parallel_in(mode)
    by_index = {r.index: r for r in done.records}
    sim = done.executed.result if isinstance(done.executed, api.Executed) else None
    if fmt == "json":
        out = {"problem": ev.problem, "plan": plan.number, **plan_fields(plan), "metric": metric, "schedule": mode,
               "executor": done.executor, "succeeded": done.succeeded, "failure": done.failure,
               "predicted_total": predicted_total, "measured_total": done.total,
               "sim_time": None if sim is None else sim.sim_time, "wall_time": None if sim is None else sim.wall_time,
               "actions": [{"index": i + 1, "op": a.op, "args": list(a.args), "predicted": a.duration,
                            "known": a.known,
                            **({"start": by_index[i].start, "end": by_index[i].end, "measured": by_index[i].duration,
                                "outcome": by_index[i].outcome} if i in by_index else {"outcome": "not started"})}
                           for i, a in enumerate(plan.actions)],
               "search": _search_json(ev), "durations": used.to_json(),
               "recorded": {"store": None if done.store is None else str(done.store), "rows": done.recorded,
                            "log": None if done.log is None else str(done.log)}}
        click.echo(json.dumps(out, indent=2))
        return
    console = output.console()
    console.print(f"Plan {plan_label(plan)} of {distinct_count(ev)} ({api.METRIC_NAMES[metric]} {metric}), "
                  f"{mode} schedule, run {done.executed.episode.run_id}"
                  + ("" if done.executor == api.SIM else f", executed by {done.executor}"))
    table = Table(show_edge=False)
    for col in ("#", "action", "predicted", "start", "end", "measured", "outcome"):
        table.add_column(col, justify="right" if col not in ("action", "outcome") else "left")
    for i, a in enumerate(plan.actions):
        r = by_index.get(i)
        pred = f"{a.duration:.2f}" + ("" if a.known else " (unknown)")
        if r is None:
            table.add_row(str(i + 1), " ".join((a.op,) + a.args), pred, "", "", "", "not started")
        else:
            table.add_row(str(i + 1), " ".join((a.op,) + a.args), pred, f"{r.start:.2f}", f"{r.end:.2f}",
                          f"{r.duration:.2f}", r.outcome)
    console.print(table)
    diff = (f"{(done.total - predicted_total) / predicted_total * 100:+.1f} %" if predicted_total > 0
            else "nothing predicted yet")
    unknown = len(plan.unknown_actions)
    note = f", {unknown} action(s) without a duration counted as 0 s" if unknown else ""
    speed = "" if sim is None else f"; {sim.sim_time / max(sim.wall_time, 1e-9):.0f}x real time"
    console.print(f"Total: predicted {predicted_total:.2f} s{note}, measured {done.total:.2f} s ({diff}){speed}")
    if done.failure:
        console.print(f"FAILED: {done.failure}")
    _print_search_note(console, ev)
    output.say_durations(used)


# --------------------------------------------------------------------------- plev learn


@click.command("learn")
@click.option("--runs", "runs", type=click.IntRange(1), default=20, show_default=True,
              help="Rounds of plan → execute → learn.")
@click.option("--explore", "explore", type=click.Choice(["chosen", "all"]), default="chosen", show_default=True,
              help="'chosen': execute the metric's choice each round (unknown actions cost 0, so the robot "
              "explores them first); 'all': execute every distinct plan each round.")
@click.option("--seeds", "seeds", type=click.IntRange(1), default=1, show_default=True, metavar="K",
              help="Execute each round's plans under K seeds (--seed, --seed + 1, …): K measurements a round.")
@click.option("--workers", "workers", type=click.IntRange(1, 64), default=1, show_default=True,
              help="Processes that run a round's executions side by side (one physics engine each); the "
              "store and the choices are the same as with 1.")
@click.option("--problem", "problems", multiple=True, metavar="NAME|PATH",
              help="Problem name in problems/ (e.g. door) or a path; repeat it to learn several problems "
              "together (each round executes every problem's choice). Default: the shipped 'door' scenario.")
@click.option("--faults", "faults", default=None, metavar="SPEC",
              help="Run every episode under the faults of SPEC (a JSON file or text, as `plev campaign`'s), "
              "monitored and replanned; report the campaign's figures too.")
@metric_option
@_shared
def learn_command(runs: int, explore: str, seeds: int, workers: int, problems: tuple[str, ...], faults: str | None,
                  metric: api.Metric | None, domain: str | None, durations: str | None, store: str | None,
                  resources: str | None, unknown: api.Unknown, schedule: api.Schedule, fmt: str, log: str | None,
                  world: str | None, seed: int, dt: float, noise: bool, prune: bool, executor: str,
                  executor_timeout: float) -> None:
    """Repeat plan → execute → import and show how the choice and the predicted totals evolve.

    Starts from the store as it is (a missing store is an empty one: every action costs 0 until the
    robot has done it).  Default store: $PLEV_STORE or durations/experience.sqlite.

    A plan space of more than 10,000 decompositions (or --prune) is not enumerated: each round the
    exact optimiser chooses with the round's durations, as `plev evaluate` would (no --explore all).

    \b
    Examples:
      plev learn --problem door --runs 20 --store exp.sqlite
      plev learn --problem attend_table4 --runs 3 --explore all --store exp.sqlite --format json
      plev learn --problem door --problem attend_table4 --runs 5 --workers 2 --store exp.sqlite
      plev learn --problem door --runs 5 --faults '{"failures":[{"operator":"*","p":0.1}]}' --store exp.sqlite
    """
    name = _metric(metric)
    if faults is not None:
        _learn_under_faults(faults, runs, explore, seeds, workers, problems, name, domain, durations, store,
                            resources, _settings(unknown, schedule, name, prune), fmt, log, world, seed, dt, noise,
                            executor)
        return
    with _progress() as progress:
        task = progress.add_task("learning", total=None)
        learned = api.learn(problems or (None,), runs=runs, explore="all" if explore == "all" else "chosen",
                            metric=name, store=store, durations=durations, domain=domain, resources=resources,
                            settings=_settings(unknown, schedule, name, prune), executor=executor,
                            executor_timeout=executor_timeout,
                            world=world, dt=dt, seed=seed, seeds=seeds, noise=noise, workers=workers, log=log,
                            done=lambda k: progress.advance(task, k))
    for final in learned.final:
        common.warn_resources(api.resource_warning(final, resources))
    _report_learning(learned, name, fmt, [api.durations_used(f, durations, store) for f in learned.final])
    rows = sum(len(o.rows) for o in learned.outcomes)
    if log:
        common.wrote(log, f"execution log, {rows} rows")
    _say_recorded(learned.store, rows)


def _learn_under_faults(faults: str, runs: int, explore: str, seeds: int, workers: int, problems: tuple[str, ...],
                        name: api.MetricName, domain: str | None, durations: str | None, store: str | None,
                        resources: str | None, settings: api.Settings, fmt: str, log: str | None,
                        world: str | None, seed: int, dt: float, noise: bool, executor: str) -> None:
    """``plev learn --faults``: every episode a monitored, replanned mission in the simulator."""
    for given, option in ((explore != "chosen", "--explore all"), (workers > 1, "--workers"),
                          (executor != api.SIM, "--executor")):
        if given:
            raise click.UsageError(f"--faults runs the chosen plan's missions in one simulator: no {option}")
    with _progress() as progress:
        task = progress.add_task("learning under faults", total=runs * seeds * max(1, len(problems)))
        result = api.learn_under_faults(problems or (None,), faults=faults, runs=runs, metric=name, store=store,
                                        durations=durations, domain=domain, resources=resources, settings=settings,
                                        world=world, dt=dt, seed=seed, seeds=seeds, noise=noise, log=log,
                                        done=lambda k: progress.advance(task, k))
    learned = result.learning
    for final in learned.final:
        common.warn_resources(api.resource_warning(final, resources))
    _report_learning(learned, name, fmt, [api.durations_used(f, durations, store) for f in learned.final],
                     result.figures)
    rows = sum(len(o.rows) for o in learned.outcomes)
    if log:
        common.wrote(log, f"execution log, {rows} rows")
    _say_recorded(learned.store, rows)


def _report_learning(learned: api.Learning, metric: api.MetricName, fmt: str, used: list[api.DurationsUsed],
                     faults: dict[str, object] | None = None) -> None:
    """The rounds (and, under ``--faults``, the campaign's figures over the episodes: ``faults`` in JSON)."""
    docs: list[dict[str, Any]] = [_learning_json(learned, k, metric) | {"durations": u.to_json()}
                                  for k, u in enumerate(used)]
    if fmt == "json":
        store = None if learned.store is None else str(learned.store)
        shown = docs[0] if len(docs) == 1 else {"store": store, "problems": docs}
        click.echo(json.dumps(shown if faults is None else shown | {"faults": faults}, indent=2))
        return
    console = output.console()
    for doc, final, u in zip(docs, learned.final, used):
        store = "no store" if learned.store is None else f"store {learned.store}"
        table = Table(title=f"learning {doc['problem']} ({api.METRIC_NAMES[metric]} {metric}, {store})",
                      show_edge=False)
        for col in ("run", "chosen", "predicted", "measured", "unknown actions", "outcome"):
            table.add_column(col, justify="left" if col == "outcome" else "right")
        for r in doc["rounds"]:
            label = "#?" if r["plan"] is None else f"#{r['plan']}"
            table.add_row(str(r["run"]), label, f"{r['predicted']:.1f}", f"{r['measured']:.1f}",
                          str(r["unknown_actions"]), r["outcome"])
        console.print(table)
        console.print("Choices now: " + ", ".join(f"{api.METRIC_NAMES[m]} {_final_choice(final, m)}"
                                                  for m in api.METRICS))
        _print_search_note(console, final)
        output.say_durations(u)
    if faults is not None:
        console.print("Under faults (every episode; no fault-free runs beside them, so no makespan overhead):")
        for key, value in faults.items():
            if not key.startswith("makespan"):
                console.print(f"  {key:36} {value if not isinstance(value, float) else round(value, 4)}")


def _number(plan: api.PlanResult | None) -> int | None:
    return None if plan is None else plan.number


def _final_choice(final: api.Evaluation, metric: api.MetricName | api.ThesisMetric) -> str:
    """``#8``; ``none`` (no plan eligible); ``not computed`` (--prune optimised another metric)."""
    if not final.settings.computed(metric):
        return "not computed"
    chosen = final.chosen(metric)
    return "none" if chosen is None else plan_label(chosen)


def _learning_json(learned: api.Learning, k: int, metric: api.MetricName) -> dict[str, Any]:
    """One problem's rounds and final choices (``plev learn --format json``)."""
    final = learned.final[k]
    choices = {m: _number(final.chosen(m)) for m in api.METRICS}
    return {"problem": final.problem, "metric": metric, "store": None if learned.store is None else str(learned.store),
            "rounds": [{"run": r.run, "plan": r.plan, "predicted": r.predicted, "measured": r.measured,
                        "unknown_actions": r.unknown, "outcome": r.outcome, "executed": r.executed}
                       for r in learned.rounds[k]],
            "final_choices": choices, "search": _search_json(final)}
