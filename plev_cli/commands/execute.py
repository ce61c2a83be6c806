"""``plev execute`` and ``plev learn``: run plans in the PyBullet restaurant and learn their durations
(the closed loop of thesis fig. 5.2: plan → evaluate → execute → TXX → plan ...)."""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from pathlib import Path

import click
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from plev_cli.evaluator import durations as durations_mod
from plev_cli.analysis import gantt as gantt_mod
from plev_cli.evaluator.parallel import load_resources
from plev_cli.errors import Loc, PlanningError
from plev_cli.evaluator.evaluate import METRIC_NAMES, METRICS, SCHEDULE_MODES, Evaluation, PlanResult, Settings
from plev_cli.evaluator.pipeline import Planned, Sources, evaluate_problem, plan_problem
from plev_cli.commands.options import domain_option, durations_option, format_option, metric_option, problem_option, seed_option, \
    store_option, unknown_option, world_option

schedule_option = click.option(
    "--schedule", "schedule", type=click.Choice(SCHEDULE_MODES), default="nested", show_default=True,
    help="'nested': run the thesis's sequential/parallel lists; 'earliest': run the dependency graph "
    "(every action starts when its predecessors are done).")
dt_option = click.option("--dt", "dt", type=click.FloatRange(0.001, 0.2), default=0.02, show_default=True,
                         help="Physics step in simulated seconds.")
noise_option = click.option("--noise/--no-noise", "noise", default=True, show_default=True,
                            help="Seeded noise (planning time, speed jitter) so runs differ like real ones.")
log_option = click.option("--log", "log", default=None, type=click.Path(dir_okay=False), metavar="RUN.csv",
                          help="Write the execution log (the CSV `plev txx import` reads).")


def _shared(f):
    for option in (noise_option, dt_option, seed_option, world_option, log_option, format_option, schedule_option,
                   unknown_option, store_option, durations_option, domain_option, problem_option):
        f = option(f)
    return f


def _metric(value: str) -> str:
    name = value.lower()
    aliases = {METRIC_NAMES[m].lower(): m for m in METRICS}
    name = aliases.get(name, name)
    if name not in METRICS:
        raise click.BadParameter(f"{value!r} is not one of {', '.join(METRICS)} (or M1, M2, M3)",
                                 param_hint="--metric")
    return name


# --------------------------------------------------------------------------- planning once, costing often


@dataclass(frozen=True, slots=True)
class Pipeline:
    """The problem's plans, found once; evaluated again (evaluate.evaluate_problem) whenever the durations
    change."""

    sources: Sources
    planned: Planned
    settings: Settings

    @classmethod
    def load(cls, problem: str | None, domain: str | None, settings: Settings) -> "Pipeline":
        sources = Sources(problem, domain)
        return cls(sources, plan_problem(sources), settings)

    @property
    def problem_path(self) -> Path:
        return self.planned.loaded.problem_path

    @property
    def n_plans(self) -> int:
        return len(self.planned.effects)

    def evaluate(self, table) -> Evaluation:
        return evaluate_problem(self.sources, self.settings, table=table, planned=self.planned)

    def atoms(self):
        return [tuple(str(x) for x in fact) for fact in self.planned.loaded.problem.state]


def _table(durations: str | None, store: str | None):
    """The durations to evaluate with; a store that does not exist yet is an empty one."""
    if store is not None and not Path(store).exists():
        return durations_mod.load_csv(durations) if durations else durations_mod.DurationTable({})
    return durations_mod.load_table(durations, store)


# --------------------------------------------------------------------------- running one plan


@dataclass(frozen=True, slots=True)
class Execution:
    plan: PlanResult
    result: object  # sim.executor.ExecutionResult
    run_id: str
    rows: tuple  # CSV rows of sim.log


def _predecessors(plan: PlanResult, mode: str):
    from sim.executor import nested_predecessors

    n = len(plan.actions)
    if mode == "earliest":
        return [frozenset(plan.graph.preds(j)) for j in range(n)]
    return nested_predecessors(plan.schedule, n)


def _execute(sim, pipe: Pipeline, plan: PlanResult, mode: str, seed: int, run: int, noise: bool,
             on_tick=None, trace_every: int = 0) -> Execution:
    from sim import log as simlog
    from sim.scenario import initial_state

    where = Loc(str(pipe.problem_path))
    sim.validate(plan.steps, Loc(sim.world.source))
    init = initial_state(pipe.atoms(), sim.world, where)
    result = sim.run(plan.steps, _predecessors(plan, mode), init, seed=seed, run=run, noise=noise, on_tick=on_tick,
                     trace_every=trace_every)
    run_id = f"{pipe.problem_path.stem}/seed{seed}/run{run}/plan{plan.index + 1}"
    return Execution(plan, result, run_id, tuple(simlog.rows(result.records, run_id)))


def _log_rows(rows) -> list:
    return [durations_mod.LogRow(op, tuple(args.split()), outcome, float(start), float(end), None, run)
            for op, args, start, end, outcome, _d, run in rows]


