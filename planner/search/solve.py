"""Feasibility of one node: the residual vector r(x) of its constraints, driven to zero by
Levenberg–Marquardt (``lm.py``; scipy's MINPACK only for the naive baseline) with CasADi's
exact Jacobian, from a warm start and seeded random restarts (seed 002, eq. 1 and
Algorithm 1 lines 7–9).

ENGINEERING.md measured LM as reliable (100 % on its toy problem) at ~1.7 ms a solve with
MINPACK when r and J come from one CasADi Function evaluated once per x, which is what
``_Compiled`` does; ``lm.py`` says why smplan's own LM replaced MINPACK.
"""
from __future__ import annotations

import dataclasses
import math
import time
import zlib
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
from scipy.optimize import least_squares, linprog, minimize
from scipy.stats import qmc

from ..core.buffers import bound
from ..core.lm import levenberg_marquardt
from ..core.threads import eval_threads
from ..core.tolerances import TOL, Tolerances
from ..inputs.problem import SolverSettings
from ..model.continuous import Model, Residual


@dataclass(frozen=True)
class Worst:
    """The condition farthest from being met at a node's best point."""
    residual: Residual
    value: float

    @property
    def message(self) -> str:
        return self.residual.describe(self.value)

    @property
    def violation(self) -> float:
        return self.residual.violation(self.value)


class Refusal:
    """What ``accept`` returns to refuse a design: false, with the reason."""

    def __init__(self, reason: str):
        self.reason = reason

    def __bool__(self) -> bool:
        return False


@dataclass
class SolveResult:
    feasible: bool
    x: np.ndarray | None           # the best point found (feasible or not)
    E: float                       # its total squared scaled violation
    restarts: int                  # LM runs
    seed: int | None               # the seed of the candidates that produced x
    seeds: list[int] = field(default_factory=list)
    worst: Worst | None = None     # set at once for the LP and constants; else see diagnose()
    timed_out: bool = False
    refusal: str | None = None      # why the re-check refused the last design that met r(x)=0
    method: str = "lm"              # lm | lp (solve_linear) | constant (a constant failed)
    # What proves the node infeasible, when something does: "constant" (a condition decided
    # by the discrete choices fails), "lp" (HiGHS: the linear program has no solution). None
    # when its restarts merely failed, or the re-check refused what they found: evidence,
    # not proof.
    certificate: str | None = None
    alternatives: list = field(default_factory=list)   # other designs found (``collect``)
    phase_one: int = 0              # ``phase_one`` runs after the LM runs failed
    _diagnosis: object = field(default=None, repr=False)

    def diagnose(self, quick: bool = False) -> Worst | None:
        """The condition the node cannot meet, computed on demand (a search that ends with a
        design never asks): see ``_Diagnosis``. ``quick``: the worst condition at the best
        point, without the diagnosis' solves (a search out of time)."""
        if self.worst is None and self._diagnosis is not None:
            self.worst = self._diagnosis.quick() if quick else self._diagnosis()
            self._diagnosis = None
        return self.worst


# LM evaluations allowed per variable: converging runs of the lever examples need under 10
# per variable; the rest are stalled runs better spent on another start.
MAX_EVALS_PER_VAR = 30
# LM results are snapped to a grid of this fraction of each variable's range. scipy's MINPACK
# (C, self-contained) returns results that differ in the last bits with the process's heap
# layout: 300 identical calls under allocation churn gave 2 distinct answers 5.6e-16 apart;
# an ill-conditioned node's answer varied by 2e-9 of its range. Left alone, that noise
# decided between restarts of equal E and, about once in eight solves, led the search to
# another design. On a 1e-7 grid (0.5 µm on a 5 m range) such answers coincide unless they
# straddle a grid line, and every later step (E, the re-check, FCL) is deterministic in x.
SNAP_FRACTION = 1e-7
# LM stops at this E: each scaled residual within 1e-6 (a length within 1e-7 m, against the
# re-check's 1 mm for contacts and the solver's 0.2 mm margin inside each inequality), less
# than the snap itself moves them (1e-7 of a 5 m range is 5e-7 m). Driven on towards 0, the
# runs from a design that already met its conditions moved it through the directions in
# which they are flat: the 50 kg example's margin polish, from its search's design (E
# 2.3e-13), moved it 6-24 cm to where Krang could not follow, at every step.
CONVERGED_E = 1e-12
# A design that meets its constraints but fails the independent re-check earns its node
# REFUSED_EXTRA more LM runs, up to REFUSED_RESTARTS_FACTOR times its own on top of them: the
# whole stroke and the robot following it are checked only there (see README).
REFUSED_EXTRA = 3
REFUSED_RESTARTS_FACTOR = 3
# Weight of the parent's constraints in a failed node's diagnosis solve.
DIAGNOSIS_WEIGHT = 100.0
# Candidate starts scored per LM run: LM runs from the best of them (lowest E), so a restart
# starts where the constraints are nearly met rather than anywhere in the box. Scoring costs
# one batched CasADi call (a few ns per operation and point); an LM run costs hundreds of
# single calls plus Python per iteration.
CANDIDATES_PER_VAR = 96
MIN_CANDIDATES = 512            # a power of two (Sobol); a small box is still sampled densely
MAX_CANDIDATES = 4096
BATCH_ROWS = 512                # candidates evaluated at once, between looks at the deadline
BLOCK_ROWS = 64                 # rows of one call of a model's mapped residuals (``batch_E``)
# Two starts closer than this (in units of each variable's range, max norm) are one basin:
# the next start is the best candidate at least this far from every start already run.
MIN_START_SEPARATION = 0.05


def _key(x) -> bytes:
    """x's bits, the key of ``_Compiled``'s last evaluations: a bytes comparison, where
    ``np.array_equal`` was 1.2 s of the deep crate's search (138 928 calls, cProfile; 2.9 µs
    a call against 0.25 µs for 27 numbers, ``python -m timeit``); and exact, where it took
    -0.0 for 0.0."""
    return np.asarray(x, dtype=float).tobytes()


