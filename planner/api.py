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

import numpy as np

from .checks.verify import Analysis, analyse
from .core.status import EXIT_CODES, Status
from .core.threads import one_blas_thread
from .core.tolerances import TOL
from .inputs.problem import Problem, load_problem
from .model.constraints import TEMPLATES
from .output.executor import check_plan  # noqa: F401  (the library's entry point)
from .output.plan import build_plan, partial_plan
from .search.algorithm import VARIANTS, SearchResult, plan_search
from .search.ground import check_static_args, path_key
from .search.solve import (Refusal, SolveResult, along_conditions, compiled, design_starts,
                           exact_margin, phase_one, polish_focus, snapped, solve_held,
                           solve_node)

log = logging.getLogger(__name__)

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
    problem = load_problem(path, TEMPLATES, data)
    check_static_args(problem)
    if seed is not None:
        problem = dataclasses.replace(problem, seed=seed)
    return problem


@one_blas_thread
def solve(problem: Problem, timeout_s: float | None = None, progress=None,
          problem_file: str | None = None, started: float | None = None,
          variant: str = "smplan") -> Outcome:
    """Plan one problem. ``timeout_s`` is a wall-clock budget counted from ``started`` (default:
    now), so a caller can include its own loading time in it. ``variant`` names a search
    configuration of ``search.VARIANTS`` (benchmarks run the naive baseline through it)."""
    t0 = time.monotonic() if started is None else started
    t_search = time.monotonic()
    deadline = None if timeout_s is None else t0 + timeout_s
    verdicts: dict[int, tuple[np.ndarray, Analysis]] = {}
    recheck = [0.0]

    def accept(model, x, path) -> bool:
        t = time.monotonic()
        a = analyse(partial_plan(problem, model, x, path), first_failure=True)
        recheck[0] += time.monotonic() - t
        verdicts[id(x)] = (x, a)       # holding x keeps its id from being reused
        v = a.verification
        if not v["ok"]:
            bad = [c for c in v["checks"] if not c["ok"]]
            log.info("re-check refused a design: %s", "; ".join(c["name"] for c in bad[:3]))
            c = bad[0]
            return Refusal(f"{c['name']}: {c['value']:.4g} {c['op']} {c['limit']:.4g}")
        return True

    result = plan_search(problem, deadline, progress, accept=accept,
                         options=VARIANTS[variant])
    t_polish = time.monotonic()

    def lighter(model, x, path):
        """``accept``, and a peak hand force on the re-checked stroke no larger than the
        design's so far: the polish ranks designs by their margin at the design stage's
        samples, and a larger margin there can still peak higher between them, so a design
        is never traded for one the robot must push harder."""
        verdict = accept(model, x, path)
        if verdict is not True:
            return verdict
        peak = lambda y: (verdicts[id(y)][1].stroke or {}).get("peak_hand_force_N")  # noqa: E731
        new, old = peak(x), peak(result.x)
        if new is not None and old is not None and new > old:
            return Refusal(f"peak hand force {new:.4g} N > {old:.4g} N of the design so far")
        return True

    if result.status is Status.SOLVED and variant != "naive" and any(
            r.polish for r in result.model.residuals):
        polish_margin(problem, result, lighter, deadline)
    t_out = time.monotonic()
    analysis = None
    if result.status is Status.SOLVED:
        _, analysis = verdicts[id(result.x)]      # the accepted design, analysed once
    plan = build_plan(problem, result, time.monotonic() - t0, analysis,
                      problem_file or str(problem.file))
    t_end = time.monotonic()
    timings = {"load_s": t_search - t0, "search_s": t_polish - t_search,
               "recheck_s": recheck[0], "polish_s": t_out - t_polish, "output_s": t_end - t_out,
               "total_s": t_end - t0}
    return Outcome(result.status, plan, result, timings)


# Force margins the polish tries for, largest first (fractions of the hand-force limit), where
# the design cannot be solved in stages (no robot pose).
MARGIN_STEPS = (0.5, 0.3, 0.15)
POLISH_RESTARTS = 2
# The design's exact margin: optima tried for the robot, at most (``_exact_design_margin``).
DESIGN_TRIES = 3
# With stages: the largest margin met, by bisection from the design's own margin up to
# MAX_MARGIN (resolution at most 0.9 / 2**6 = 1.4 % of the limit).
MAX_MARGIN = 0.9
BISECTIONS = 6


def polish_margin(problem: Problem, result: SearchResult, accept, deadline) -> None:
    """Give the robot headroom: a feasible design may sit exactly at the force limit, since
    feasibility is all the search asks. The design's exact optimum where the robot follows
    it (``_exact_design_margin``); otherwise first by steps (``_stepped_margin``, whose LM runs
    may move the design far), then the largest margin near where they ended and near the
    search's own design (``largest_margin``; from both: either may end at a local optimum
    the other's start does not), each kept where its margin is larger and the re-check
    accepts it."""
    if _exact_design_margin(problem, result, accept, deadline):
        return
    x_search = result.x.copy()
    _stepped_margin(problem, result, accept, deadline)
    check = lambda x: accept(result.model, x, result.path)       # noqa: E731
    stepped = result.x
    largest_margin(result, stepped, check, deadline)
    if not np.array_equal(stepped, x_search):
        largest_margin(result, x_search, check, deadline)


