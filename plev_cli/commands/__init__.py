"""The CLI's commands, one module each.  ``COMMANDS`` is the plain registry cli.py reads: a command's
name → the module and attribute that define it, and the first paragraph of its help (what ``plev
--help`` lists without importing any command; tests/test_cli_vocabulary.py checks it against the
command's own docstring).  Add a command here to expose it."""

from __future__ import annotations

from plev_cli.records import Frozen, setfield


class Entry(Frozen):
    """Where a command is defined, and what ``plev --help`` says of it."""

    __slots__ = ("module", "attr", "summary")
    module: str  # a module of plev_cli.commands
    attr: str  # the click command in it
    summary: str  # the first paragraph of the command's help

    def __init__(self, module: str, attr: str, summary: str) -> None:
        setfield(self, "module", module)
        setfield(self, "attr", attr)
        setfield(self, "summary", summary)


COMMANDS: dict[str, Entry] = {
    "campaign": Entry("campaign", "campaign_command", "Run seeded faulty missions with monitoring and replanning; "
                      "print success rate, replans and latency."),
    "check": Entry("robot", "check_command", "Check a durations CSV and a resource model against a domain: per "
                   "operator, a duration and resources?"),
    "docs": Entry("docs", "docs_command", "Print plev's documentation: the list of topics, or one topic "
                  "(docs/TOPIC.md, an example file)."),
    "evaluate": Entry("evaluate", "evaluate_command",
                      "Choose a plan by a metric; print it as a listing and a table of the metrics' choices."),
    "execute": Entry("execute", "execute_command",
                     "Execute the chosen plan (or plan N) in simulation or on your robot; print predicted "
                     "against measured durations."),
    "find-plans": Entry("find_plans", "find_plans", "Find plans for a SHOP2 or HDDL problem with SHOP3's "
                        "semantics and plan order."),
    "gantt": Entry("analyses", "gantt_command", "Gantt chart of plans (fig. 6.1): one lane per robot resource, a "
                   "bar per action."),
    "init": Entry("robot", "init_command", "Write a resource-model template and a durations CSV template for "
                  "every operator of a domain."),
    "learn": Entry("execute", "learn_command", "Repeat plan → execute → import and show how the choice and the "
                   "predicted totals evolve."),
    "plan": Entry("evaluate", "plan_command", "Print every distinct plan, sorted by parallel duration, in the "
                  "thesis's listing format."),
    "problems": Entry("problems", "problems_command", "List the shipped problems (the names --problem takes) "
                      "with a one-line description each."),
    "scenario": Entry("scenario", "scenario", "Write generated problems for the shipped restaurant domain."),
    "sensitivity": Entry("analyses", "sensitivity_command", "Exact switch points: where each metric's choice "
                         "changes as one quantity varies."),
    "show": Entry("show", "show_command", "Show one plan: how the planner decomposed the tasks into it (task → "
                  "method and branch → subtasks), its listing, its schedule, and where each duration came from."),
    "txx": Entry("txx", "txx", "The TXX experience store: learned action durations (thesis Algorithm 1)."),
}
