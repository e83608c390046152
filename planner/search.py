"""Algorithm 1 of seed 002: forward search over discrete roles with a stack, where an action is
taken only when the constraints accumulated so far are feasible.

Beyond the seed: a node is solved when it is popped rather than when it is generated (the same
designs are reachable, with fewer solves when an early branch succeeds); interchangeable
objects and symmetric features are tried once (``ground.applicable``); and a cache of
infeasible constraint sets skips any node whose constraints contain a set that already failed.
Completeness: ``infeasible`` is returned only when every node was expanded or failed all its
restarts; a node budget or a solver error makes the answer ``incomplete``.
"""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np

from .collision import penetrations
from .constraints import TEMPLATES
from .ground import GroundAction, applicable, apply, constants, goal_literals, initial_state, \
    resolve_args
from .model import Model
from .problem import Problem, Status
from .solve import SolveResult, solve_node
from .tolerances import TOL

log = logging.getLogger(__name__)


@dataclass
class Attempt:
    """One node whose constraints could not be met: what the explanation reports."""
    path: tuple[str, ...]               # the ground actions leading to it, the last one failing
    roles: dict[str, str]
    action: str
    message: str                        # the worst condition after all restarts
    constraint: str
    residual: float                     # its best E
    seed: int | None
    cached: bool = False                # skipped: contains a constraint set that failed
    design_ok: bool = False             # the design worked alone; the robot's pose did not


@dataclass
class SearchStats:
    nodes_expanded: int = 0
    solves: int = 0
    restarts: int = 0
    cache_hits: int = 0
    lp_solves: int = 0            # nodes decided by one linear program
    constant_fails: int = 0       # nodes refused by a failing constant, without a solve
    restart_seeds: list[int] = field(default_factory=list)


@dataclass
class SearchResult:
    status: Status
    model: Model | None = None
    x: np.ndarray | None = None
    path: tuple[GroundAction, ...] = ()
    solve: SolveResult | None = None
    attempts: list[Attempt] = field(default_factory=list)
    stats: SearchStats = field(default_factory=SearchStats)
    reason: str = ""
    margin_target: float | None = None     # the force margin the polish reached, if any


@dataclass
class _Node:
    state: frozenset
    model: Model
    x: np.ndarray | None
    path: tuple[GroundAction, ...]


def extend(problem: Problem, model: Model, ga: GroundAction) -> Model:
    """The child's model: the parent's constraints plus the action's (placements first)."""
    m = model.child()
    m.stage_split = None                 # each node stages its own late constraints
    b = {**constants(problem), **ga.args}
    for var, pl in ga.action.place.items():
        turn = b[pl.turn] if pl.turn else None
        if pl.kind == "on_ground":
            m.place_on_ground(b[var], b[pl.base], turn)
        elif pl.kind == "on":
            m.place_on(b[var], b[pl.base], b[pl.support.value], turn)
        else:
            m.place_free(b[var])
        m.contacts.extend(_placement_contacts(m, b[var]))
        # The cache compares constraint sets by label: a placement is part of the set (two
        # nodes whose constraints read alike may rest a box on different faces).
        p = m.placements[b[var]]
        m.constraint_keys.append(f"place[{b[var]} {p.kind} {p.face} on {p.support} "
                                 f"turn {p.turn}]")
    for use in ga.action.constraints:
        tmpl = TEMPLATES[use.template]
        args = resolve_args(problem, use.template, use.args, b)
        if (tmpl.ROBOT_POSE or tmpl.LATE) and m.stage_split is None:
            m.stage_split = (len(m.residuals), len(m.vars))
        label = tmpl.label_in(m, args)
        tmpl.build(m, args, label)
        m.constraint_keys.append(label)
        m.constraint_uses.append({"template": use.template, "label": label, "args": args})
        if m.dead is not None:
            break       # a constant already fails: the node is infeasible whatever follows
    return m


def _placement_contacts(m: Model, name: str) -> list[dict]:
    pl = m.placements[name]
    if pl.kind not in ("on_ground", "on"):
        return []
    f = m.problem.object(name).body.faces[pl.face]
    other = ("plane z=0" if pl.support == "ground"
             else f"face {m.top_of(pl.support)[0]}")
    return [{"a": name, "a_feature": f"face {pl.face}", "b": pl.support, "b_feature": other,
             "point": m.point_W(name, f.center_O)}]


