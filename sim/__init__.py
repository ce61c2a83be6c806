"""The PyBullet restaurant: world, robot, one behaviour per operator, the executor, the closed loop's executors.
May import: ``plev_cli.errors``, ``plev_cli.paths``, ``plev_cli.evaluator``; imported only by ``plev_cli.api``."""
