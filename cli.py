"""The entry point file at the top of the repository: ``python cli.py ...`` runs smplan from a
checkout. The click app is ``planner.cli`` (the ``smplan`` console script points there), so an
installed smplan adds only the ``planner`` package to site-packages, no top-level ``cli``."""
from planner.cli import command, main  # noqa: F401  (main: the click app, for importers)

if __name__ == "__main__":
    command()
