"""Durations, the experience store, the parallelizer, the metrics and the pipeline problem → plans → choice.
May import: ``plev_cli.shop2``, ``plev_cli.errors``, ``plev_cli.paths``; never analysis, render or commands."""
