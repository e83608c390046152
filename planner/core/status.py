"""A search's four outcomes and the exit codes the CLI gives them (DESIGN.md's contract; the
README's table). Here, at the bottom, so that a command that only reads a plan (``smplan
explain plan.json``) need not import the planner to name its status."""
from __future__ import annotations

import enum


class Status(enum.Enum):
    SOLVED = "solved"
    INFEASIBLE = "infeasible"
    INCOMPLETE = "incomplete"
    TIMEOUT = "timeout"


EXIT_CODES = {Status.SOLVED: 0, Status.INFEASIBLE: 10, Status.INCOMPLETE: 12,
              Status.TIMEOUT: 23}