def _progress(console: Console) -> Progress:
    return Progress(TextColumn("{task.description}"), BarColumn(), TextColumn("{task.percentage:>3.0f}%"),
                    TimeElapsedColumn(), console=console, transient=True)


# --------------------------------------------------------------------------- plev execute


@click.command("execute")
@click.option("--sim/--no-sim", "use_sim", default=True, show_default=True,
              help="Execute in the PyBullet simulator (the only executor plev has).")
@click.option("--plan", "plan_no", type=click.IntRange(1), default=None, metavar="N",
              help="Execute plan #N (as `plev plan` numbers them) instead of the metric's choice.")
@click.option("--gui", is_flag=True, help="Show the PyBullet GUI (runs in real time).")
@click.option("--record", "record", default=None, type=click.Path(file_okay=False), metavar="DIR",
              help="Write a top-down PNG of the driven path and a Gantt chart of the measured schedule.")
@metric_option
@_shared
def execute_command(use_sim, plan_no, gui, record, metric, problem, domain, durations, store, unknown, schedule,
                    fmt, log, world, seed, dt, noise):
    """Execute the chosen plan (or plan N) in simulation; print predicted against measured durations.

    With --store the measured durations go straight into the TXX store (one transaction);
    with --log the same rows are written as a CSV that `plev txx import` reads.

    \b
    Examples:
      plev execute --sim --problem door --metric parallel --log run.csv
      plev execute --problem attend_table4 --plan 2 --store exp.sqlite --seed 3
      plev execute --problem door --schedule earliest --record out/
    """
    from sim.executor import Simulator
    from sim.world import load_world

    if not use_sim:
        raise click.UsageError("only the simulator can execute plans (use --sim)")
    metric = _metric(metric)
    settings = Settings(unknown=unknown, schedule=schedule)
    pipe = Pipeline.load(problem, domain, settings)
    ev = pipe.evaluate(_table(durations, store))
    plan = _pick(ev, metric, plan_no)
    w = load_world(world)
    err = Console(stderr=True, highlight=False)
    with Simulator(w, dt=dt, gui=gui, realtime=gui) as sim:
        with _progress(err) as progress:
            task = progress.add_task("executing", total=max(plan.parallel(schedule), 1.0))
            done = _execute(sim, pipe, plan, schedule, seed, 0, noise,
                            on_tick=lambda t: progress.update(task, completed=t),
                            trace_every=max(1, round(0.1 / dt)) if record else 0)
    _save(done, log, store)
    if record:
        from sim.record import write_record

        model = load_resources()  # the record's Gantt: the lanes of plev gantt, measured bars below
        write_record(Path(record), w, done.result, plan, f"{ev.problem} plan #{plan.index + 1}",
                     gantt_mod.record_drawer(ev.problem, plan, schedule, model.holds, model.resources,
                                             done.result.records))
    _report_execution(done, plan, ev, metric, schedule, fmt)
    if not done.result.succeeded:
        sys.exit(1)


def _pick(ev: Evaluation, metric: str, plan_no: int | None) -> PlanResult:
    if plan_no is not None:
        if plan_no > len(ev.plans):
            raise click.BadParameter(f"the problem has {len(ev.plans)} distinct plans", param_hint="--plan")
        return ev.plans[plan_no - 1]
    chosen = ev.chosen(metric)
    if chosen is None:
        raise PlanningError(f"no plan is eligible for {METRIC_NAMES[metric]} (every plan has an action without a "
                            f"duration; use --unknown zero)", Loc(ev.problem))
    return chosen


def _save(done: Execution, log: str | None, store: str | None) -> None:
    """The log first (atomically), then the store (one transaction): both get exactly the same rows."""
    from sim import log as simlog

    if log:
        simlog.write(log, done.rows)
    if store:
        durations_mod.TxxStore(store).record(_log_rows(done.rows))


def _report_execution(done: Execution, plan: PlanResult, ev: Evaluation, metric: str, mode: str, fmt: str) -> None:
    res = done.result
    predicted_total = plan.parallel(mode)
    by_index = {r.index: r for r in res.records}
    if fmt == "json":
        out = {"problem": ev.problem, "plan": plan.index + 1, "metric": metric, "schedule": mode,
               "succeeded": res.succeeded, "failure": res.failure, "predicted_total": predicted_total,
               "measured_total": res.total, "sim_time": res.sim_time, "wall_time": res.wall_time,
               "actions": [{"index": i + 1, "op": a.op, "args": list(a.args), "predicted": a.duration,
                            "known": a.known,
                            **({"start": by_index[i].start, "end": by_index[i].end, "measured": by_index[i].duration,
                                "outcome": by_index[i].outcome} if i in by_index else {"outcome": "not started"})}
                           for i, a in enumerate(plan.actions)]}
        click.echo(json.dumps(out, indent=2))
        return
    console = Console(highlight=False, soft_wrap=True)
    console = Console(highlight=False, soft_wrap=True, width=max(console.width, 150))
    console.print(f"Plan #{plan.index + 1} of {len(ev.plans)} ({METRIC_NAMES[metric]} {metric}), "
                  f"{mode} schedule, run {done.run_id}")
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
    diff = (f"{(res.total - predicted_total) / predicted_total * 100:+.1f} %" if predicted_total > 0
            else "nothing predicted yet")
    unknown = len(plan.unknown_actions)
    note = f", {unknown} action(s) without a duration counted as 0 s" if unknown else ""
    console.print(f"Total: predicted {predicted_total:.2f} s{note}, measured {res.total:.2f} s ({diff}); "
                  f"{res.sim_time / max(res.wall_time, 1e-9):.0f}x real time")
    if res.failure:
        console.print(f"FAILED: {res.failure}")


