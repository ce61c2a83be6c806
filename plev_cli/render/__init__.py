"""What people and scripts read: thesis listings (listing), rich tables (tables), JSON documents (json).
May import: ``plev_cli.analysis``, ``plev_cli.evaluator``, ``plev_cli.shop2`` and the base modules; never commands."""
