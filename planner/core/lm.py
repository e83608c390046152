"""A plain Levenberg–Marquardt, a pure function of its inputs.

Why not scipy's (MINPACK, C): its answers vary with the process's heap layout — 300
identical calls under allocation churn gave 2 distinct answers — and on the non-convex
problems here that noise is not a last-bit matter: in a long test process it made one
re-check find a robot pose 2.5 mm off where another run found one on the point, and the
search took another path (the same problem and seed must give the same plan). This one is
numpy only, with a fixed evaluation budget, and returns the same answer on every run.

Marquardt's scaling (the damping acts on diag(JᵀJ)), Nielsen-style damping updates, and
MINPACK's stopping rules in spirit: a step small relative to x, a relative cost decrease
below ``ftol``, or a gradient below ``gtol``.
"""
from __future__ import annotations

import time

import numpy as np


# A run whose cost, still above its target, fell by less than this fraction over the last
# STALL_WINDOW evaluations has stalled in a local minimum: a new start is a better use of the
# evaluations left (measured: failing runs spent most of the lever search's time). Not 1 %:
# a run creeping along a thin feasible region (a lever design whose bite has 0.7 mm between
# two conditions) falls by 1-10 % per window and got stopped short of it — one design node
# of krang_lever_100kg failed 27 of 200 node seeds so, and none at 0.1 %, for ~12 % more
# time on the node.
STALL_WINDOW = 10
STALL_DECREASE = 1e-3


def levenberg_marquardt(rj, x0: np.ndarray, max_evals: int = 200, xtol: float = 1e-12,
                        ftol: float = 1e-12, gtol: float = 1e-12,
                        target: float | None = None, deadline: float | None = None,
                        converged: float = 0.0, residuals=None) -> np.ndarray:
    """Minimize |r(x)|² from x0; ``rj(x) -> (r, J)`` with J of shape (len(r), len(x)). With
    ``target``, a run that stalls above it stops early (see STALL_WINDOW); past ``deadline``
    (``time.monotonic()``), at the next iteration (a run on a robot's whole model is up to
    ~0.8 s, which ``--timeout`` overran). A cost at or below ``converged`` ends the run, the
    start's too: past it there is nothing left to meet, and where the residuals are nearly
    flat (a design with room to move) the steps that take the cost from 1e-13 to 1e-20 can
    carry x far along the flat directions. ``residuals(x) -> r`` (optional): r alone,
    cheaper than ``rj``; then a trial point is evaluated with it, and J only where the step is
    taken (measured: 45 % of the evaluations of a 50 kg lever solve were rejected steps). It
    must give the same numbers as ``rj``'s r: the run is the same either way."""
    x = np.array(x0, float)
    r, J = rj(x) if residuals is None else (residuals(x), None)
    cost = float(r @ r)
    if not np.isfinite(cost):
        return x
    lam, nu = 1e-3, 2.0
    evals = 1
    history = [cost]
    while evals < max_evals and cost > converged:
        if deadline is not None and time.monotonic() > deadline:
            break
        if target is not None and len(history) > STALL_WINDOW and cost > target and \
                history[-STALL_WINDOW - 1] - cost < STALL_DECREASE * history[-STALL_WINDOW - 1]:
            break
        if J is None:                           # a step taken on r alone
            J = rj(x)[1]
        g = J.T @ r
        if np.max(np.abs(g), initial=0.0) <= gtol:
            break
        A = J.T @ J
        d = np.diag(A).copy()
        d[d <= 0] = 1e-12
        try:
            step = np.linalg.solve(A + lam * np.diag(d), -g)
        except np.linalg.LinAlgError:
            lam *= nu
            nu *= 2
            continue
        x_new = x + step
        if residuals is None:
            r_new, J_new = rj(x_new)
        else:
            r_new, J_new = residuals(x_new), None
        evals += 1
        c_new = float(r_new @ r_new)
        history.append(min(cost, c_new) if np.isfinite(c_new) else cost)
        if np.isfinite(c_new) and c_new < cost:
            done = (np.linalg.norm(step) <= xtol * (np.linalg.norm(x) + xtol)
                    or cost - c_new <= ftol * cost)
            x, r, J, cost = x_new, r_new, J_new, c_new
            lam, nu = max(lam / 3, 1e-15), 2.0
            if done or cost == 0.0:
                break
        else:
            lam *= nu
            nu *= 2
            if lam > 1e16:
                break
    return x
