from pathlib import Path

import pytest
from click.testing import CliRunner

from planner.cli import main

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


@pytest.fixture
def run():
    """Run the smplan CLI in-process; returns the click Result (stdout, stderr apart)."""

    def _run(*args):
        return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)
    return _run
