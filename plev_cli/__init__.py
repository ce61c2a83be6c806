"""plev — the Plan Evaluator.

Stages, one module each (pyperplan style):
reader → model → interpreter → durations → parallel → evaluate → render, wired by
``planner.py`` and exposed by the thin ``cli.py``.
"""

__version__ = "0.1.0"