def roles_of(path) -> dict[str, str]:
    """Which object plays which role along a path: each placing action's first parameter."""
    roles = {}
    for ga in path:
        name = ga.action.name
        if name.startswith("place_") and ga.action.params:
            roles[name[len("place_"):]] = ga.args[next(iter(ga.action.params))]
    return roles


@dataclass(frozen=True)
class SearchOptions:
    prune: bool = True            # class and feature-symmetry pruning
    cache: bool = True            # skip supersets of constraint sets that failed
    warm_start: bool = True       # start a child's solve from its parent's solution
    eager: bool = False           # solve every child when its parent is expanded (Alg. 1)
    finite_differences: bool = False   # Jacobians by forward differences, not CasADi
    # Solve a node with a robot pose in two steps: the design alone, then design and pose
    # together from that design. A design that fails mechanically never pays for the robot.
    staged: bool = True
    # Solve a node whose residuals are all affine as a linear program (HiGHS), not by LM.
    linear: bool = True


# The variants a benchmark can run side by side, by the names a suite file uses.
VARIANTS = {
    "smplan": SearchOptions(),
    # Algorithm 1 exactly as seed 002 writes it: no pruning, no cache, no warm start, every
    # applicable action solved at expansion, derivatives by finite differences.
    "naive": SearchOptions(prune=False, cache=False, warm_start=False, eager=True,
                           finite_differences=True, staged=False, linear=False),
    # The robot pose solved only jointly with the design (for the measurement in the README).
    "joint": SearchOptions(staged=False),
    # Every node by LM restarts, linear or not (the LP path's measurement).
    "no_lp": SearchOptions(linear=False),
}


