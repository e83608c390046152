"""Algorithm 1 of seed 002: forward search over discrete roles with a stack, where an action is
taken only when the constraints accumulated so far are feasible.

Beyond the seed: a node is solved when it is popped rather than when it is generated (the same
designs are reachable, with fewer solves when an early branch succeeds); interchangeable
objects and symmetric features are tried once (``ground.applicable``); and a cache of
infeasible constraint sets skips any node whose constraints contain a set that already failed.
Soundness: ``infeasible`` is returned only when the discrete space was exhausted and every
refused node carries a certificate (``Attempt.proof``: a failing constant, an LP's
infeasibility, or a cached set that had one); a node refused only because its restarts failed,
a design the re-check refused, a node budget or a solver error make the answer
``incomplete``.
"""
from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np

from ..core import budget
from ..core.status import Status
from ..core.tolerances import TOL
from ..inputs.problem import Problem
from ..model.constraints import TEMPLATES
from ..model.continuous import Model
from ..physics.collision import penetrations
from .ground import GroundAction, applicable, apply, constants, goal_literals, initial_state, \
    path_key, resolve, resolve_args
from .solve import SolveResult, compiled, exact_margin, polish_focus, push_inside, snapped, \
    solve_node

log = logging.getLogger(__name__)


@dataclass
class Attempt:
    """One node whose constraints could not be met: what the explanation reports."""
    path: tuple[str, ...]               # the ground actions leading to it, the last one failing
    roles: dict[str, str]
    action: str
    sol: SolveResult | None = None      # its solve (None: skipped by the cache)
    cached: bool = False                # skipped: contains a constraint set that failed
    design_ok: bool = False             # the design worked alone; the robot's pose did not
    # What proves it infeasible: "constant", "lp", or "cache: <the contained set's proof>";
    # None when only its restarts failed or the re-check refused what they found.
    proof: str | None = None
    note: str = ""                      # set instead of a solve's diagnosis (cache, bounds)
    what: str = ""                      # the constraint a bound refuted

    @property
    def restarts(self) -> int:
        return self.sol.restarts if self.sol is not None else 0

    @property
    def residual(self) -> float:        # the node's best E
        return self.sol.E if self.sol is not None else np.inf

    @property
    def seed(self) -> int | None:
        return self.sol.seed if self.sol is not None else None

    @property
    def message(self) -> str:
        """The worst condition after all restarts (the diagnosis runs here, when asked)."""
        if self.sol is None or self.note:
            return self.note
        if self.sol.refusal:
            return f"met its constraints, refused by the re-check: {self.sol.refusal}"
        w = self.sol.diagnose()
        return w.message if w else "no solution"

    @property
    def constraint(self) -> str:
        if self.sol is None or self.what:
            return self.what
        if self.sol.refusal:
            name = self.sol.refusal.split(": ")
            return f"{name[0].split('[')[0]}: {name[1] if len(name) > 2 else ''}".rstrip(": ")
        w = self.sol.diagnose()
        return f"{w.residual.constraint.split('[')[0]}: {w.residual.what}" if w else ""


@dataclass
class SearchStats:
    nodes_expanded: int = 0
    solves: int = 0
    restarts: int = 0
    cache_hits: int = 0
    lp_solves: int = 0            # nodes decided by one linear program
    constant_fails: int = 0       # nodes refused by a failing constant, without a solve
    bounds: int = 0               # nodes refused by a template's certificate, without a solve
    phase_one: int = 0            # phase-one runs after a node's LM runs fell short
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


def with_optimum(design: Model, xs: list, deadline: float | None):
    """The designs ``xs``, then, if the robot's poses failed for all of them, the design of
    the largest hand-force margin from the first (``exact_margin``): a design that needs less
    force needs less of the robot's joints too. Measured: the 100 kg example at seed 11 found
    a design whose push needs 23.1 N·m of Krang's 20.7 N·m wrist; its optimum (247.5 N, from
    the same node) Krang follows."""
    yield from xs
    comp = compiled(design)
    focus = polish_focus(design)
    if not focus.any():
        return
    x = exact_margin(design, comp, xs[0], focus, deadline)
    if x is not None:
        x, E = snapped(comp, x)
        if E <= TOL.feasible_E and not any(np.array_equal(x, y) for y in xs):
            yield x


