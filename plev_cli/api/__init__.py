"""plev's public Python API: what every command does, callable without click.

    from plev_cli import api

    plans = api.find_plans("race_restaurant", "door", which="all")   # SHOP3's plans, in its order
    ev = api.evaluate("door")                          # every distinct plan, its schedules, the choices
    ev.chosen("parallel").steps                        # M3's plan
    run = api.execute("door", store="exp.sqlite")      # the choice, executed in the simulator, stored
    learned = api.learn(["door"], runs=20, store="exp.sqlite", workers=2)   # fig. 5.2's closed loop

Problems and domains are shipped names (``door``, ``race_restaurant``) or paths, as the CLI takes them;
``None`` arguments mean the shipped defaults.  User mistakes raise :class:`plev_cli.errors.PlevError`
(one line, ``file:line:col: message``); a wrong argument value raises ``ValueError``.  The settings'
names are typed (``MetricName``, ``Schedule``, ``Unknown``, ``Explore``, ``Which``: ``Literal``s).

The functions live in modules by what they need: ``planning`` (the SHOP2 interpreter only),
``choosing`` and ``analyses`` (the evaluator, numpy), ``running`` (the simulator), ``store``,
``catalogue``, ``scenarios``, ``vocabulary``.  Each is imported the first time one of its names is used (``__getattr__``
below), so ``plev find-plans`` never loads numpy and ``plev evaluate`` never loads the simulator.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from plev_cli.api.analyses import (
        Analysis,
        Bound,
        Chart,
        LogRow,
        VarySpec,
        gantt,
        output_format,
        parse_range,
        parse_vary,
        plan_numbers,
        read_log,
        save_gantt,
        sensitivity,
        sensitivity_plot,
    )
    from plev_cli.api.catalogue import ShippedProblem, problems
    from plev_cli.api.choosing import (
        DEFAULT_SAMPLES,
        LARGE_SPACE,
        METRIC_NAMES,
        METRICS,
        VOCABULARY,
        Choice,
        DurationsUsed,
        Evaluation,
        Geometry,
        Metric,
        MetricError,
        PlanResult,
        ResourceModel,
        Settings,
        Shown,
        StochasticChoice,
        ThesisMetric,
        TreeNode,
        choose,
        deterministic_name,
        durations_used,
        evaluate,
        parse_metric,
        plan,
        resource_model,
        resource_warning,
        show,
        with_deadline,
        world_geometry,
    )
    from plev_cli.api.docs import doc_text, doc_topics
    from plev_cli.api.missions import (
        Campaign,
        FaultLearning,
        FaultRun,
        campaign,
        campaign_json,
        learn_under_faults,
        write_campaign,
        write_report,
    )
    from plev_cli.api.output import domain_output_silenced
    from plev_cli.api.planning import (
        DEFAULT_DEPTH_LIMIT,
        DEFAULT_PLAN_LIMIT,
        Domain,
        ExtensionError,
        Found,
        Optimize,
        Plan,
        PlanTree,
        Problem,
        ProblemFiles,
        Program,
        SearchStats,
        compile_domain,
        extensions,
        find_plans,
        read_problems,
        search,
        spelling,
    )
    from plev_cli.api.robot import Initialised, OperatorCheck, RobotCheck, check_robot, init_robot
    from plev_cli.api.running import (
        DEFAULT_DT,
        DEFAULT_TIMEOUT,
        SIM,
        Executed,
        Execution,
        ExecutorFault,
        Learning,
        StepExecutor,
        Stepped,
        execute,
        learn,
    )
    from plev_cli.api.scenarios import TOUR_STARTS, tour
    from plev_cli.api.store import (
        WINDOW,
        ActionStats,
        Imported,
        ImportReport,
        Key,
        Stored,
        TxxStore,
        action_key,
        store_path,
        txx_export,
        txx_import,
        txx_remove,
        txx_show,
    )
    from plev_cli.api.vocabulary import Explore, MetricName, Schedule, Unknown, Which

# module of plev_cli.api → the public names it defines (tests/test_api.py checks them against its __all__)
_MODULES: dict[str, tuple[str, ...]] = {
    "planning": ("DEFAULT_DEPTH_LIMIT", "DEFAULT_PLAN_LIMIT", "Domain", "ExtensionError", "Found", "Optimize",
                 "Plan", "PlanTree", "Problem", "ProblemFiles", "Program", "SearchStats", "compile_domain",
                 "extensions", "find_plans", "read_problems", "search", "spelling"),
    "choosing": ("Choice", "DEFAULT_SAMPLES", "Evaluation", "Geometry", "LARGE_SPACE", "METRICS", "METRIC_NAMES",
                 "Metric", "MetricError", "PlanResult", "ResourceModel", "Settings", "Shown", "StochasticChoice",
                 "ThesisMetric", "TreeNode", "VOCABULARY", "choose", "deterministic_name", "evaluate", "parse_metric", "plan",
                 "resource_model", "resource_warning", "show", "with_deadline", "world_geometry", "DurationsUsed",
                 "durations_used"),
    "analyses": ("Analysis", "Bound", "Chart", "LogRow", "VarySpec", "gantt", "output_format", "parse_range",
                 "parse_vary", "plan_numbers", "read_log", "save_gantt", "sensitivity", "sensitivity_plot"),
    "running": ("DEFAULT_DT", "DEFAULT_TIMEOUT", "Executed", "Execution", "ExecutorFault", "Learning", "SIM",
                "StepExecutor", "Stepped", "execute", "learn"),
    "missions": ("Campaign", "FaultLearning", "FaultRun", "campaign", "campaign_json", "learn_under_faults", "write_campaign",
                 "write_report"),
    "store": ("ActionStats", "ImportReport", "Imported", "Key", "Stored", "TxxStore", "WINDOW", "action_key",
              "store_path", "txx_export", "txx_import", "txx_remove", "txx_show"),
    "catalogue": ("ShippedProblem", "problems"),
    "scenarios": ("TOUR_STARTS", "tour"),
    "docs": ("doc_text", "doc_topics"),
    "robot": ("Initialised", "OperatorCheck", "RobotCheck", "check_robot", "init_robot"),
    "vocabulary": ("Explore", "MetricName", "Schedule", "Unknown", "Which"),
    "output": ("domain_output_silenced",),
}
_HOME = {name: module for module, names in _MODULES.items() for name in names}

__all__ = ["action_key", "ActionStats", "Analysis", "Bound", "Campaign", "campaign", "Chart", "check_robot",
           "Choice", "choose", "compile_domain", "DEFAULT_DEPTH_LIMIT", "DEFAULT_DT", "DEFAULT_PLAN_LIMIT",
           "DEFAULT_SAMPLES", "DEFAULT_TIMEOUT", "deterministic_name", "doc_text", "doc_topics", "Domain",
           "domain_output_silenced", "durations_used", "DurationsUsed", "evaluate", "Evaluation", "execute",
           "Executed", "Execution", "ExecutorFault", "Explore", "ExtensionError", "extensions", "FaultLearning",
           "FaultRun",
           "find_plans", "Found", "gantt", "Geometry", "Imported", "ImportReport", "init_robot", "Initialised",
           "Key", "LARGE_SPACE", "learn", "learn_under_faults", "Learning", "campaign_json", "LogRow", "Metric", "METRIC_NAMES", "MetricError",
           "MetricName", "METRICS", "OperatorCheck", "Optimize", "output_format", "parse_metric", "parse_range",
           "parse_vary", "Plan", "plan", "plan_numbers", "PlanResult", "PlanTree", "Problem", "ProblemFiles",
           "problems", "Program", "read_log", "read_problems", "resource_model", "resource_warning",
           "ResourceModel", "RobotCheck", "save_gantt", "Schedule", "search", "SearchStats", "sensitivity",
           "sensitivity_plot", "Settings", "ShippedProblem", "show", "Shown", "SIM", "spelling", "StepExecutor",
           "Stepped", "StochasticChoice", "store_path", "Stored", "ThesisMetric", "tour", "TOUR_STARTS",
           "TreeNode", "txx_export", "txx_import", "txx_remove", "txx_show", "TxxStore", "Unknown", "VarySpec",
           "VOCABULARY", "Which", "WINDOW", "with_deadline", "world_geometry", "write_campaign", "write_report"]


def __getattr__(name: str) -> object:
    """A public name, its module imported now (the API's one dynamic import; see the module's docstring)."""
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module 'plev_cli.api' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"plev_cli.api.{home}"), name)
    globals()[name] = value  # later lookups find it without this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
