"""Beyond the thesis: switch points, deviation-aware choice, Gantt charts, explanations.
May import: ``plev_cli.evaluator``, ``plev_cli.shop2`` and the base modules; never render or commands."""