def _exact_design_margin(problem: Problem, result: SearchResult, accept, deadline) -> bool:
    """Where the node was solved in stages: the designs of the largest margin of the
    hand-force limits with every other design condition met (``exact_margin``), from the
    search's design and from DESIGN_STARTS points spread over the design's variables, then,
    largest margin first (up to DESIGN_TRIES of them), the robot's poses for one (apart, with
    the design held); the first that the robot follows and the re-check accepts is kept
    (True). The hand force is the design's alone, so no robot pose gives that design a larger
    margin, and the spread starts are the same for every seed, name and frame: the search's
    own design decides only between optima of equal margin (the 100 kg and pedestal
    examples' design stages have one each: 247.5 and 81.3 N from every start that
    converged). Otherwise (False: the 50 kg design's optimum puts the hand 0.84 m along the
    plank, beyond Krang's reach) ``polish_margin``'s steps and local search take over."""
    design = result.model.design_stage
    if design is None:
        return False
    names = [v.name for v in result.model.vars]
    now = dict(zip(names, result.x))
    comp = compiled(design)
    focus = polish_focus(design)
    span = np.array([max(v.hi - v.lo, 1e-12) for v in design.vars])
    found: list[tuple[float, np.ndarray]] = []
    for x0 in [np.array([now[v.name] for v in design.vars])] + design_starts(design):
        x = exact_margin(design, comp, x0, focus, deadline)
        result.stats.solves += 1
        if x is None:
            continue
        x, E = snapped(comp, x)
        margin = _force_margin(design, comp, x, focus)
        if E <= TOL.feasible_E and margin >= 0 and \
                not any(np.max(np.abs(x - y) / span) < 1e-4 for _, y in found):
            found.append((margin, x))
    key = path_key(problem, result.path)
    for margin, x in sorted(found, key=lambda f: -f[0])[:DESIGN_TRIES]:
        held = dict(zip((v.name for v in design.vars), x))
        x_all, E = solve_held(result.model, held, problem.seed, f"{key} ; optimum ; robot",
                              POLISH_RESTARTS, deadline, TOL, hint=now)
        result.stats.solves += 1
        if x_all is not None and E <= TOL.feasible_E and \
                accept(result.model, x_all, result.path):
            result.x = x_all
            result.solve = dataclasses.replace(result.solve, x=x_all, E=E)
            result.margin_target = round(margin, 6)
            return True
    return False