def extend(problem: Problem, model: Model, ga: GroundAction, defer_robot: bool = False
           ) -> Model:
    """The child's model: the parent's constraints plus the action's (placements first).
    With ``defer_robot``, the robot's pose and what follows it are left for ``complete``
    (``model.pending``): a node whose design fails never pays for building them."""
    m = model.child()
    m.stage_split = None                 # each node stages its own late constraints
    b = {**constants(problem), **ga.args}
    for var, pl in ga.action.place.items():
        turn = b[pl.turn] if pl.turn else None
        if pl.kind == "on_ground":
            m.place_on_ground(b[var], b[pl.base], turn)
        elif pl.kind == "on":
            m.place_on(b[var], b[pl.base], b[pl.support.value], turn)
        elif pl.kind == "across":
            a = pl.across
            edge = resolve(problem, a["across"], b, "edge")
            at = resolve(problem, a["at"], b, "point")
            facing = resolve(problem, a["facing"], b, "face")
            at_W = m.problem.object(at.obj).R_WO @ np.asarray(at.p_O) + \
                m.problem.object(at.obj).p_WO
            if not m.place_across(b[var], b[a["bottom"].value], b[a["tip"].value], edge, at_W,
                                  facing):
                m.place_free(b[var])
        else:
            m.place_free(b[var])
        m.contacts.extend(_placement_contacts(m, b[var]))
        # The cache compares constraint sets by label: a placement is part of the set (two
        # nodes whose constraints read alike may rest a box on different faces).
        p = m.placements[b[var]]
        m.constraint_keys.append(f"place[{b[var]} {p.kind} {p.face} on {p.support} "
                                 f"turn {p.turn}]")
    uses = list(ga.action.constraints)
    for k, use in enumerate(uses):
        tmpl = TEMPLATES[use.template]
        if defer_robot and tmpl.ROBOT_POSE:
            m.pending = [(u, b) for u in uses[k:]]
            break
        _build(problem, m, use, b)
        if m.dead is not None:
            break       # a constant already fails: the node is infeasible whatever follows
    return m


def _build(problem: Problem, m: Model, use, b: dict) -> None:
    tmpl = TEMPLATES[use.template]
    args = resolve_args(problem, use.template, use.args, b)
    if (tmpl.ROBOT_POSE or tmpl.LATE) and m.stage_split is None:
        m.stage_split = (len(m.residuals), len(m.vars))
    label = tmpl.label_in(m, args)
    tmpl.build(m, args, label)
    m.constraint_keys.append(label)
    m.constraint_uses.append({"template": use.template, "label": label, "args": args})


def complete(problem: Problem, model: Model) -> Model:
    """The model with its deferred constraints (``extend(defer_robot=True)``) built."""
    m = model.child()
    m.stage_split = None
    m.design_stage = model
    for use, b in model.pending:
        _build(problem, m, use, b)
        if m.dead is not None:
            break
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


# Distinct designs a node's design stage keeps for the robot's poses to try in turn, before
# design and poses are solved together (which costs several times more per LM run).
DESIGNS_PER_NODE = 3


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
    # Start LM from the best of many scored candidates (``solve.candidates``), not from plain
    # random restarts.
    scored: bool = True


