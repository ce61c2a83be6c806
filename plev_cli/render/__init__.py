"""What people and scripts read: thesis listings, rich tables, JSON.
May import: ``plev_cli.analysis``, ``plev_cli.evaluator``, ``plev_cli.shop2`` and the base modules; never commands."""
