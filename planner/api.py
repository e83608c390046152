"""The library entry points: load a problem, plan it, get a plan dict back.

    from planner.api import solve_file
    outcome = solve_file("examples/krang_lever_50kg.yaml", seed=1)
    outcome.status, outcome.plan["mechanics"]["hand_force_N"]
"""
from __future__ import annotations

import dataclasses
import logging
import time
from dataclasses import dataclass
from pathlib import Path

from .ground import check_static_args
from .plan import build_plan, partial_plan
from .problem import Problem, Status, load_problem
from .search import VARIANTS, SearchResult, plan_search
from .solve import Refusal, solve_node
from .tolerances import TOL
from .verify import verify_plan

log = logging.getLogger(__name__)

EXIT_CODES = {Status.SOLVED: 0, Status.INFEASIBLE: 10, Status.INCOMPLETE: 12,
              Status.TIMEOUT: 23}


@dataclass
class Outcome:
    status: Status
    plan: dict
    search: SearchResult
    timings: dict = dataclasses.field(default_factory=dict)   # stage -> seconds

    @property
    def exit_code(self) -> int:
        return EXIT_CODES[self.status]


def load(path: Path | str, seed: int | None = None, data: dict | None = None) -> Problem:
    problem = load_problem(path, data)
    check_static_args(problem)
    if seed is not None:
        problem = dataclasses.replace(problem, seed=seed)
    return problem


def solve(problem: Problem, timeout_s: float | None = None, progress=None,
          problem_file: str | None = None, started: float | None = None,
          variant: str = "smplan") -> Outcome:
    """Plan one problem. ``timeout_s`` is a wall-clock budget counted from ``started`` (default:
    now), so a caller can include its own loading time in it. ``variant`` names a search
    configuration of ``search.VARIANTS`` (benchmarks run the naive baseline through it)."""
    t0 = time.monotonic() if started is None else started
    t_search = time.monotonic()
    deadline = None if timeout_s is None else t0 + timeout_s
    verdicts: dict[int, dict] = {}
    recheck = [0.0]

    def accept(model, x, path) -> bool:
        t = time.monotonic()
        v = verify_plan(partial_plan(problem, model, x, path, with_stroke=False))
        recheck[0] += time.monotonic() - t
        verdicts[id(x)] = (x, v)       # holding x keeps its id from being reused
        if not v["ok"]:
            bad = [c for c in v["checks"] if not c["ok"]]
            log.info("re-check refused a design: %s", "; ".join(c["name"] for c in bad[:3]))
            c = bad[0]
            return Refusal(f"{c['name']}: {c['value']:.4g} {c['op']} {c['limit']:.4g}")
        return True

    result = plan_search(problem, deadline, progress, accept=accept,
                         options=VARIANTS[variant])
    t_polish = time.monotonic()
    if result.status is Status.SOLVED and variant != "naive" and any(
            r.polish for r in result.model.residuals):
        polish_margin(problem, result, accept, deadline)
    t_out = time.monotonic()
    verification = None
    if result.status is Status.SOLVED:
        _, verification = verdicts[id(result.x)]
    plan = build_plan(problem, result, time.monotonic() - t0, verification,
                      problem_file or str(problem.file))
    t_end = time.monotonic()
    timings = {"load_s": t_search - t0, "search_s": t_polish - t_search,
               "recheck_s": recheck[0], "polish_s": t_out - t_polish, "output_s": t_end - t_out,
               "total_s": t_end - t0}
    return Outcome(result.status, plan, result, timings)


# Force margins the polish tries for, largest first (fractions of the hand-force limit).
MARGIN_STEPS = (0.5, 0.3, 0.15)
POLISH_RESTARTS = 2


def polish_margin(problem: Problem, result: SearchResult, accept, deadline) -> None:
    """Give the robot headroom: a feasible design may sit exactly at the force limit, since
    feasibility is all the search asks. Re-solve the goal node from its own solution with the
    polishable limits tightened, largest margin first; keep the first design that passes the
    independent re-check (against the original limits). Deterministic like the search."""
    key = " ; ".join(map(str, result.path))
    names = [v.name for v in result.model.vars]
    design = result.model.design_stage
    for m in MARGIN_STEPS:
        if deadline is not None and time.monotonic() > deadline:
            return
        check = lambda x: accept(result.model, x, result.path)       # noqa: E731
        tight = _tightened(result.model, m)
        now = dict(zip(names, result.x))
        if design is not None:
            # In stages, as the search solved it: the design with the tightened limits from
            # its own solution, then the robot's poses apart from theirs.
            d = solve_node(_tightened(design, m), f"{key} ; margin {m}", problem.seed,
                           POLISH_RESTARTS, {v.name: now[v.name] for v in design.vars},
                           deadline, TOL)
            sol = d
            if d.feasible:
                warm = dict(zip((v.name for v in design.vars), d.x))
                sol = solve_node(tight, f"{key} ; margin {m} ; robot", problem.seed,
                                 problem.solver.restarts, warm, deadline, TOL, check,
                                 by_parts=True, parts_only=True, hint=now)
        else:
            sol = solve_node(tight, f"{key} ; margin {m}", problem.seed, POLISH_RESTARTS, now,
                             deadline, TOL, check)
        result.stats.solves += 1
        result.stats.restarts += sol.restarts
        result.stats.restart_seeds.extend(sol.seeds)
        if sol.feasible:
            result.x = sol.x
            result.solve = dataclasses.replace(result.solve, x=sol.x, E=sol.E)
            result.margin_target = m
            return


def _tightened(model, m: float):
    """The model with its polishable limits (the hand force's) tightened by the fraction m."""
    tight = model.child()
    tight.residuals = [dataclasses.replace(r, limit=r.limit * (1 - m)) if r.polish else r
                       for r in model.residuals]
    return tight


def solve_file(path: Path | str, seed: int | None = None, timeout_s: float | None = None,
               progress=None) -> Outcome:
    started = time.monotonic()
    return solve(load(path, seed), timeout_s, progress, str(path), started)