class _Compiled:
    """r(x) and J(x) from one CasADi Function call, cached per x (scipy asks for them apart).
    Evaluated through ``Function.buffer()`` into preallocated numpy arrays, which avoids the
    per-call DM conversions (half the time of a plain call in ENGINEERING.md's measurement).
    ``batch`` scores many points with one call of the residuals mapped over them."""

    def __init__(self, model: Model, params: list[ca.SX] | None = None):
        """``params``: symbols the residuals depend on besides the model's variables, held at
        values set with ``set_params`` (a part of a node solved with the rest held)."""
        x = model.x
        p = ca.vertcat(*params) if params else ca.SX(0, 1)
        r = ca.vertcat(*[res.expr() for res in model.residuals])
        self._sym, self._residuals, self._slack_f = (x, p), model.residuals, None
        self.n, self.m = x.numel(), r.numel()
        self.span = np.array([v.hi - v.lo for v in model.vars], dtype=float)
        # A power-of-two grid ~SNAP_FRACTION of each variable's range (see ``_lm``).
        self.grid = np.exp2(np.floor(np.log2(np.maximum(self.span, 1e-6) * SNAP_FRACTION)))
        self.f = ca.Function("rj", [x, p], [ca.densify(r), ca.densify(ca.jacobian(r, x))])
        self._r = ca.Function("r", [x, p], [ca.densify(r)])
        self._maps: dict[int, tuple] = {}       # threads -> (x, params, out, buffer, run)
        self._values = None                     # built on first use (the polish's)
        self.w = np.ones(self.m)
        self._xbuf = np.zeros(self.n)
        self._pbuf = np.zeros(p.numel())
        self._rbuf = np.zeros(self.m)
        self._Jbuf = np.zeros(self.m * self.n)          # column-major, as CasADi stores it
        self._buf, self._run = bound(self.f, (self._xbuf, self._pbuf),
                                      (self._rbuf, self._Jbuf))
        # r alone, through a buffer of its own: a fifth of (r, J)'s instructions on a lever's
        # stroke model, and LM's rejected steps (about half its evaluations) need no more.
        self._xr, self._rrbuf = np.zeros(self.n), np.zeros(self.m)
        self._buf_r, self._run_r = bound(self._r, (self._xr, self._pbuf), (self._rrbuf,))
        self._x = self._x_r = None
        self.calls = 0
        pad = max(0, self.n - self.m)                   # MINPACK's LM (the baseline) needs m >= n
        self._r_out = np.zeros(self.m + pad)
        self._r_only = np.zeros(self.m + pad)
        self._J_out = np.zeros((self.m + pad, self.n))

    def set_params(self, values) -> None:
        self._pbuf[:] = values
        self._x = self._x_r = None

    def values(self, x):
        if self._values is None:
            (xs, p), res = self._sym, self._residuals
            self._values = ca.Function("values", [xs, p], [ca.vertcat(*[r.value for r in res])])
        return self._values(x, self._pbuf)

    def weighted(self, w: np.ndarray) -> "_Compiled":
        """The same residuals, each multiplied by its weight (the diagnosis solves): the
        CasADi Function is shared, the weights are applied to its numbers."""
        out = object.__new__(_Compiled)
        out.__dict__.update(self.__dict__)
        out.w = np.asarray(w, float)
        out._x = out._x_r = None
        out._r_out, out._J_out = self._r_out.copy(), self._J_out.copy()
        out._r_only = self._r_only.copy()
        return out

    def _eval(self, x):
        key = _key(x)
        if key != self._x:
            self._xbuf[:] = x
            self._run()
            self._x = key
            self._r_out[: self.m] = self._rbuf * self.w
            self._J_out[: self.m] = self._Jbuf.reshape(self.n, self.m).T * self.w[:, None]
            self.calls += 1

    def r(self, x):
        """The residuals at x: from the last (r, J) evaluation if it was at x, else from r's
        own Function (the same expression graph, so the same numbers to the last bit)."""
        key = _key(x)
        if key == self._x:
            return self._r_out.copy()
        if key != self._x_r:
            self._xr[:] = x
            self._run_r()
            self._x_r = key
            self._r_only[: self.m] = self._rrbuf * self.w
            self.calls += 1
        return self._r_only.copy()

    def J(self, x):
        self._eval(x)
        return self._J_out.copy()

    def slack(self, x) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s, ∂s/∂x, is_equality): each condition's signed scaled distance from its aim,
        negative when an inequality is met with its margin (zero for a met equality); built
        on first use (only ``phase_one`` asks, on a node whose LM runs failed)."""
        if self._slack_f is None:
            (xs, p), res = self._sym, self._residuals
            s = ca.vertcat(*[(r.value - r.limit) / r.scale if r.op == "==" else
                             (r.value - (r.limit - r.margin)) / r.scale if r.op == "<=" else
                             ((r.limit + r.margin) - r.value) / r.scale for r in res])
            self._slack_f = ca.Function("slack", [xs, p], [s, ca.densify(ca.jacobian(s, xs))])
            self._is_eq = np.array([r.op == "==" for r in res], dtype=bool)
            # Through a buffer, as ``_eval`` (measured: the DM conversions of a plain call
            # were half of a 50 kg margin polish's 2.1 s).
            self._sl = (np.zeros(self.n), np.zeros(self.m), np.zeros(self.m * self.n))
            self._sl_run = bound(self._slack_f, (self._sl[0], self._pbuf), self._sl[1:])
        xb, sb, Jb = self._sl
        xb[:] = x
        self._sl_run[1]()
        return sb.copy(), Jb.reshape(self.n, self.m).T.copy(), self._is_eq

    def batch_E(self, X: np.ndarray, deadline: float | None = None) -> np.ndarray:
        """E (sum of squared residuals) at each row of X (k, n); inf where not finite, and
        for the rows not reached by the ``deadline`` (evaluated BATCH_ROWS at a time: 4096
        candidates of a robot's model took ~1 s, which ``--timeout`` overran; none at all
        past it: a first batch always evaluated cost the weak-arm example 0.25 s past it).
        The rows go through r mapped over BLOCK_ROWS of them, split over ``eval_threads``, and
        the last few one at a time: one map of one size per model, built in ~2 ms, where a
        map of 512 rows of a lever's stroke model took 30-60 ms to build, a quarter to a half
        of evaluating them on one thread, and each remainder's size had a map of its own."""
        E = np.full(len(X), np.inf)
        threads = eval_threads()
        if threads not in self._maps:
            # Through a buffer as ``_eval``: the DM conversions of a plain call were a quarter
            # of the scoring's time (the pedestal's polish pool, cProfile).
            f = self._r.map(BLOCK_ROWS, "thread", threads)
            xs, ps = np.zeros(BLOCK_ROWS * self.n), np.zeros(BLOCK_ROWS * self._pbuf.size)
            out = np.zeros(BLOCK_ROWS * self.m)
            self._maps[threads] = (xs, ps, out) + bound(f, (xs, ps), (out,))
        xs, ps, out, _, run = self._maps[threads]
        ps[:] = np.tile(self._pbuf, BLOCK_ROWS)     # the params, one column per row
        m = self.m
        for i in range(0, len(X), BATCH_ROWS):
            if deadline is not None and time.monotonic() > deadline:
                break
            chunk = X[i:i + BATCH_ROWS]
            k = len(chunk)
            rows = np.empty(k * m)          # row-major (k, m), as a map of k rows writes it
            whole = k - k % BLOCK_ROWS
            for j in range(0, whole, BLOCK_ROWS):
                xs[:] = chunk[j:j + BLOCK_ROWS].ravel()     # (rows, n) is CasADi's (n, rows)
                run()
                rows[j * m:(j + BLOCK_ROWS) * m] = out
            for j in range(whole, k):
                self._xr[:] = chunk[j]
                self._run_r()
                rows[j * m:(j + 1) * m] = self._rrbuf
            R = rows.reshape(k, m).T * self.w[:, None]
            with np.errstate(over="ignore", invalid="ignore"):
                e = np.sum(R * R, axis=0)
            e[~np.isfinite(e)] = np.inf
            E[i:i + k] = e
        return E


# How far inside its limit the robust pass of a design (``robust_model``) aims each
# inequality: lengths (m), and forces as a fraction of their scale (the force limit's tenth).
ROBUST_MARGIN_M = 0.005
ROBUST_MARGIN_SCALE = 0.2


def push_inside(model: Model, x: np.ndarray, tol: Tolerances = TOL) -> np.ndarray:
    """A design moved inside its conditions where it can be, from one on their edge: one LM
    run on the model with every inequality's margin raised to ROBUST_MARGIN_M (lengths) or
    ROBUST_MARGIN_SCALE of its scale (other units), whose least-squares compromise is kept if
    it still meets the model's own conditions. The conditions the design stage samples (the
    stroke's every sixth step) then hold between the samples too, where the re-check looks
    (measured: most of the 100 kg example's refusals were a centre of pressure a few
    millimetres out between samples)."""
    x_r, _ = _lm(compiled(robust_model(model)), x)
    comp = compiled(model)
    r, r0 = comp.r(x_r), comp.r(x)
    # Kept only if no condition is further from met than it was: the compromise may trade a
    # margin here for a violation there (measured: a 100 kg design's fulcrum centre of
    # pressure pushed 5 mm out, E 2e-7 -> 2.4e-5, which left the robot's poses too little of
    # feasible_E to be found on two seeds of six).
    worse = np.abs(r) > np.maximum(np.abs(r0), np.sqrt(tol.feasible_E) * 1e-2)
    return x_r if np.all(np.isfinite(r)) and not worse.any() and \
        math.fsum(r * r) <= tol.feasible_E else x


