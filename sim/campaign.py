"""The simulator as the closed loop's executor (``plev_cli.evaluator.loop.Executor``): episodes in, measured
records and log rows out — in one process, or spread over worker processes (the physics engine is per
process), with the same result either way.

Why the same: an episode's outcome depends only on the episode (its steps, predecessors, initial facts,
seed and run): each run starts from a reset scene (robot joints, objects) and draws its noise from
``(seed, run, step)``.  The workers only change where an episode runs; the outcomes come back in the
batch's order.

Campaigns under faults (``plev campaign``): :func:`fault_campaign` runs missions with the replanning loop
(``plev_cli.evaluator.replan``) on the simulator with faults (:mod:`sim.faults`), each beside the same run
without faults, and :func:`summary` gives the figures.
"""

from __future__ import annotations

import math
import multiprocessing
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from typing import Literal

from plev_cli.errors import Loc, PlevError
from plev_cli.evaluator.choice.evaluation import Settings
from plev_cli.evaluator.choice.metrics import ThesisLike
from plev_cli.evaluator.durations.sources import LogRow
from plev_cli.evaluator.durations.table import DurationTable
from plev_cli.evaluator.loop import Episode
from plev_cli.evaluator.pipeline import Loaded
from plev_cli.evaluator.replan import Mission, fly
from plev_cli.optional import need

from . import log as simlog
from .executor import DEFAULT_DT, ExecutionResult, Simulator
from .faults import FaultSpec, FaultySim
from .scenario import initial_state
from .stepper import ActionRecord
from .world import World, load_world


@dataclass(frozen=True, slots=True)
class Executed:
    """One executed episode (a ``loop.Outcome``): the simulator's records and the log rows of them."""

    episode: Episode
    result: ExecutionResult
    log: tuple[tuple[str, ...], ...]  # CSV rows of sim.log, what ``--log`` writes

    @property
    def rows(self) -> tuple[LogRow, ...]:
        """The same rows for the store: times as the log writes them (so a log imported later is the same)."""
        return tuple(simlog.experience(self.result.records, self.episode.run_id))

    @property
    def total(self) -> float:
        return self.result.total

    @property
    def succeeded(self) -> bool:
        return self.result.succeeded

    @property
    def failure(self) -> str | None:
        return self.result.failure


class SimExecutor:
    """Episodes one after another in one simulator (one PyBullet client)."""

    def __init__(self, world: World, dt: float = DEFAULT_DT, gui: bool = False):
        self.simulator = Simulator(world, dt=dt, gui=gui, realtime=gui)

    def close(self) -> None:
        self.simulator.close()

    def __enter__(self) -> SimExecutor:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def run(self, episode: Episode, on_tick: Callable[[float], None] | None = None,
            trace_every: int = 0) -> Executed:
        """One episode; ``on_tick(t)`` after every physics step, the base's trace every ``trace_every`` steps."""
        sim = self.simulator
        sim.validate(episode.steps, Loc(sim.world.source))
        init = initial_state(episode.facts, sim.world, Loc(episode.problem))
        result = sim.run(episode.steps, episode.predecessors, init, seed=episode.seed, run=episode.run,
                         noise=episode.noise, on_tick=on_tick, trace_every=trace_every)
        return Executed(episode, result, tuple(simlog.rows(result.records, episode.run_id)))

    def execute(self, episodes: Sequence[Episode], done: Callable[[int], None] | None = None) -> list[Executed]:
        out = []
        for episode in episodes:
            out.append(self.run(episode))
            if done is not None:
                done(1)
        return out


