"""Feasibility of one node: the residual vector r(x) of its constraints, driven to zero by
Levenberg–Marquardt (``lm.py``; scipy's MINPACK only for the naive baseline) with CasADi's
exact Jacobian, from a warm start and seeded random restarts (seed 002, eq. 1 and
Algorithm 1 lines 7–9).

ENGINEERING.md measured LM as reliable (100 % on its toy problem) at ~1.7 ms a solve with
MINPACK when r and J come from one CasADi Function evaluated once per x, which is what
``_Compiled`` does; ``lm.py`` says why smplan's own LM replaced MINPACK.
"""
from __future__ import annotations

import math
import time
import zlib
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
from scipy.optimize import least_squares, linprog

from .lm import levenberg_marquardt
from .model import Model, Residual
from .tolerances import TOL, Tolerances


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
    restarts: int                  # restarts run
    seed: int | None               # the seed of the start that produced x
    seeds: list[int] = field(default_factory=list)
    worst: Worst | None = None
    timed_out: bool = False
    refusal: str | None = None      # why the re-check refused the last design that met r(x)=0
    method: str = "lm"              # lm | lp (solve_linear) | constant (a constant failed)


# LM evaluations allowed per variable: converging restarts of the lever examples needed under
# 10 per variable; the rest are stalled runs better spent on a new start.
MAX_EVALS_PER_VAR = 30
# LM results are snapped to a grid of this fraction of each variable's range. scipy's MINPACK
# (C, self-contained) returns results that differ in the last bits with the process's heap
# layout: 300 identical calls under allocation churn gave 2 distinct answers 5.6e-16 apart;
# an ill-conditioned node's answer varied by 2e-9 of its range. Left alone, that noise
# decided between restarts of equal E and, about once in eight solves, led the search to
# another design. On a 1e-7 grid (0.5 µm on a 5 m range) such answers coincide unless they
# straddle a grid line, and every later step (E, the re-check, FCL) is deterministic in x.
SNAP_FRACTION = 1e-7
# A design that meets its constraints but fails the independent re-check earns its node
# REFUSED_EXTRA more restarts, up to REFUSED_RESTARTS_FACTOR times its own restarts on top of
# them: the whole stroke and the robot following it are checked only there (see README).
REFUSED_EXTRA = 3
REFUSED_RESTARTS_FACTOR = 3
# Weight of the parent's constraints in a failed node's diagnosis solve.
DIAGNOSIS_WEIGHT = 100.0


class _Compiled:
    """r(x) and J(x) from one CasADi Function call, cached per x (scipy asks for them apart).
    Evaluated through ``Function.buffer()`` into preallocated numpy arrays, which avoids the
    per-call DM conversions (half the time of a plain call in ENGINEERING.md's measurement)."""

    def __init__(self, model: Model, weights: np.ndarray | None = None):
        x = model.x
        r = ca.vertcat(*[res.expr() for res in model.residuals])
        if weights is not None:
            r = r * ca.DM(weights)
        self.n, self.m = x.numel(), r.numel()
        span = np.array([v.hi - v.lo for v in model.vars], dtype=float)
        # A power-of-two grid ~SNAP_FRACTION of each variable's range (see ``_lm``).
        self.grid = np.exp2(np.floor(np.log2(np.maximum(span, 1e-6) * SNAP_FRACTION)))
        self.f = ca.Function("rj", [x], [r, ca.densify(ca.jacobian(r, x))])
        self.values = ca.Function("values", [x], [ca.vertcat(*[res.value for res in
                                                               model.residuals])])
        self._xbuf = np.zeros(self.n)
        self._rbuf = np.zeros(self.m)
        self._Jbuf = np.zeros(self.m * self.n)          # column-major, as CasADi stores it
        self._buf, self._run = self.f.buffer()
        self._buf.set_arg(0, memoryview(self._xbuf))
        self._buf.set_res(0, memoryview(self._rbuf))
        self._buf.set_res(1, memoryview(self._Jbuf))
        self._x = None
        self.calls = 0
        pad = max(0, self.n - self.m)                   # MINPACK's LM (the baseline) needs m >= n
        self._r_out = np.zeros(self.m + pad)
        self._J_out = np.zeros((self.m + pad, self.n))

    def _eval(self, x):
        if self._x is None or not np.array_equal(x, self._x):
            self._xbuf[:] = x
            self._run()
            self._x = x.copy()
            self._r_out[: self.m] = self._rbuf
            self._J_out[: self.m] = self._Jbuf.reshape(self.n, self.m).T
            self.calls += 1

    def r(self, x):
        self._eval(x)
        return self._r_out.copy()

    def J(self, x):
        self._eval(x)
        return self._J_out.copy()


def restart_seed(problem_seed: int, node_key: str, k: int) -> int:
    """A restart's seed depends only on the problem seed, the node and the restart index, so a
    node gets the same starts whatever order the search reaches it in."""
    ss = np.random.SeedSequence(entropy=problem_seed,
                                spawn_key=(zlib.crc32(node_key.encode()), k + 1))
    return int(ss.generate_state(1)[0])