# The variants a benchmark can run side by side, by the names a suite file uses.
VARIANTS = {
    "smplan": SearchOptions(),
    # Algorithm 1 exactly as seed 002 writes it: no pruning, no cache, no warm start, every
    # applicable action solved at expansion, derivatives by finite differences.
    "naive": SearchOptions(prune=False, cache=False, warm_start=False, eager=True,
                           finite_differences=True, staged=False, linear=False, scored=False),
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
    failed_index: dict[str, list[_Failure]] = {}
    # Nodes whose LM runs failed, to be offered to their templates' certificates if the
    # search ends without a design (``_certify_late``).
    unproven: list[tuple[_Failure, Attempt, Model, list]] = []

    def attempt(parent: _Node, ga: GroundAction):
        """Solve one child. Returns (node or None, is_goal); records stats and failures."""
        path = parent.path + (ga,)
        key = " ; ".join(map(str, path))
        seed_key = path_key(problem, path)
        try:
            model = extend(problem, parent.model, ga, defer_robot=opt.staged)
        except (ValueError, ArithmeticError) as exc:
            log.warning("could not build %s: %s", key, exc)
            result.status = Status.INCOMPLETE
            result.reason = f"could not build the constraints of {ga}: {exc}"
            return None, False
        cset = frozenset(model.constraint_keys)
        if opt.cache:
            hit = next((f for k in model.constraint_keys
                        for f in failed_index.get(k, ()) if f.keys <= cset), None)
            if hit is not None:
                stats.cache_hits += 1
                att = Attempt(tuple(map(str, path)), roles_of(path), str(ga), cached=True,
                              proof=None if hit.proof is None else f"cache: {hit.proof}",
                              note="contains a constraint set that already failed")
                hit.cited.append(att)
                result.attempts.append(att)
                return None, False
        child_state = apply(parent.state, ga, consts)
        is_goal = goal <= child_state

        def check_of(model):
            if is_goal and accept:
                return lambda x, m=model, p=path: accept(m, x, p)
            return lambda x, m=model: not penetrations(m, x, TOL.penetration_m)
        warm = (dict(zip((v.name for v in parent.model.vars), parent.x))
                if opt.warm_start and parent.x is not None else None)
        solve = lambda m, w, chk, inh, **kw: solve_node(  # noqa: E731
            m, seed_key, problem.seed, problem.solver.restarts, w, deadline, TOL, chk,
            inherited=inh, finite_differences=opt.finite_differences, linear=opt.linear,
            scored=opt.scored, **kw)
        sol = None
        held = len(parent.model.residuals)

        def run(m, w, chk, inh, **kw):
            out = solve(m, w, chk, inh, **kw)
            stats.solves += 1
            stats.lp_solves += out.method == "lp"
            stats.constant_fails += out.method == "constant"
            stats.restarts += out.restarts
            stats.phase_one += out.phase_one
            stats.restart_seeds.extend(out.seeds)
            return out

        def named(m, x):
            return dict(zip((v.name for v in m.vars), x))
        pending = bool(model.pending)
        if pending:
            # The design first, the robot's pose only for a design that works on its own: for
            # each of a few distinct designs, the robot's poses alone with the design held;
            # then, if none of them works, design and poses together. If the pose fails, say
            # what of the robot's binds while the design holds.
            first = None
            if opt.staged and model.stage_split and model.stage_split[0] > held:
                # The lift-off conditions alone first (a tenth of the residuals): most
                # designs that fail, fail there, and need not pay for the stroke's.
                early = run(model.design_only(), warm, None, held)
                if early.feasible:
                    warm = named(model.design_only(), early.x)
                else:
                    first = early
            if first is None:
                first = run(model, warm, None, held, collect=DESIGNS_PER_NODE)
            if first.feasible:
                design = model
                held = len(model.residuals)
                try:
                    model = complete(problem, model)
                except (ValueError, ArithmeticError) as exc:
                    log.warning("could not build %s: %s", key, exc)
                    result.status = Status.INCOMPLETE
                    result.reason = f"could not build the constraints of {ga}: {exc}"
                    return None, False
                cset = frozenset(model.constraint_keys)
                joint = None
                for x_d in with_optimum(design, [first.x] + first.alternatives, deadline):
                    # Each design moved inside its conditions where it can be: the re-check
                    # follows the stroke at every step, the design stage at a few.
                    warm = named(design, push_inside(design, x_d))
                    sol = run(model, warm, check_of(model), held, by_parts=True,
                              parts_only=True)
                    if sol.feasible:
                        break
                    if joint is None and sol.refusal is None:
                        # The robot's poses failed apart (not a design the re-check refused,
                        # which an LM run on the model does not fix): design and poses
                        # together, once, before the other designs. The design stage chose
                        # them blind to where the robot can reach along the stroke, the
                        # usual failure: on the 50 kg and yawed examples every design failed
                        # so, and only the joint solve, which moves the design, found the
                        # robot a way (the other designs' parts were 27 % of those solves).
                        # Where it fails the other designs go on: the last, of the largest
                        # margin, needs the least torque.
                        joint = run(model, named(design, first.x), check_of(model), held,
                                    by_parts=True)
                        if joint.feasible:
                            sol = joint
                            break
                if not sol.feasible and joint is not None:
                    sol = joint
            else:
                sol = first
        staged = opt.staged and model.stage_split and model.stage_split[0] > held \
            and not pending
        check = check_of(model)
        if sol is None:
            sol = run(model, warm, check, held)
        if staged and not sol.feasible and not sol.timed_out and sol.certificate is None \
                and not any(TEMPLATES[u["template"]].ROBOT_POSE for u in model.constraint_uses):
            # Late constraints without a robot (the stroke's end state) are solved jointly
            # (measured faster); on failure, see whether the rest holds without them and,
            # if so, try again from there and blame what fails while the rest is held.
            first = run(model.design_only(), warm, None, held)
            if first.feasible:
                sol = run(model, named(model, first.x), check, model.stage_split[0])
                held = model.stage_split[0]
            elif first.certificate is not None:
                sol = first
        if progress:
            progress(stats, key)
        if sol.timed_out and not sol.feasible:
            raise budget.Timeout
        if not sol.feasible:
            proof = None if sol.refusal else sol.certificate
            failure = _Failure(cset, proof)
            failed_index.setdefault(model.constraint_keys[-1], []).append(failure)
            att = Attempt(tuple(map(str, path)), roles_of(path), str(ga), sol,
                          design_ok=bool(sol.refusal) or held > len(parent.model.residuals),
                          proof=proof)
            result.attempts.append(att)
            if sol.certificate is None and not sol.refusal:
                unproven.append((failure, att, model,
                                 model.constraint_uses[len(parent.model.constraint_uses):]))
            log.debug("infeasible: %s (E=%.3g)", key, sol.E)
            return None, False
        if is_goal:
            result.status, result.model, result.x, result.path, result.solve = (
                Status.SOLVED, model, sol.x, path, sol)
        return _Node(child_state, model, sol.x, path), is_goal

    def budget_left() -> bool:
        if deadline is not None and time.monotonic() > deadline:
            raise budget.Timeout
        if stats.nodes_expanded >= problem.solver.max_nodes:
            result.status = Status.INCOMPLETE
            result.reason = f"node budget of {problem.solver.max_nodes} spent"
            return False
        return True

    root = _Node(initial_state(problem), Model(problem), None, ())
    try:
        with budget.until(deadline):    # also for the steps no deadline argument reaches
            if opt.eager:
                _eager(root, attempt, budget_left, stats, problem, opt)
            else:
                _lazy(root, attempt, budget_left, stats, problem, opt)
    except budget.Timeout:
        result.status, result.reason = Status.TIMEOUT, "the time budget ran out"
    if result.status is Status.INFEASIBLE and not _certify_late(unproven, stats, deadline):
        # Exhausted, but out of time before every failed node was offered to its proofs.
        # (On a node budget or a node that could not be built the answer is incomplete
        # whatever they say: they are not asked.)
        result.status, result.reason = Status.TIMEOUT, "the time budget ran out"
    if result.status is Status.TIMEOUT:
        # Past the deadline the explanation names each node's worst condition at its best
        # point, without the diagnosis' solves (an LM run per node, after the budget is spent).
        for a in result.attempts:
            if a.sol is not None:
                a.sol.diagnose(quick=True)
    if result.status is Status.INFEASIBLE:
        no_proof = [a for a in result.attempts if a.proof is None]
        if no_proof:
            # Exhausted, but not every refusal is a proof: restarts that all failed are
            # evidence, not a certificate (DESIGN §4).
            result.status = Status.INCOMPLETE
            runs = sum(a.restarts for a in no_proof)
            result.reason = (f"{len(no_proof)} of {len(result.attempts)} refused nodes have no "
                             f"certificate: their {runs} LM runs found no design, which "
                             f"proves nothing")
    return result


@dataclass
class _Failure:
    """A constraint set that failed, for the cache: what proves it (None: nothing yet), and
    the attempts the cache skipped because they contain it (their proof is its proof)."""
    keys: frozenset
    proof: str | None
    cited: list[Attempt] = field(default_factory=list)


def _certify_late(unproven, stats, deadline) -> bool:
    """Offer each node whose LM runs failed to the certificates of the templates its action
    added (``Template.certify``), in their order until one proves its conditions
    unsatisfiable in the node: that turns the failure into a proof, for the node and for
    every node the cache skipped because it contains it. Every node's next template at once,
    those that can run together (``Template.refutation``) in one batch per kind. Run only
    when the search has exhausted its choices without a design (the proofs decide between
    exit 10 and 12; a solved plan, a node budget spent, report none), so a problem with a
    design pays for none. False if the deadline passed first."""
    def proven(failure, att, use, msg):
        stats.bounds += 1
        failure.proof = att.proof = "bound"
        att.note, att.what = f"{use['label']}: {msg}", f"{use['template']}: bound"
        att.design_ok = False
        for c in failure.cited:
            c.proof = "cache: bound"
    todo = [(failure, att, model, list(uses)) for failure, att, model, uses in unproven
            if uses]
    while todo:
        batches: dict[object, list] = {}
        left = []
        for failure, att, model, uses in todo:
            if deadline is not None and time.monotonic() > deadline:
                return False
            use = uses.pop(0)
            template = TEMPLATES[use["template"]]
            job = template.refutation(model, use["args"])
            if job is not None:
                batches.setdefault(type(job), []).append((failure, att, model, uses, use, job))
                continue
            msg = template.certify(model, use["args"], deadline)
            if msg:
                proven(failure, att, use, msg)
            elif uses:
                left.append((failure, att, model, uses))
        for kind, items in batches.items():
            for (failure, att, model, uses, use, _), msg in zip(
                    items, kind.refute([it[-1] for it in items], deadline)):
                if msg:
                    proven(failure, att, use, msg)
                elif uses:
                    left.append((failure, att, model, uses))
        todo = left
    # A certificate that gave up at the deadline proved nothing: out of time, not evidence.
    return deadline is None or time.monotonic() <= deadline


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