def robust_model(model: Model) -> Model:
    """The model with every inequality's margin raised to ROBUST_MARGIN_M (lengths) or
    ROBUST_MARGIN_SCALE of its scale (other units), built once per model."""
    robust = getattr(model, "_robust", None)
    if robust is None:
        robust = model.child()
        robust.residuals = [dataclasses.replace(
            r, margin=max(r.margin, ROBUST_MARGIN_M if r.unit == "m"
                          else ROBUST_MARGIN_SCALE * r.scale)) if r.op != "==" else r
            for r in model.residuals]
        model._robust = robust
    return robust


def compiled(model: Model) -> _Compiled:
    """The model's compiled residuals, built once per model (a node solved in stages, or
    tried with several designs, asks again)."""
    c = getattr(model, "_compiled", None)
    if c is None or c.m != len(model.residuals) or c.n != len(model.vars):
        c = _Compiled(model)
        model._compiled = c
    return c


def restart_seed(problem_seed: int, node_key: str, k: int) -> int:
    """A restart's seed depends only on the problem seed, the node and the restart index, so a
    node gets the same starts whatever order the search reaches it in."""
    ss = np.random.SeedSequence(entropy=problem_seed,
                                spawn_key=(zlib.crc32(node_key.encode()), k + 1))
    return int(ss.generate_state(1)[0])