def sample(model: Model, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.array([rng.uniform(v.lo, v.hi) for v in model.vars])


# Relative sizes of the perturbations of the warm start, tried in turn.
LOCAL_SCALES = (0.02, 0.05, 0.1, 0.2, 0.4)


def start_point(model: Model, seed: int, x_warm: np.ndarray | None, k: int) -> np.ndarray:
    """Restart k: with a warm start, every other restart perturbs it by a growing fraction of
    each variable's range (the parent's design is often nearly right: a local search around it
    finds a child far more often than a start anywhere); the others sample the whole box, which
    keeps the search from depending on the parent's particular solution."""
    if x_warm is None or k % 2 == 0:
        return sample(model, seed)
    rng = np.random.default_rng(seed)
    span = np.array([v.hi - v.lo for v in model.vars])
    scale = LOCAL_SCALES[min(k // 2, len(LOCAL_SCALES) - 1)]
    return x_warm + rng.normal(0.0, 1.0, len(span)) * scale * span


def solve_node(model: Model, node_key: str, problem_seed: int, restarts: int,
               warm: np.ndarray | None = None, deadline: float | None = None,
               tol: Tolerances = TOL, accept=None, inherited: int = 0,
               finite_differences: bool = False, linear: bool = True) -> SolveResult:
    """Try the warm start (parent's solution extended with samples) and then ``restarts``
    seeded random starts; stop at the first whose E <= tol.feasible_E and which ``accept``
    (the final design's independent re-check, at goal nodes) does not refuse.

    First, the cheap part: a residual that is a constant (a height fixed by the discrete
    choices) and fails makes the node infeasible with no solve. With ``linear``, a node whose
    residuals are all affine in x is solved as a linear program instead (``solve_linear``)."""
    if model.dead is not None:
        r = model.residuals[model.dead]
        return SolveResult(False, None, np.inf, 0, None, worst=Worst(r, float(ca.DM(r.value))),
                           method="constant")
    form = affine_form(model)
    if form.failed_constant is not None:
        i = form.failed_constant
        return SolveResult(False, None, np.inf, 0, None, worst=Worst(
            model.residuals[i], float(form.c[i])), method="constant")
    if linear and form.A is not None:
        return solve_linear(model, form, accept, inherited, tol)
    comp = _Compiled(model)
    starts: list[tuple[int | None, np.ndarray | None]] = []
    x_warm = None
    if warm is not None:
        # The warm start's new variables are sampled too: its seed says from what.
        warm_seed = restart_seed(problem_seed, node_key, -1)
        x_warm = sample(model, warm_seed)
        x_warm[: len(warm)] = warm
        starts.append((warm_seed, x_warm))
    seeds = [restart_seed(problem_seed, node_key, k) for k in range(restarts)]
    starts += [(s, None) for s in seeds]
    best = SolveResult(False, None, np.inf, 0, None)
    used: list[int] = []
    k = 0
    while k < len(starts):
        seed, x0 = starts[k]
        if deadline is not None and time.monotonic() > deadline:
            best.timed_out = True
            break
        if x0 is None:
            x0 = start_point(model, seed, x_warm, k)
            used.append(seed)
        x, E = _lm(comp, x0, finite_differences)
        best.restarts += 1
        if E < best.E:
            best.x, best.E, best.seed = x, E, seed
        if E <= tol.feasible_E:
            verdict = True if accept is None else accept(x)
            if verdict:
                best.feasible, best.x, best.E, best.seed = True, x, E, seed
                break
            # The constraints hold but the re-check (the stroke, FCL) refused: that check
            # gets restarts of its own.
            best.refusal = getattr(verdict, "reason", None) or best.refusal
            if len(starts) < (1 + REFUSED_RESTARTS_FACTOR) * (restarts + 1):
                extra = len(starts) - (1 if warm is not None else 0)
                starts += [(restart_seed(problem_seed, node_key, extra + i), None)
                           for i in range(REFUSED_EXTRA)]
        k += 1
    best.seeds = used
    if best.feasible or best.x is None:
        return best
    best.worst = worst_condition(model, comp, best.x)
    if warm is not None and inherited:
        # Say what the new action cannot meet while what its parent met still holds: the
        # least-squares compromise of the restarts above bends the parent's geometry instead.
        # A joint's range is held too: a robot can fall short of torque, never of a range.
        w = np.ones(comp.m)
        w[:inherited] = DIAGNOSIS_WEIGHT
        w[[i for i, r in enumerate(model.residuals) if r.hard]] = DIAGNOSIS_WEIGHT
        caps = [i for i, r in enumerate(model.residuals) if r.capacity]
        x0 = starts[0][1]
        if caps:
            # Is it what the robot can give, or where it can be? Without its capacity limits
            # (torques): if the rest can be met, hold all of it and bend only the torques.
            w0 = w.copy()
            w0[caps] = 0.0
            x1, E1 = _lm(_Compiled(model, w0), x0)
            if E1 <= tol.feasible_E:
                w = np.full(comp.m, DIAGNOSIS_WEIGHT)
                w[caps] = 1.0
                x0 = x1
        x, E = _lm(_Compiled(model, w), x0)
        worst = worst_condition(model, comp, x) if np.isfinite(E) else None
        if worst is not None and np.isfinite(worst.value):
            best.worst = worst
    return best


def _lm(comp: _Compiled, x0: np.ndarray, finite_differences: bool = False
        ) -> tuple[np.ndarray, float]:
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
        x = levenberg_marquardt(lambda z: (comp.r(z), comp.J(z)), x0,
                                max_evals=MAX_EVALS_PER_VAR * (comp.n + 1))
    x = np.round(x / comp.grid) * comp.grid
    r = comp.r(x)
    E = math.fsum(r * r) if np.all(np.isfinite(r)) else np.inf   # exact, order-independent
    return x, (E if np.isfinite(E) else np.inf)     # a NaN anywhere is no solution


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
        if constant[i] and r.violation(float(c[i])) > TOL.check_slack:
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
    bounds = [(v.lo, v.hi) for v in model.vars]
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