def largest_margin(result: SearchResult, x0: np.ndarray, check, deadline) -> bool:
    """The goal node's design and robot poses, together, moved from ``x0`` to where the least
    margin of the hand-force limits is largest with every other condition held (``phase_one``
    with the polishable residuals as its focus); kept (True) if that margin is larger than
    the result's, it meets every condition and ``check`` (the re-check) accepts it. A local
    optimum, and a start's misses within LM's tolerance are kept: the fallback where the
    robot cannot follow the design's exact optimum (the 50 kg problem, moved and turned,
    gets 84.9-85.1 N; figures in docs/engine.md)."""
    model = result.model
    comp = compiled(model)
    focus = polish_focus(model)
    trail: list[np.ndarray] = []
    phase_one(comp, x0, deadline, focus=focus, trail=trail)
    result.stats.solves += 1
    # The optimum first, then points the rounds passed on the way (a quarter of the way back
    # each): where the optimum's force curve dips below zero between the design's samples
    # and rises again, which the re-check refuses (measured on a yawed 50 kg design and a
    # scanned 50 kg scene: "push needed until the load goes on by itself" -3.9 N), a point
    # short of it is not refused.
    n = len(trail)
    current = _force_margin(model, comp, result.x, focus) if n else 0.0
    for i in sorted({n - 1, (3 * n) // 4, n // 2, n // 4}, reverse=True):
        if not n or (deadline is not None and time.monotonic() > deadline):
            break
        x, E = snapped(comp, trail[i])
        margin = _force_margin(model, comp, x, focus)
        if E > TOL.feasible_E or margin <= current:
            continue
        if check(x):
            result.x = x
            result.solve = dataclasses.replace(result.solve, x=x, E=E)
            result.margin_target = round(margin, 6)
            return True
    return False


def _force_margin(model, comp, x, focus) -> float:
    """The least margin of the polishable limits at x, as a fraction of each limit."""
    vals = np.array(comp.values(x)).ravel()
    return float(min((r.limit - v) / r.limit for r, v, f in zip(model.residuals, vals, focus)
                     if f and r.limit > 0))


def _stepped_margin(problem: Problem, result: SearchResult, accept, deadline) -> None:
    """Where the node was solved in stages, find the largest margin for which the design (one
    LM run from the last design that met one; where that fails, the search's scored starts
    over the box) and then the robot's poses for it (apart, with the design held) are found,
    by bisection from the margin each design found reaches; keep the largest that passes the
    independent re-check (against the original limits). The design the polish ends at is then
    one of (nearly) least hand force, not wherever the first feasible point fell: two problems
    that differ by millimetres get designs that differ by about as much. Otherwise (no
    stages) re-solve the goal node with the limits tightened, largest margin first.
    Deterministic like the search."""
    key = path_key(problem, result.path)           # seeds the restarts: names never do
    names = [v.name for v in result.model.vars]
    design = result.model.design_stage
    now = dict(zip(names, result.x))
    check = lambda x: accept(result.model, x, result.path)       # noqa: E731

    def keep(sol, m):
        result.x = sol.x
        result.solve = dataclasses.replace(result.solve, x=sol.x, E=sol.E)
        result.margin_target = m

    def count(sol):
        result.stats.solves += 1
        result.stats.restarts += sol.restarts
        result.stats.restart_seeds.extend(sol.seeds)

    if design is None:
        for m in MARGIN_STEPS:
            if deadline is not None and time.monotonic() > deadline:
                return
            sol = solve_node(_tightened(result.model, m), f"{key} ; margin {m}", problem.seed,
                             POLISH_RESTARTS, now, deadline, TOL, check)
            count(sol)
            if sol.feasible:
                keep(sol, m)
                return
        return
    # The margin's limits are the design's (the hand force), so a design that meets one
    # needs only the robot's poses apart, from the last found (``hint``), with the parts of the
    # goal's own model (compiled once); the re-check is run on the best only.
    x_d = {v.name: now[v.name] for v in design.vars}
    hint = now
    found: list[tuple[float, np.ndarray, float]] = []
    comp, focus = compiled(design), polish_focus(design)
    # From the margin the design has: below it, the design and its poses are the answer
    # already, and an LM run from a design that meets its conditions only moves it about
    # (measured: the 100 kg example's, at E 1.5e-6, went 0.8 mm to E 1e-30 at each of the six
    # margins, 1.4-45 %, all below its own 68 %, and the robot's poses for it missed each time).
    x0 = np.array([x_d[v.name] for v in design.vars])
    lo = max(0.0, round(_force_margin(design, comp, x0, focus), 6))
    hi = MAX_MARGIN
    for _ in range(BISECTIONS):
        if lo >= hi or (deadline is not None and time.monotonic() > deadline):
            break
        m = round((lo + hi) / 2, 6)
        # One LM run from the last design that met a margin: the bisection needs a nearby
        # design, not a search of the box.
        tight = _tightened(design, m)
        d = solve_node(tight, f"{key} ; margin {m}", problem.seed, 0, x_d, deadline, TOL,
                       scored=False)
        count(d)
        if not d.feasible:
            x, E = along_conditions(tight, np.array([x_d[v.name] for v in design.vars]))
            result.stats.solves += 1
            if E <= TOL.feasible_E:
                d = SolveResult(True, x, E, 0, None)
        if not d.feasible:
            # The design may sit in a basin whose best margin is below m while another
            # basin's is above it, and the search keeps the first design it finds, so the
            # basin depends on the seed: the pedestal example's seeds 0-4 ended at 80.8, 67.0,
            # 65.5, 110.5 and 71.2 N, and from seed 3's design no LM run reached a margin of
            # even 0.3. So, where the run from the last design fails, the search's own scored
            # starts over the box at the tightened limits (its candidate pool, about 0.6 s a
            # step where it runs): 59.9-62.7 N at those seeds.
            d = solve_node(tight, f"{key} ; margin {m} ; spread", problem.seed,
                           POLISH_RESTARTS, None, deadline, TOL)
            count(d)
        ok = False
        if d.feasible:
            held = dict(zip((v.name for v in design.vars), d.x))
            x, E = solve_held(result.model, held, problem.seed, f"{key} ; margin {m} ; robot",
                              POLISH_RESTARTS, deadline, TOL, hint=hint)
            result.stats.solves += 1
            if E <= TOL.feasible_E:
                ok, x_d, hint = True, held, dict(zip(names, x))
                # The margin the design reached, which may be past m (a spread start's).
                m = max(m, round(_force_margin(design, comp, d.x, focus), 6))
                found.append((m, x, E))
        lo, hi = (m, hi if m < hi else MAX_MARGIN) if ok else (lo, m)
    # Each that the re-check accepts and whose stroke peaks lower than the design so far is
    # kept (``check``): a larger margin at the samples can peak higher between them.
    for m, x, E in sorted(found, key=lambda f: -f[0]):
        if deadline is not None and time.monotonic() > deadline:
            return
        if check(x) is True:
            keep(SolveResult(True, x, E, 0, None), m)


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