class Workers:
    """Episodes spread over ``n`` worker processes, each with its own simulator of the same world.

    Episode k of a batch goes to worker k mod n; the outcomes are returned in the batch's order.  A user
    error in a worker (say, a step the simulator has no command for) is raised here, as in one process."""

    def __init__(self, world: World, dt: float = DEFAULT_DT, n: int = 2):
        if n < 2:
            raise ValueError(f"Workers needs at least 2 processes, not {n}")
        need("pybullet")  # here, not as a worker's early death, when the sim extra is missing
        context = multiprocessing.get_context("spawn")  # a fresh interpreter: no physics client inherited
        self.connections: list[Connection] = []
        self.processes: list[multiprocessing.process.BaseProcess] = []
        for _ in range(n):
            mine, theirs = context.Pipe()
            process = context.Process(target=_serve, args=(theirs, world.source, dt), daemon=True)
            process.start()
            theirs.close()
            self.connections.append(mine)
            self.processes.append(process)

    def close(self) -> None:
        for connection in self.connections:
            try:
                connection.send(None)
            except (BrokenPipeError, OSError):
                pass
        for process in self.processes:
            process.join(timeout=10)
            if process.is_alive():
                process.terminate()
        for connection in self.connections:
            connection.close()

    def __enter__(self) -> Workers:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def execute(self, episodes: Sequence[Episode], done: Callable[[int], None] | None = None) -> list[Executed]:
        n = len(self.connections)
        share = [list(range(k, len(episodes), n)) for k in range(n)]
        for connection, indices in zip(self.connections, share):
            connection.send([episodes[i] for i in indices])
        results: list[Executed | None] = [None] * len(episodes)
        pending = {connection: list(indices) for connection, indices in zip(self.connections, share) if indices}
        error: PlevError | None = None
        while pending:
            for ready in wait(list(pending)):
                connection = _own(ready, pending)
                message = _receive(connection)
                todo = pending[connection]
                if message[0] == "error":
                    error = error or _rebuild(message[1])
                    del pending[connection]
                    continue
                results[todo.pop(0)] = message[1]
                if done is not None:
                    done(1)
                if not todo:
                    del pending[connection]
        if error is not None:
            raise error
        return [r for r in results if r is not None]


def _own(ready: object, pending: dict[Connection, list[int]]) -> Connection:
    """The connection ``wait`` found ready (it returns the objects it was given, typed loosely)."""
    for connection in pending:
        if connection is ready:
            return connection
    raise ValueError(f"wait returned {ready!r}, which is not a pending connection")


def _receive(connection: Connection) -> Message:
    try:
        return connection.recv()
    except EOFError:
        return "error", (PlevError, "a simulator worker process ended unexpectedly", None)


ErrorParts = tuple[type[PlevError], str, Loc | None]  # a worker's user error, as sent over the pipe
Message = tuple[Literal["done"], Executed] | tuple[Literal["error"], ErrorParts]  # what a worker sends


def _rebuild(parts: ErrorParts) -> PlevError:
    kind, message, loc = parts
    return kind(message, loc)


def _serve(connection: Connection, world_source: str, dt: float) -> None:
    """A worker's life: one simulator, batches of episodes in, one message per episode out, until None."""
    with SimExecutor(load_world(world_source), dt) as executor:
        while (batch := connection.recv()) is not None:
            try:
                for episode in batch:
                    connection.send(("done", executor.run(episode)))
            except PlevError as e:  # sent as its parts: the exception's pickle would lose the location
                connection.send(("error", (type(e), e.message, e.loc)))


# --------------------------------------------------------------------------- campaigns under faults


@dataclass(frozen=True, slots=True)
class FaultRun:
    """One mission under faults (``plev campaign``), beside the same problem and seed without faults."""

    problem: str
    seed: int
    mission: Mission
    baseline: float | None  # the fault-free makespan (None: the fault-free run failed too)
    faults: tuple[tuple[float, str], ...]  # what the simulator made go wrong, when
    clean: bool  # nothing left running, every Start answered by one Done

    @property
    def plan_existed(self) -> bool:
        """False when the mission ended because no plan from the observed state exists."""
        return self.mission.succeeded or not self.mission.reason.startswith("no plan")


def fault_mission(simulator: Simulator, loaded: Loaded, table: DurationTable, spec: FaultSpec, seed: int,
                  settings: Settings, metric: ThesisLike, run: int = 0, noise: bool = True) -> tuple[Mission, FaultySim]:
    """One mission of the loaded problem in the simulator under ``spec`` (seed ``seed``, run ``run``)."""
    init = initial_state([tuple(f) for f in loaded.problem.state], simulator.world, Loc(str(loaded.problem_path)))
    executor = FaultySim(simulator, init, spec, seed=seed, run=run, noise=noise)
    mission = fly(loaded, table, executor, settings, metric)
    executor.close()
    return mission, executor