def plan_search(problem: Problem, deadline: float | None = None, progress=None,
                prune: bool = True, cache: bool = True, warm_start: bool = True,
                accept=None, options: SearchOptions | None = None) -> SearchResult:
    """Depth-first search over ground actions; ``accept(model, x, path)`` re-checks a goal
    node's design independently (a goal is reached only when it passes)."""
    opt = options or SearchOptions(prune=prune, cache=cache, warm_start=warm_start)
    goal = goal_literals(problem)
    consts = constants(problem)
    result = SearchResult(Status.INFEASIBLE)
    stats = result.stats
    # Failed constraint sets, indexed by their last key (the failing action's last
    # constraint): a failed set can only be a subset of a node's set if that key is in it,
    # so a lookup costs the node's size, not the number of failures (a linear scan took a
    # third of an infeasible stairs search with 14000 failed nodes).
    failed_index: dict[str, list[frozenset]] = {}

    def attempt(parent: _Node, ga: GroundAction):
        """Solve one child. Returns (node or None, is_goal); records stats and failures."""
        path = parent.path + (ga,)
        key = " ; ".join(map(str, path))
        try:
            model = extend(problem, parent.model, ga)
        except (ValueError, ArithmeticError) as exc:
            log.warning("could not build %s: %s", key, exc)
            result.status = Status.INCOMPLETE
            result.reason = f"could not build the constraints of {ga}: {exc}"
            return None, False
        cset = frozenset(model.constraint_keys)
        if opt.cache and any(f <= cset for k in model.constraint_keys
                             for f in failed_index.get(k, ())):
            stats.cache_hits += 1
            result.attempts.append(Attempt(tuple(map(str, path)), roles_of(path), str(ga),
                                           "contains a constraint set that already failed", "",
                                           np.inf, None, cached=True))
            return None, False
        child_state = apply(parent.state, ga, consts)
        is_goal = goal <= child_state
        if is_goal and accept:
            check = (lambda x, m=model, p=path: accept(m, x, p))
        else:
            check = (lambda x, m=model: not penetrations(m, x, TOL.penetration_m))
        warm = parent.x if opt.warm_start else None
        solve = lambda m, w, chk, inh: solve_node(  # noqa: E731
            m, key, problem.seed, problem.solver.restarts, w, deadline, TOL, chk,
            inherited=inh, finite_differences=opt.finite_differences, linear=opt.linear)
        sol = None
        held = len(parent.model.residuals)

        def run(m, w, chk, inh):
            out = solve(m, w, chk, inh)
            stats.solves += 1
            stats.lp_solves += out.method == "lp"
            stats.constant_fails += out.method == "constant"
            stats.restarts += out.restarts
            stats.restart_seeds.extend(out.seeds)
            return out
        staged = opt.staged and model.stage_split and model.stage_split[0] > held
        robot_late = any(TEMPLATES[u.template].ROBOT_POSE for u in ga.action.constraints)
        if staged and robot_late:
            first = run(model.design_only(), warm, None, held)
            if first.feasible:
                # The design works on its own: if the pose fails, say what of the robot's
                # binds while the design holds.
                warm, held = first.x, model.stage_split[0]
            else:
                sol = first
        if sol is None:
            sol = run(model, warm, check, held)
        if staged and not robot_late and not sol.feasible and not sol.timed_out:
            # Late constraints without a robot (the stroke's end state) are solved jointly
            # (measured faster); on failure, see whether the rest holds without them and,
            # if so, try again from there and blame what fails while the rest is held.
            first = run(model.design_only(), warm, None, held)
            if first.feasible:
                sol = run(model, first.x, check, model.stage_split[0])
                held = model.stage_split[0]
        if progress:
            progress(stats, key)
        if sol.timed_out and not sol.feasible:
            raise _Timeout
        if not sol.feasible:
            failed_index.setdefault(model.constraint_keys[-1], []).append(cset)
            w = sol.worst
            if sol.refusal:
                # Every design that met the node's constraints failed the re-check: say why.
                name = sol.refusal.split(": ")
                result.attempts.append(Attempt(
                    tuple(map(str, path)), roles_of(path), str(ga),
                    f"met its constraints, refused by the re-check: {sol.refusal}",
                    f"{name[0].split('[')[0]}: {name[1] if len(name) > 2 else ''}".rstrip(": "),
                    sol.E, sol.seed, design_ok=True))
            else:
                result.attempts.append(Attempt(
                    tuple(map(str, path)), roles_of(path), str(ga),
                    w.message if w else "no solution",
                    (f"{w.residual.constraint.split('[')[0]}: {w.residual.what}") if w else "",
                    sol.E, sol.seed, design_ok=held > len(parent.model.residuals)))
            log.debug("infeasible: %s (E=%.3g)", key, sol.E)
            return None, False
        if is_goal:
            result.status, result.model, result.x, result.path, result.solve = (
                Status.SOLVED, model, sol.x, path, sol)
        return _Node(child_state, model, sol.x, path), is_goal

    def budget_left() -> bool:
        if deadline is not None and time.monotonic() > deadline:
            raise _Timeout
        if stats.nodes_expanded >= problem.solver.max_nodes:
            result.status = Status.INCOMPLETE
            result.reason = f"node budget of {problem.solver.max_nodes} spent"
            return False
        return True

    root = _Node(initial_state(problem), Model(problem), None, ())
    try:
        if opt.eager:
            _eager(root, attempt, budget_left, stats, problem, opt)
        else:
            _lazy(root, attempt, budget_left, stats, problem, opt)
    except _Timeout:
        result.status, result.reason = Status.TIMEOUT, "the time budget ran out"
    return result


class _Timeout(Exception):
    pass


def _lazy(root, attempt, budget_left, stats, problem, opt) -> None:
    """Solve a node when it is popped: the stack holds (parent, action) pairs."""
    stack = [(root, ga) for ga in reversed(list(applicable(problem, root.state, opt.prune)))]
    while stack and budget_left():
        parent, ga = stack.pop()
        node, is_goal = attempt(parent, ga)
        if node is None:
            continue
        if is_goal:
            return
        stats.nodes_expanded += 1
        stack.extend((node, c) for c in reversed(list(applicable(problem, node.state,
                                                                 opt.prune))))


def _eager(root, attempt, budget_left, stats, problem, opt) -> None:
    """Algorithm 1 as written: expanding a state solves every applicable action, pushes the
    feasible children, and returns at the first that reaches the goal."""
    stack = [root]
    while stack and budget_left():
        state = stack.pop()
        stats.nodes_expanded += 1
        for ga in applicable(problem, state.state, opt.prune):
            node, is_goal = attempt(state, ga)
            if node is None:
                continue
            if is_goal:
                return
            stack.append(node)