# --------------------------------------------------------------------------- plev learn


@dataclass(frozen=True, slots=True)
class Round:
    run: int
    plan: int  # 1-based
    predicted: float
    measured: float
    unknown: int
    outcome: str
    executed: int


@click.command("learn")
@click.option("--runs", "runs", type=click.IntRange(1), default=20, show_default=True,
              help="Rounds of plan → execute → learn.")
@click.option("--explore", "explore", type=click.Choice(["chosen", "all"]), default="chosen", show_default=True,
              help="'chosen': execute the metric's choice each round (unknown actions cost 0, so the robot "
              "explores them first); 'all': execute every distinct plan each round.")
@metric_option
@_shared
def learn_command(runs, explore, metric, problem, domain, durations, store, unknown, schedule, fmt, log, world, seed,
                  dt, noise):
    """Repeat plan → execute → import and show how the choice and the predicted totals evolve.

    Starts from the store as it is (a missing store is an empty one: every action costs 0 until the
    robot has done it).  Default store: $PLEV_STORE or durations/experience.sqlite.

    \b
    Examples:
      plev learn --problem door --runs 20 --store exp.sqlite
      plev learn --problem attend_table4 --runs 3 --explore all --store exp.sqlite --format json
    """
    from sim.executor import Simulator
    from sim.world import load_world

    metric = _metric(metric)
    store = store or str(durations_mod.default_store_path())
    settings = Settings(unknown=unknown, schedule=schedule)
    pipe = Pipeline.load(problem, domain, settings)
    w = load_world(world)
    rounds: list[Round] = []
    all_rows: list = []
    err = Console(stderr=True, highlight=False)
    per_round = pipe.n_plans if explore == "all" else 1
    with Simulator(w, dt=dt) as sim, _progress(err) as progress:
        task = progress.add_task("learning", total=runs * per_round)
        for run in range(runs):
            ev = pipe.evaluate(_table(durations, store))
            chosen = _pick(ev, metric, None)
            todo = list(ev.plans) if explore == "all" else [chosen]
            measured, round_rows = {}, []
            for plan in todo:
                done = _execute(sim, pipe, plan, schedule, seed, run, noise)
                round_rows.extend(done.rows)
                measured[plan.index] = done.result
                progress.advance(task)
            durations_mod.TxxStore(store).record(_log_rows(round_rows))  # one transaction per round
            all_rows.extend(round_rows)
            res = measured[chosen.index]
            rounds.append(Round(run + 1, chosen.index + 1, chosen.value(metric, schedule) if metric != "steps"
                                else chosen.parallel(schedule), res.total, len(chosen.unknown_actions),
                                "success" if res.succeeded else (res.failure or "failure"), len(todo)))
    if log:
        from sim import log as simlog

        simlog.write(log, all_rows)
    final = pipe.evaluate(_table(durations, store))
    _report_learning(rounds, final, metric, schedule, store, fmt)


def _report_learning(rounds: list[Round], final: Evaluation, metric: str, mode: str, store: str, fmt: str) -> None:
    choices = {m: (None if final.chosen(m) is None else final.chosen(m).index + 1) for m in METRICS}
    if fmt == "json":
        click.echo(json.dumps({"problem": final.problem, "metric": metric, "store": store,
                               "rounds": [{"run": r.run, "plan": r.plan, "predicted": r.predicted,
                                           "measured": r.measured, "unknown_actions": r.unknown,
                                           "outcome": r.outcome, "executed": r.executed} for r in rounds],
                               "final_choices": choices}, indent=2))
        return
    console = Console(highlight=False, soft_wrap=True)
    table = Table(title=f"learning {final.problem} ({METRIC_NAMES[metric]} {metric}, store {store})", show_edge=False)
    for col in ("run", "chosen", "predicted", "measured", "unknown actions", "outcome"):
        table.add_column(col, justify="left" if col == "outcome" else "right")
    for r in rounds:
        table.add_row(str(r.run), f"#{r.plan}", f"{r.predicted:.1f}", f"{r.measured:.1f}", str(r.unknown), r.outcome)
    console.print(table)
    console.print("Choices now: " + ", ".join(
        f"{METRIC_NAMES[m]} #{choices[m]}" if choices[m] else f"{METRIC_NAMES[m]} none" for m in METRICS))