def fault_run(simulator: Simulator, loaded: Loaded, table: DurationTable, spec: FaultSpec, seed: int,
              settings: Settings, metric: ThesisLike, run: int = 0, noise: bool = True,
              baseline: bool = True) -> FaultRun:
    """One mission under ``spec``, with (``baseline``) the same problem, seed and run without faults."""
    mission, executor = fault_mission(simulator, loaded, table, spec, seed, settings, metric, run, noise)
    clean = not executor.running and executor.attempts == len(mission.executed)
    faults = tuple(executor.faults)
    free = fault_mission(simulator, loaded, table, FaultSpec(), seed, settings, metric, run, noise)[0] \
        if baseline else None
    return FaultRun(loaded.problem_name, seed, mission, free.end if free is not None and free.succeeded else None,
                    faults, clean)


def fault_campaign(problems: Sequence[Loaded], table: DurationTable, spec: FaultSpec, runs: int, seed: int,
                   world: World, settings: Settings, metric: ThesisLike, dt: float = DEFAULT_DT,
                   done: Callable[[int], None] | None = None) -> list[FaultRun]:
    """``runs`` missions, run k of problem k mod len(problems) under seed ``seed + k``, each beside the
    same problem and seed without faults (the makespan overhead); reproducible for a seed."""
    out: list[FaultRun] = []
    with Simulator(world, dt) as simulator:
        for k in range(runs):
            out.append(fault_run(simulator, problems[k % len(problems)], table, spec, seed + k, settings, metric))
            if done is not None:
                done(1)
    return out


def fault_records(run: FaultRun) -> list[ActionRecord]:
    """Every attempt of the mission as the simulator's records (outcome ``success`` or ``failure``: a
    cancelled attempt did not complete), in the order they ended."""
    return [ActionRecord(x.step, x.action.split()[0], tuple(x.action.split()[1:]), x.start, x.end,
                         "success" if x.outcome == "succeeded" else "failure", x.message)
            for x in run.mission.executed]


def fault_rows(runs: Sequence[FaultRun]) -> list[LogRow]:
    """Every attempt the missions measured, as rows for the TXX store (times rounded as a log writes them;
    run ``campaign/PROBLEM/seedS``).  A cancelled attempt did not complete: it is stored as a failure."""
    return [row for r in runs for row in simlog.experience(fault_records(r), f"campaign/{r.problem}/seed{r.seed}")]


def summary(runs: Sequence[FaultRun]) -> dict[str, object]:
    """The campaign's figures: success rate (of all runs, and of those where a plan from the observed state
    existed), replans per run, detection-to-new-plan latency p50/p95 (seconds; wall clock, and this process's
    CPU time), makespan overhead."""
    possible = [r for r in runs if r.plan_existed]
    latencies = sorted(x for r in runs for x in r.mission.latencies)
    cpu = sorted(x for r in runs for x in r.mission.cpu_latencies)
    pairs = [(r.mission.end, r.baseline) for r in runs if r.mission.succeeded and r.baseline]
    overhead = [end / base - 1.0 for end, base in pairs]
    return {"runs": len(runs), "succeeded": sum(r.mission.succeeded for r in runs),
            "success_rate": _ratio(sum(r.mission.succeeded for r in runs), len(runs)),
            "plan_existed": len(possible),
            "success_rate_where_a_plan_existed": _ratio(sum(r.mission.succeeded for r in possible), len(possible)),
            "clean": sum(r.clean for r in runs),
            "replans_per_run": _ratio(sum(r.mission.replans for r in runs), len(runs)),
            "replans": len(latencies),
            "latency_p50": _quantile(latencies, 0.50), "latency_p95": _quantile(latencies, 0.95),
            "latency_cpu_p50": _quantile(cpu, 0.50), "latency_cpu_p95": _quantile(cpu, 0.95),
            "makespan_overhead_mean": _ratio(sum(overhead), len(overhead)),
            "makespan_faulty": sum(e for e, _ in pairs), "makespan_fault_free": sum(b for _, b in pairs)}


def _ratio(a: float, b: int) -> float | None:
    return a / b if b else None


def _quantile(xs: Sequence[float], q: float) -> float | None:
    """The q-quantile by the nearest-rank rule (the smallest x with at least q of the values at or below)."""
    if not xs:
        return None
    return xs[max(0, math.ceil(q * len(xs)) - 1)]