def sample(model: Model, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.array([rng.uniform(v.lo, v.hi) for v in model.vars])


# Relative sizes of the perturbations of the warm start in the candidate pool.
LOCAL_SCALES = (0.02, 0.05, 0.1, 0.2, 0.4)


def candidates(model: Model, seed: int, warm: dict[str, float] | None, count: int
               ) -> np.ndarray:
    """``count`` candidate starts (rows), drawn with one seeded generator: half spread over
    the variables' sampling box (a scrambled Sobol sequence: a thin feasible region is hit
    as often by every seed, where independent uniform draws leave gaps); with a warm start
    (the parent's solution, by variable name), the warm point itself, a quarter with the
    parent's values and the new variables drawn (the parent's design is often nearly
    right), and a quarter with the parent's values perturbed by a growing fraction of each
    range (which keeps the search from depending on the parent's particular solution)."""
    rng = np.random.default_rng(seed)
    lo = np.array([v.lo for v in model.vars])
    hi = np.array([v.hi for v in model.vars])
    n = len(lo)
    m = int(np.ceil(np.log2(max(count, 2))))
    spread = qmc.Sobol(n, scramble=True, seed=rng).random_base2(m)[:count]
    X = lo + spread * (hi - lo)
    if warm:
        known = np.array([v.name in warm for v in model.vars])
        x_w = np.array([warm.get(v.name, 0.0) for v in model.vars])
        quarter = count // 4
        cond = X[count // 2: count // 2 + quarter]
        cond[:, known] = x_w[known]
        pert = X[count // 2 + quarter:]
        scale = np.array(LOCAL_SCALES)[rng.integers(0, len(LOCAL_SCALES), len(pert))]
        pert[:, known] = x_w[known] + rng.normal(0.0, 1.0, (len(pert), known.sum())) * \
            scale[:, None] * (hi - lo)[known]
        if known.all():
            X[-1] = x_w
    return X


def solve_node(model: Model, node_key: str, problem_seed: int, restarts: int,
               warm: dict[str, float] | None = None, deadline: float | None = None,
               tol: Tolerances = TOL, accept=None, inherited: int = 0,
               finite_differences: bool = False, linear: bool = True,
               scored: bool = True, by_parts: bool = False, parts_only: bool = False,
               collect: int = 1, hint: dict[str, float] | None = None) -> SolveResult:
    """LM runs from the best of many scored candidate starts (``candidates``), at most
    ``1 + restarts`` of them; stop at the first whose E <= tol.feasible_E and which
    ``accept`` (the final design's independent re-check, at goal nodes) does not refuse.
    ``warm`` maps variable names to the parent's solution. Without ``scored`` (the naive
    baseline) the starts are the seed's plain restarts: the warm start, then uniform samples.
    With ``by_parts``, the variables ``warm`` does not give are first solved in independent
    groups with the warm ones held (``_solve_parts``: the robot's two poses, each alone),
    and the whole from what they give; with ``parts_only`` too, nothing else is tried.
    ``collect`` > 1 keeps going after the first design, up to that many distinct ones
    (``SolveResult.alternatives``), within the same LM runs. ``hint`` (by name) seeds the
    parts' starts with an earlier solution of theirs (a design being polished).

    First, the cheap part: a residual that is a constant (a height fixed by the discrete
    choices) and fails makes the node infeasible with no solve. With ``linear``, a node whose
    residuals are all affine in x is solved as a linear program instead (``solve_linear``)."""
    if deadline is not None and time.monotonic() > deadline:
        # Past it, not even the model's compilation (a robot part's affine test and CasADi
        # Functions took 0.7 s past a --timeout).
        return SolveResult(False, None, np.inf, 0, None, timed_out=True)
    if model.dead is not None:
        r = model.residuals[model.dead]
        return SolveResult(False, None, np.inf, 0, None, worst=Worst(r, float(ca.DM(r.value))),
                           method="constant", certificate="constant")
    form = affine_form(model)
    if form.failed_constant is not None:
        i = form.failed_constant
        return SolveResult(False, None, np.inf, 0, None, worst=Worst(
            model.residuals[i], float(form.c[i])), method="constant", certificate="constant")
    if linear and form.A is not None:
        return solve_linear(model, form, accept, inherited, tol)
    comp = compiled(model)
    best = SolveResult(False, None, np.inf, 0, None)
    if not comp.n:
        return _no_variables(model, comp, best, accept, tol)
    pool_seed = restart_seed(problem_seed, node_key, -1)
    best.seeds = [pool_seed]
    x_p = None
    if by_parts and warm:
        # The groups' solutions first (also when a group failed: its best point is still a
        # start near the rest's solution).
        x_p = _solve_parts(model, warm, problem_seed, node_key, restarts, deadline, tol,
                           hint)
        if parts_only:
            if x_p is not None:
                best.x, best.E = snapped(comp, x_p)
                x_p = best.x
                if best.E <= tol.feasible_E:
                    verdict = True if accept is None else accept(x_p)
                    best.feasible = bool(verdict)
                    best.refusal = None if verdict else getattr(verdict, "reason", None)
            return best

    def pool() -> tuple[np.ndarray, list[int]]:
        """The starts (rows) and the order to run them in."""
        if scored:
            count = min(MAX_CANDIDATES, max(MIN_CANDIDATES, CANDIDATES_PER_VAR * comp.n))
            X = candidates(model, pool_seed, warm, count)
            E = comp.batch_E(X, deadline)
            if comp.n <= REFINE_MAX_VARS:
                X, E = _refine(model, comp, X, E, pool_seed, deadline)
            return X, list(np.argsort(E, kind="stable"))
        X = np.array([sample(model, restart_seed(problem_seed, node_key, k))
                      for k in range(1 + restarts * (1 + REFUSED_RESTARTS_FACTOR))])
        if warm:
            X[0] = [warm.get(v.name, X[0, i]) for i, v in enumerate(model.vars)]
        return X, list(range(len(X)))
    # With the parts' point, the pool is built only if a start past it is needed: scoring a
    # whole goal model's 2592 candidates was 0.59 s of the 100 kg and short-plank solves
    # (seed 0), whose first run, from the parts' point, found the design.
    if x_p is None:
        X, order = pool()
    else:
        X, order = x_p[None, :], [0]
    pooled = x_p is None
    span = np.array([max(v.hi - v.lo, 1e-12) for v in model.vars])
    # A node of few variables has its box covered by the scored candidates: LM from the best
    # few distinct ones decides it as well as from many (2 + 2n runs at the default restarts;
    # all of them for the unscored baseline).
    budget = 1 + restarts if not scored else min(1 + restarts, few_var_runs(comp.n, restarts))
    used: list[np.ndarray] = []
    found: list[tuple[np.ndarray, float]] = []
    ends: list[tuple[float, np.ndarray]] = []       # every LM run's (E, end point)
    while (order or not pooled) and best.restarts < budget:
        if deadline is not None and time.monotonic() > deadline:
            best.timed_out = True
            break
        if not order:
            X_pool, order_pool = pool()
            X, order, pooled = np.vstack([X, X_pool]), [i + 1 for i in order_pool], True
            continue
        i = order.pop(0)
        if scored and any(np.max(np.abs(X[i] - u) / span) < MIN_START_SEPARATION for u in used):
            continue
        used.append(X[i])
        x, E = _lm(comp, X[i], finite_differences, deadline)
        best.restarts += 1
        ends.append((E, x))
        if E < best.E:
            best.x, best.E, best.seed = x, E, pool_seed
        if E <= tol.feasible_E:
            kept = _offer(x, E, found, span, accept, best)
            if kept and len(found) >= collect:
                break
            if kept is False:
                # The constraints hold but the re-check (the stroke, FCL) refused: that check
                # gets LM runs of its own.
                budget = min(budget + REFUSED_EXTRA,
                             (1 + REFUSED_RESTARTS_FACTOR) * (1 + restarts))
    if not found and ends and scored and not best.timed_out:
        found = _phase_one_runs(comp, ends, span, best, accept, tol, collect, deadline)
    if not found and scored and not best.timed_out and comp.n <= SPREAD_MAX_VARS and \
            best.E <= PHASE_ONE_MAX_E * tol.feasible_E:
        found = _spread_runs(model, comp, span, best, accept, tol, collect, deadline)
    if found:
        best.feasible, (best.x, best.E) = True, found[0]
        best.alternatives = [x for x, _ in found[1:]]
        return best
    if best.x is None:
        return best
    x0 = X[0] if warm else best.x
    best._diagnosis = _Diagnosis(model, comp, best.x, x0 if warm and inherited else None,
                                 inherited)
    return best


def _phase_one_runs(comp, ends, span, best, accept, tol, collect: int = 1,
                    deadline: float | None = None) -> list[tuple[np.ndarray, float]]:
    """``phase_one`` from the best distinct LM end points: the distinct designs it gives that
    ``accept`` does not refuse, up to ``collect``, as ``solve_node``'s ``found``."""
    starts: list[np.ndarray] = []
    for E, x in sorted(ends, key=lambda e: e[0]):
        if len(starts) >= PHASE_ONE_RUNS or not E <= PHASE_ONE_MAX_E * tol.feasible_E:
            break
        if not any(np.max(np.abs(x - y) / span) < MIN_START_SEPARATION for y in starts):
            starts.append(x)
    return _local_runs(starts, lambda x0: phase_one(comp, x0, deadline), comp, span, best,
                       accept, tol, collect, deadline)


def few_var_runs(n: int, restarts: int) -> int:
    """At most this many LM runs for a scored node of ``n`` variables: 2 + 2n up to the
    default restarts, in proportion past them (``solver: {restarts: 96}`` gives 8x), so that
    asking for more restarts asks for more everywhere. Measured before it scaled: a random
    lever problem searched with 96 restarts made the same 236 LM runs as with 12 (every
    design stage held at 2 + 2n), so the completeness benchmark's "8x the restarts" reruns
    were the default search again."""
    return math.ceil((2 + 2 * n) * max(1.0, restarts / SolverSettings().restarts))


def _spread_runs(model, comp, span, best, accept, tol, collect: int = 1,
                 deadline: float | None = None) -> list[tuple[np.ndarray, float]]:
    """For a node of few variables whose LM runs ended near a design: the point of largest
    least slack of all its inequalities (``exact_margin`` with every one in focus) from
    ``design_starts``, the same for every seed; the designs it gives that ``accept`` does not
    refuse, up to ``collect``. LM's runs can all end in a basin where the conditions cannot
    all hold while another basin holds designs: the 100 kg example at seed 7 (of 0-19, three
    ended "incomplete" so) had its design stage's 8 LM runs end at E = 1.1e-4, where the
    largest least slack is still short of met; from 5 of the 8 spread starts it is met
    (E ~ 1e-30)."""
    every = np.ones(len(model.residuals), dtype=bool)
    return _local_runs(design_starts(model),
                       lambda x0: exact_margin(model, comp, x0, every, deadline), comp, span,
                       best, accept, tol, collect, deadline)


def _local_runs(starts, local, comp, span, best, accept, tol, collect: int,
                deadline: float | None) -> list[tuple[np.ndarray, float]]:
    """``local`` (a constrained solve: a point or None) from each of ``starts`` until
    ``collect`` distinct designs that ``accept`` does not refuse are found; each run counts
    in ``best.phase_one`` and the best point is kept in ``best``."""
    found: list[tuple[np.ndarray, float]] = []
    for x0 in starts:
        if deadline is not None and time.monotonic() > deadline:
            best.timed_out = True
            break
        x = local(x0)
        best.phase_one += 1
        if x is None:
            continue
        x, E = snapped(comp, x)
        if E < best.E:
            best.x, best.E = x, E
        if E <= tol.feasible_E and _offer(x, E, found, span, accept, best) and \
                len(found) >= collect:
            break
    return found


def _offer(x, E, found, span, accept, best) -> bool | None:
    """A point that meets the node's conditions, offered to ``found``: None if it is one
    already there (nearer than MIN_START_SEPARATION), True if kept, False if ``accept`` (the
    independent re-check) refused it, its reason then in ``best.refusal``."""
    if any(np.max(np.abs(x - y) / span) < MIN_START_SEPARATION for y, _ in found):
        return None
    verdict = True if accept is None else accept(x)
    if verdict:
        found.append((x, E))
        return True
    best.refusal = getattr(verdict, "reason", None) or best.refusal
    return False


def solve_held(model: Model, held: dict[str, float], problem_seed: int, node_key: str,
               restarts: int, deadline: float | None = None, tol: Tolerances = TOL,
               hint: dict[str, float] | None = None) -> tuple[np.ndarray | None, float]:
    """The variables ``held`` does not give (a design's robot poses), solved in their
    independent groups with those held (``_solve_parts``): the whole point on the variables'
    grid and its E, or (None, inf) when there is nothing to split."""
    x = _solve_parts(model, held, problem_seed, node_key, restarts, deadline, tol, hint)
    if x is None:
        return None, np.inf
    return snapped(compiled(model), x)


def _solve_parts(model: Model, warm: dict[str, float], problem_seed: int, node_key: str,
                 restarts: int, deadline, tol, hint: dict[str, float] | None = None
                 ) -> np.ndarray | None:
    """The variables ``warm`` does not give, with those it gives held, split into groups no
    residual joins (the Jacobian's sparsity), each solved on its own: a small problem each
    instead of one large one (the push node's two robot poses are 6 variables and ~160
    residuals apiece against 15 and ~600 together). Returns the whole point (a group that
    found no solution gives its best), or None if there is nothing to split."""
    names = [v.name for v in model.vars]
    x = np.array([warm.get(n, 0.0) for n in names])
    held = [i for i, n in enumerate(names) if n in warm]
    parts = _parts(model, tuple(n in warm for n in names))
    if parts is None:
        return None
    for g, (idx, part) in enumerate(parts):
        comp = compiled(part)
        comp.set_params(x[held])
        part_hint = {v.name: hint[v.name] for v in part.vars if v.name in hint} if hint \
            else None
        if part_hint and len(part_hint) == len(part.vars):
            # A design being polished moves little from one margin to the next, and the
            # robot's last poses for it are usually one LM run from its poses for this one
            # (measured on the 50 kg example: the candidate pools of these parts were a
            # third of the solve).
            x_h, E_h = _lm(comp, np.array([part_hint[v.name] for v in part.vars]),
                           deadline=deadline)
            if E_h <= tol.feasible_E:
                x[idx] = x_h
                continue
        # The same part with the same held values gives the same answer (the search is
        # deterministic): the joint fallback of a design that ``push_inside`` left as it was
        # asks again for what the parts-only solve just found.
        memo = part.__dict__.setdefault("_memo", {})
        key = (node_key, problem_seed, restarts, x[held].tobytes(),
               tuple(sorted(part_hint.items())) if part_hint else None)
        if key in memo:
            sol_x = memo[key]
        else:
            sol = solve_node(part, f"{node_key} ; part {g}", problem_seed, restarts,
                             warm=part_hint or None, deadline=deadline, tol=tol, linear=False)
            sol_x = sol.x
            if not sol.timed_out:
                memo[key] = None if sol_x is None else sol_x.copy()
        if sol_x is not None:
            x[idx] = sol_x
    return x


def _parts(model: Model, known: tuple[bool, ...]):
    """The groups of ``_solve_parts`` for the variables not ``known``, built once per model:
    [(variable indices, a Model of the group's variables and residuals whose compiled form
    takes the known variables as parameters)]."""
    cache = model.__dict__.setdefault("_parts_cache", {})
    if known in cache:
        return cache[known]
    free = [i for i, k in enumerate(known) if not k]
    held = [i for i, k in enumerate(known) if k]
    if not free or not held:
        cache[known] = None
        return None
    r = ca.vertcat(*[res.value for res in model.residuals])
    xf = ca.vertcat(*[model.syms[i] for i in free])
    rows, cols = ca.jacobian_sparsity(r, xf).get_triplet()
    # Union-find over the free variables, joined by every residual that uses two of them.
    parent = list(range(len(free)))

    def root(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a
    by_row: dict[int, list[int]] = {}
    for i, j in zip(rows, cols):
        by_row.setdefault(i, []).append(j)
    for js in by_row.values():
        for j in js[1:]:
            parent[root(j)] = root(js[0])
    groups: dict[int, list[int]] = {}
    for j in range(len(free)):
        groups.setdefault(root(j), []).append(j)
    params = [model.syms[i] for i in held]
    out = []
    for g, js in sorted(groups.items()):
        idx = [free[j] for j in js]
        part = Model(model.problem)
        part.vars = [model.vars[i] for i in idx]
        part.syms = [model.syms[i] for i in idx]
        part.residuals = [model.residuals[i] for i in sorted(by_row)
                          if root(by_row[i][0]) == g]
        part._compiled = _Compiled(part, params)
        out.append((idx, part))
    cache[known] = out
    return out


# A node of at most this many variables gets its candidates refined (``_refine``).
REFINE_MAX_VARS = 4
REFINE_SPREADS = (0.1, 0.03, 0.01)
REFINE_KEEP = 24


def _refine(model: Model, comp: _Compiled, X: np.ndarray, E: np.ndarray, seed: int,
            deadline: float | None = None):
    """More candidates around the best ones, in rounds of shrinking spread (10 %, 3 %, 1 %
    of each range), all scored: a node of few variables whose conditions meet only in a thin
    region (a lever whose stroke, robot and fulcrum all bind) has few candidates in it, and
    LM from the nearest ones finds the nearer local minimum of the violation instead."""
    rng = np.random.default_rng([seed, 1])
    span = np.array([v.hi - v.lo for v in model.vars])
    for spread in REFINE_SPREADS:
        best = X[np.argsort(E, kind="stable")[:REFINE_KEEP]]
        per = len(X) // (2 * REFINE_KEEP) or 1
        new = np.repeat(best, per, axis=0) + rng.normal(0.0, 1.0, (len(best) * per,
                                                                  len(span))) * spread * span
        X, E = np.vstack([X, new]), np.concatenate([E, comp.batch_E(new, deadline)])
    return X, E


def _no_variables(model, comp, best, accept, tol) -> SolveResult:
    """A node with every variable fixed by its choices: its residuals are numbers."""
    x = np.zeros(0)
    r = comp.r(x)
    best.x, best.E, best.restarts = x, float(np.sum(r * r)), 0
    if best.E <= tol.feasible_E:
        verdict = True if accept is None else accept(x)
        if verdict:
            best.feasible = True
            return best
        best.refusal = getattr(verdict, "reason", None)
    best.worst = worst_condition(model, comp, x)
    return best


class _Diagnosis:
    """What a failed node cannot meet: the condition farthest from met at its best point, or,
    with the parent's conditions held (``inherited`` of them, weighted DIAGNOSIS_WEIGHT), what
    the new action's conditions cannot meet while the parent's design holds: the least-squares
    compromise of the restarts bends the parent's geometry instead. Run only when asked (an
    explanation is written), never on a search that finds a design."""

    def __init__(self, model, comp, x_best, x_warm, inherited):
        self.model, self.comp, self.x_best = model, comp, x_best
        self.x_warm, self.inherited = x_warm, inherited

    def quick(self) -> Worst | None:
        return worst_condition(self.model, self.comp, self.x_best)

    def __call__(self) -> Worst | None:
        model, comp = self.model, self.comp
        best = worst_condition(model, comp, self.x_best)
        if self.x_warm is None:
            return best
        w = np.ones(comp.m)
        w[: self.inherited] = DIAGNOSIS_WEIGHT
        # A joint's range is held too: a robot can fall short of torque, never of a range.
        w[[i for i, r in enumerate(model.residuals) if r.hard]] = DIAGNOSIS_WEIGHT
        caps = [i for i, r in enumerate(model.residuals) if r.capacity]
        x0 = self.x_warm
        if caps:
            # Is it what the robot can give, or where it can be? Without its capacity limits
            # (torques): if the rest can be met, hold all of it and bend only the torques.
            w0 = w.copy()
            w0[caps] = 0.0
            x1, E1 = _lm(comp.weighted(w0), x0)
            if E1 <= TOL.feasible_E:
                w = np.full(comp.m, DIAGNOSIS_WEIGHT)
                w[caps] = 1.0
                x0 = x1
        x, E = _lm(comp.weighted(w), x0)
        worst = worst_condition(model, comp, x) if np.isfinite(E) else None
        return worst if worst is not None and np.isfinite(worst.value) else best


def along_conditions(model: Model, x0: np.ndarray) -> tuple[np.ndarray, float]:
    """One LM run from x0 with every condition but the polishable limits (the hand force's)
    weighted DIAGNOSIS_WEIGHT: from a design that meets them, towards the tightened limits
    along them, where a plain run trades one for the other. The point on the grid and its
    plain E. Measured: the pedestal example's design at seed 0 sits where three conditions on
    its contact and bite meet (the lever still reaching the load at the tip-over, the bite at
    the slot's depth), and plain runs towards a 10 % smaller force moved those too and ended
    at E 1.6e-4, so the polish kept 91.7 N where moving the hand along the lever gives less
    (80.8 N with this run)."""
    comp = compiled(model)
    w = np.where([r.polish for r in model.residuals], 1.0, DIAGNOSIS_WEIGHT)
    x, _ = _lm(comp.weighted(w), x0)
    return snapped(comp, x)


def _lm(comp: _Compiled, x0: np.ndarray, finite_differences: bool = False,
        deadline: float | None = None) -> tuple[np.ndarray, float]:
    method = "lm" if comp.m >= comp.n else "trf"
    if not np.all(np.isfinite(comp.r(x0))):
        return x0, np.inf
    if finite_differences:          # the naive baseline: MINPACK with 2-point derivatives
        try:
            x = least_squares(comp.r, x0, jac="2-point", method=method, xtol=1e-12,
                              ftol=1e-12, gtol=1e-12,
                              max_nfev=MAX_EVALS_PER_VAR * (comp.n + 1)).x
        except (ValueError, np.linalg.LinAlgError):
            x = x0
    else:
        x = levenberg_marquardt(lambda z: (comp.r(z), comp.J(z)), x0, residuals=comp.r,
                                max_evals=MAX_EVALS_PER_VAR * (comp.n + 1),
                                target=TOL.feasible_E, deadline=deadline,
                                converged=CONVERGED_E)
    return snapped(comp, x)


def snapped(comp: _Compiled, x: np.ndarray) -> tuple[np.ndarray, float]:
    """x on the variables' grid (SNAP_FRACTION) and its E there, summed exactly
    (order-independent); inf where a residual is not finite (a NaN anywhere is no
    solution)."""
    x = np.round(x / comp.grid) * comp.grid
    r = comp.r(x)
    E = math.fsum(r * r) if np.all(np.isfinite(r)) else np.inf
    return x, (E if np.isfinite(E) else np.inf)


# Phase one: where a node's LM runs all end short of a design, the best PHASE_ONE_RUNS of
# their end points are handed to a constrained solver that maximises the least slack t of the
# inequalities (each g_i(x) + t <= 0, the equalities held, t <= PHASE_ONE_SLACK), the
# textbook's way to a feasible point of a system of inequalities. Why: LM on the residuals
# max(0, g) stops where two conditions that pull opposite ways meet at a kink — measured on
# the 100 kg example's winning node: all 8 runs of seed 4 ended on the kink between the
# fulcrum's friction and its centre of pressure (E 1.04e-4, just over feasible_E) while
# designs with E = 0 lie 0.15 m further along the hand offset; SLSQP's active set follows
# such a kink. A start like any other: what it finds is checked as every LM result is.
PHASE_ONE_RUNS = 3
# Only from LM ends this close to feasible (E <= PHASE_ONE_MAX_E * feasible_E): phase one is a
# local method, and from far off it only spends time (measured: robot poses that missed by
# E ~ 2-3 took 17 s of a 23 s search on the short-plank example's seed 1). Not 10x: that
# spared the 50 kg example ~8 % (runs from the robot's poses at E ~ 4e-3 that found
# nothing), but the short-plank example then failed seeds 9, 11 and 19 of 0-19.
PHASE_ONE_MAX_E = 100.0
# Nodes of at most this many variables whose LM runs ended within PHASE_ONE_MAX_E of a design
# also get ``_spread_runs`` (a lever's design stage has 3).
SPREAD_MAX_VARS = 8
# Where the rounds stop: every condition met with its own margin (t >= 0). Not deeper: the
# least slack grows towards an edge of the design region that is not the robot's (measured:
# driven to t = 0.017 the 100 kg design's hand offset went from 0.60 to 0.72 m, with 294 N
# at lift-off, and Krang could not follow its stroke; push_inside then centres it).
PHASE_ONE_SLACK = 0.0
PHASE_ONE_ROUNDS = 10
PHASE_ONE_ITERS = 30
# The rounds' trust region, in units of each variable's range: some conditions are flat
# penalties away from where they hold (a lever that misses the load at a tilt), which an
# unbounded SLSQP step jumped into and could not leave (measured on the same node).
PHASE_ONE_STEP = (0.02, 0.1, 1e-4)      # first, largest, smallest
PHASE_ONE_NEAR = 0.5                    # scaled units (5 cm; half the force scale)
PHASE_ONE_EQ_SLACK = 1e-3               # scaled: how far an equality may be off in a round
# With a focus (the margin polish): how far a held inequality may be past its limit after a
# round (scaled; SLSQP's linearised steps overshoot by ~1e-9..1e-8, and a looser bound let
# the margin grow at the held conditions' expense), the most rounds, and the least gain a
# round must make for the next one (scaled units: 5e-3 of the force scale is 0.05 % of the
# limit). Measured on the 50 kg example (seeds 0-3): the margin reached in 6-20 rounds.
PHASE_ONE_HELD_SLACK = 1e-6
MARGIN_ROUNDS = 40
MARGIN_ITERS = 8
MARGIN_MIN_GAIN = 5e-3
# SLSQP's iterations for ``exact_margin`` at most (the 100 kg and pedestal examples' design
# stages converge in 2-6 from the search's design).
EXACT_MARGIN_ITERS = 100
# Spread starts of the design's exact margin besides the search's design (``design_starts``).
DESIGN_STARTS = 8


def phase_one(comp: _Compiled, x0: np.ndarray, deadline: float | None = None,
              focus: np.ndarray | None = None, trail: list | None = None
              ) -> np.ndarray | None:
    """max t s.t. s_i(x) + t <= 0 (the inequalities x can move), s_j(x) = 0 (the equalities
    it can move) from x0 (``_Compiled.slack``), by SLSQP in rounds within a trust region
    that grows after a round that raised the least slack and left no more conditions failing
    where they are flat and the equalities no further from met, and shrinks otherwise. The
    best point (None if no round improved on x0, or past the ``deadline``).

    With ``focus`` (a mask of the residuals), t is the least slack of the focused
    inequalities only, the others are held met (s_i <= 0, within PHASE_ONE_HELD_SLACK), t
    has no cap and the rounds stop once one gains less than MARGIN_MIN_GAIN: the largest
    margin of those conditions (the hand force's, ``api.polish_margin``). ``trail``, if
    given, gets every point a round moved to, in order (the best last)."""
    n = comp.n
    s, J, eq = comp.slack(x0)
    if not np.all(np.isfinite(s)) or not np.all(np.isfinite(J)):
        return None
    moves = np.max(np.abs(J), axis=1) > 1e-10      # not a constant up to round-off
    ineq, eqs = ~eq & moves, eq & moves
    held = np.zeros_like(ineq)
    if focus is not None:
        ineq, held = ineq & focus, ineq & ~focus
    if not ineq.any() or eqs.sum() >= n:
        return None
    span = np.array([max(v, 1e-12) for v in comp.span])
    cap = PHASE_ONE_SLACK if focus is None else None
    rounds = PHASE_ONE_ROUNDS if focus is None else MARGIN_ROUNDS

    def merit(x):
        s, J, _ = comp.slack(x)
        if not np.all(np.isfinite(s)) or not np.all(np.isfinite(J)):
            return -np.inf, (np.inf, np.inf, np.inf)
        # The least slack, and how many conditions fail where they are flat: a penalty's
        # plateau (a lever that misses the load) can hold a larger least slack than the way
        # out of it, but no round leads out of it.
        stuck = (s > 1e-9) & ~eq & (np.max(np.abs(J), axis=1) <= 1e-10)
        return float(np.min(-s[ineq])), (float(np.sum(stuck)),
                                         float(np.max(np.abs(s[eqs]), initial=0.0)),
                                         float(np.max(s[held], initial=0.0)))
    cache: dict[bytes, tuple] = {}

    def at(z):
        k = z[:n].tobytes()
        if k not in cache:
            cache.clear()
            cache[k] = comp.slack(z[:n])
        return cache[k]
    m_e = int(eqs.sum())
    x, (t, bad) = x0, merit(x0)
    step, grown, smallest = PHASE_ONE_STEP
    improved = False
    for _ in range(rounds):
        if (cap is not None and t >= cap) or step < smallest:
            break
        if deadline is not None and time.monotonic() > deadline:
            return None
        # The round's subproblem holds only the inequalities within PHASE_ONE_NEAR of the
        # least slack (a tenth of a design node's ~340, and SLSQP's work grows with their
        # number), and of the held ones those within PHASE_ONE_NEAR of their limit; the
        # round's result is judged on all of them (``merit``).
        s_x = comp.slack(x)[0]
        near = ineq & (-s_x <= t + PHASE_ONE_NEAR)
        m_i = int(near.sum())
        cons = [{"type": "ineq", "fun": lambda z, k=near: -at(z)[0][k] - z[n],
                 "jac": lambda z, k=near, c=m_i: np.hstack([-at(z)[1][k], -np.ones((c, 1))])}]
        # A held condition the start misses by a little (within feasible_E) may stay missed
        # by as much: the round is to raise the margin, not to trade it for that.
        kept = held & (s_x >= -PHASE_ONE_NEAR)
        if kept.any():
            cons.append({"type": "ineq",
                         "fun": lambda z, k=kept, a=np.maximum(s_x[kept], 0.0): a - at(z)[0][k],
                         "jac": lambda z, k=kept, c=int(kept.sum()):
                         np.hstack([-at(z)[1][k], np.zeros((c, 1))])})
        if m_e:
            cons.append({"type": "eq", "fun": lambda z: at(z)[0][eqs],
                         "jac": lambda z: np.hstack([at(z)[1][eqs], np.zeros((m_e, 1))])})
        z0 = np.concatenate([x, [t if cap is None else min(t, cap)]])
        bounds = [(a - step * w, a + step * w) for a, w in zip(x, span)] + [(None, cap)]
        with np.errstate(all="ignore"):
            try:
                res = minimize(lambda z: -z[n], z0, method="SLSQP", constraints=cons,
                               jac=lambda z: np.concatenate([np.zeros(n), [-1.0]]),
                               bounds=bounds, options={"maxiter": PHASE_ONE_ITERS if
                                                       focus is None else MARGIN_ITERS})
            except (ValueError, np.linalg.LinAlgError):
                break
        x_new = np.asarray(res.x[:n], float)
        t_new, bad_new = merit(x_new) if np.all(np.isfinite(x_new)) else \
            (-np.inf, (np.inf, np.inf, np.inf))
        # SLSQP stopped at its iteration cap may leave the equalities further from met: such
        # a round does not count (the final E check would refuse its point anyway).
        if t_new > t and bad_new[0] <= bad[0] and \
                bad_new[1] <= max(bad[1], PHASE_ONE_EQ_SLACK) and \
                bad_new[2] <= max(bad[2], PHASE_ONE_HELD_SLACK):
            gain = t_new - t
            x, t, bad, improved = x_new, t_new, bad_new, True
            if trail is not None:
                trail.append(x)
            step = min(2 * step, grown)
            if focus is not None and gain < MARGIN_MIN_GAIN:
                break
        else:
            step /= 4
    return x if improved else None


def polish_focus(model: Model) -> np.ndarray:
    """The residuals the margin polish maximises the least slack of (the hand-force limits):
    a mask over ``model.residuals``."""
    return np.array([r.polish for r in model.residuals], dtype=bool)


def design_starts(model: Model, count: int = DESIGN_STARTS) -> list[np.ndarray]:
    """``count`` points spread over the variables' box (an unscrambled Sobol sequence after
    its first point, the box's corner): the same for every seed, name and frame."""
    d = len(model.vars)
    u = qmc.Sobol(d, scramble=False).random_base2(math.ceil(math.log2(count + 1)))[1:count + 1]
    lo = np.array([v.lo for v in model.vars])
    hi = np.array([v.hi for v in model.vars])
    return list(lo + u * (hi - lo))


def exact_margin(model: Model, comp: _Compiled, x0: np.ndarray, focus: np.ndarray,
                 deadline: float | None = None) -> np.ndarray | None:
    """max t s.t. s_i(x) + t <= 0 for the ``focus`` inequalities, s_j(x) <= 0 for every other
    one, s_k(x) = 0 for the equalities and the variables within their bounds, by one SLSQP
    run from x0 over all of them (no trust region, no subset): the point, or None where
    SLSQP fails or its point misses a condition by more than PHASE_ONE_HELD_SLACK. Meant for
    a design stage's few variables (the 100 kg lever's 3; the whole goal model's robot
    poses make it a problem for ``phase_one``'s rounds). Unlike ``phase_one``'s rounds, a
    start that meets the other conditions only within LM's tolerance (feasible_E) does not
    keep what that tolerance lends it: that is what made the 100 kg design's force depend
    on the start (228.0-247.5 N by seed, the lower ones riding ~0.8 mm inside a
    fulcrum-pressure condition's aim; held met, all 247.5 N)."""
    if deadline is not None and time.monotonic() > deadline:
        return None
    n = comp.n
    s, J, eq = comp.slack(x0)
    if not np.all(np.isfinite(s)) or not np.all(np.isfinite(J)):
        return None
    moves = np.max(np.abs(J), axis=1) > 1e-10
    limits, held, eqs = ~eq & moves & focus, ~eq & moves & ~focus, eq & moves
    if not limits.any():
        return None
    cache: dict[bytes, tuple] = {}

    def at(z):
        k = z[:n].tobytes()
        if k not in cache:
            cache.clear()
            cache[k] = comp.slack(z[:n])
        return cache[k]

    def rows(mask, t_coef):
        c = int(mask.sum())
        return {"type": "ineq",
                "fun": lambda z: -at(z)[0][mask] + t_coef * z[n],
                "jac": lambda z: np.hstack([-at(z)[1][mask], np.full((c, 1), t_coef)])}
    cons = [rows(limits, -1.0)]
    if held.any():
        cons.append(rows(held, 0.0))
    if eqs.any():
        m_e = int(eqs.sum())
        cons.append({"type": "eq", "fun": lambda z: at(z)[0][eqs],
                     "jac": lambda z: np.hstack([at(z)[1][eqs], np.zeros((m_e, 1))])})
    z0 = np.concatenate([x0, [float(np.min(-s[limits]))]])
    bounds = [(v.lo, v.hi) for v in model.vars] + [(None, None)]
    with np.errstate(all="ignore"):
        try:
            res = minimize(lambda z: -z[n], z0, method="SLSQP", constraints=cons,
                           jac=lambda z: np.concatenate([np.zeros(n), [-1.0]]),
                           bounds=bounds, options={"maxiter": EXACT_MARGIN_ITERS})
        except (ValueError, np.linalg.LinAlgError):
            return None
    x = np.asarray(res.x[:n], float)
    if not res.success or not np.all(np.isfinite(x)):
        return None
    s = comp.slack(x)[0]
    if np.max(s[held], initial=0.0) > PHASE_ONE_HELD_SLACK or \
            np.max(np.abs(s[eqs]), initial=0.0) > PHASE_ONE_HELD_SLACK:
        return None
    return x


def worst_condition(model: Model, comp: _Compiled, x: np.ndarray) -> Worst | None:
    if not comp.m:
        return None
    vals = np.array(comp.values(x)).ravel()
    r = comp.r(x)[: comp.m]
    i = int(np.argmax(np.abs(r)))
    return Worst(model.residuals[i], float(vals[i]))


# --- the linear path (seed 002 §2.1: "an efficient simplex algorithm" for convex designs) ---

@dataclass
class AffineForm:
    """values(x) = A x + c when every residual is affine in x (A None otherwise); the index of
    a constant residual that fails, if any (checked either way)."""
    A: np.ndarray | None
    c: np.ndarray
    failed_constant: int | None


def affine_form(model: Model) -> AffineForm:
    if model.nonlinear_placement:
        # Not affine, whatever the templates; a failing constant was caught by Model.add.
        return AffineForm(None, np.zeros(0), None)
    x = model.x
    n = x.numel()
    if not model.residuals:
        return AffineForm(np.zeros((0, n)), np.zeros(0), None)
    vals = ca.vertcat(*[r.value for r in model.residuals])
    if n:
        # Per residual: does it depend on x at all, and beyond first order?
        uses = ca.which_depends(vals, x, 1, True)
        nonlinear = ca.which_depends(vals, x, 2, True)
    else:
        uses = nonlinear = [False] * vals.numel()
    constant = [not u for u in uses]
    affine = not any(nonlinear)
    if not any(constant) and not affine:
        return AffineForm(None, np.zeros(0), None)
    if affine:
        f = ca.Function("affine", [x], [vals, ca.densify(ca.jacobian(vals, x))])
        c, A = (np.array(v, dtype=float) for v in f(np.zeros(n)))
    else:
        c, A = np.array(ca.Function("affine", [x], [vals])(np.zeros(n)), dtype=float), None
    c = c.ravel()
    for i, r in enumerate(model.residuals):
        if constant[i] and not r.device and r.violation(float(c[i])) > TOL.check_slack:
            return AffineForm(None, c, i)
    return AffineForm(A.reshape(len(c), n) if affine else None, c, None)


# How far the LP pushes each inequality inside its limit, in units of the residual's scale
# (1 cm for a length): past that, slack buys nothing, so the design is centred where it can be
# (a box over the middle of its support) without one row's slack crowding out the others'.
LP_SLACK_CAP = 0.1
LP_PULL = 1e-3


def solve_linear(model: Model, form: AffineForm, accept=None, inherited: int = 0,
                 tol: Tolerances = TOL) -> SolveResult:
    """Feasibility of an affine node as one linear program (SciPy's HiGHS): the variables and
    a slack per inequality, capped at LP_SLACK_CAP of its scale; maximise the total slack. An
    optimum is a design (every slack >= 0 means every condition met, exactly); HiGHS' verdict
    "infeasible" is a proof that no design of this node exists. On infeasibility an elastic LP
    (the parent's conditions held, the node's own ones allowed to bend at a cost) names the
    condition that cannot be met."""
    A, c = form.A, form.c
    res = model.residuals
    n = A.shape[1]
    # A search device's range (where an object is on the floor) is left out: HiGHS' verdict
    # "infeasible" is then a proof for the whole floor, not for the box the search samples.
    bounds = [(None, None) if v.search else (v.lo, v.hi) for v in model.vars]
    eq = [i for i, r in enumerate(res) if r.op == "=="]
    ineq = [i for i, r in enumerate(res) if r.op != "=="]
    # Every inequality as  sign * (A x + c) <= sign * limit.
    sign = np.array([1.0 if res[i].op == "<=" else -1.0 for i in ineq])
    G = sign[:, None] * A[ineq] if ineq else np.zeros((0, n))
    h = sign * (np.array([res[i].limit for i in ineq]) - c[ineq]) if ineq else np.zeros(0)
    scale = np.array([res[i].scale for i in ineq])
    A_eq = A[eq] if eq else None
    b_eq = (np.array([res[i].limit for i in eq]) - c[eq]) if eq else None
    m = len(ineq)
    # Columns: x, slacks s_i in [0, cap_i] with G x + s <= h, and d_j >= |x_j - mid_j|.
    # Maximise the total scaled slack; among designs as good, take the one nearest the middle
    # of the scene (LP_PULL per metre, far below a slack's worth), not a corner of the box.
    mid = np.array([(v.lo + v.hi) / 2 for v in model.vars])
    obj = np.concatenate([np.zeros(n), -1.0 / scale, np.full(n, LP_PULL)])
    I_n = np.eye(n)
    A_ub = np.vstack([np.hstack([G, np.eye(m), np.zeros((m, n))]),
                      np.hstack([I_n, np.zeros((n, m)), -I_n]),
                      np.hstack([-I_n, np.zeros((n, m)), -I_n])])
    b_ub = np.concatenate([h, mid, -mid])
    A_eq_full = np.hstack([A_eq, np.zeros((len(eq), m + n))]) if eq else None
    lp = linprog(obj, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq_full, b_eq=b_eq,
                 bounds=bounds + [(0.0, LP_SLACK_CAP * s) for s in scale] + [(0.0, None)] * n,
                 method="highs")
    out = SolveResult(False, None, np.inf, 0, None, method="lp")
    if lp.status == 0:
        x = np.asarray(lp.x[:n], dtype=float)
        vals = A @ x + c
        E = math.fsum((r.violation(float(v)) / r.scale) ** 2 for r, v in zip(res, vals))
        out.x, out.E = x, E
        if E <= tol.feasible_E:
            verdict = True if accept is None else accept(x)
            if verdict:
                out.feasible = True
                return out
            out.refusal = getattr(verdict, "reason", None) or "refused by the re-check"
        out.worst = _worst_of(res, vals)
        return out
    if lp.status != 2:          # not a proof either way (iteration limit, numerics)
        raise ArithmeticError(f"HiGHS could not decide the node's LP: {lp.message}")
    out.x, out.worst = _elastic(A, c, res, bounds, eq, ineq, inherited)
    out.certificate = "lp"
    return out


def _elastic(A, c, res, bounds, eq, ineq, inherited):
    """The least total scaled violation of the node's own conditions (index >= inherited)
    with the parent's held: which one cannot be met, and by how much."""
    n = A.shape[1]
    rows = eq + ineq
    soft = [k for k, i in enumerate(rows) if i >= inherited] or list(range(len(rows)))
    # Each row: sign*(A x + c - limit) <= e_row (and >= -e_row for equalities), e >= 0 for
    # soft rows, e = 0 for held ones; minimise sum e / scale.
    ub_rows, ub_rhs = [], []
    ne = len(rows)
    for k, i in enumerate(rows):
        r = res[i]
        lim = r.limit - c[i]
        e = np.zeros(ne)
        e[k] = -1.0
        signs = (1.0, -1.0) if r.op == "==" else ((1.0,) if r.op == "<=" else (-1.0,))
        for sg in signs:
            ub_rows.append(np.concatenate([sg * A[i], e]))
            ub_rhs.append(sg * lim)
    e_bounds = [(0.0, None) if k in soft else (0.0, 0.0) for k in range(ne)]
    obj = np.concatenate([np.zeros(n), [1.0 / res[i].scale for i in rows]])
    lp = linprog(obj, A_ub=np.array(ub_rows), b_ub=np.array(ub_rhs), bounds=bounds + e_bounds,
                 method="highs")
    if lp.status != 0:
        return None, None
    x = np.asarray(lp.x[:n], dtype=float)
    return x, _worst_of(res, A @ x + c)


def _worst_of(res, vals) -> Worst | None:
    v = [r.violation(float(x)) / r.scale for r, x in zip(res, vals)]
    if not v:
        return None
    i = int(np.argmax(v))
    return Worst(res[i], float(vals[i]))
