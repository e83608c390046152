"""How low a robot can bring its hand: the lowest hand height of its push stance, balanced,
with no push (the end of a stroke, where the load goes on by itself).

The solver keeps a lever's hand point at the end of its stroke above this height
(``constraints.robot.StrokeEndInReach``), so that the search finds designs whose stroke the
robot can follow to the end rather than ones it loses in the last centimetres (the most
common refusal of the re-check once the stroke's statics were design constraints).
"""
from __future__ import annotations

import casadi as ca
import numpy as np
from scipy.optimize import minimize
from scipy.stats import qmc

from .kinematics import centre_of_mass, hand_point, spheres
from .model import Chain

# Starts of the local minimisations: a grid over the free joints' ranges (per joint), lean 0.
GRID = 4
MAX_STARTS = 32

_CACHE: dict[int, tuple[Chain, float]] = {}


def lowest_hand_m(chain: Chain) -> float:
    """The lowest hand height (m) over the chain's free joints and lean within their limits,
    balanced (its centre of mass over the wheel axis) when the base balances, every link that
    does not touch the ground above it; braked joints at their posture. A local search from
    a grid of starts (SLSQP): deterministic, and a search device, not a bound."""
    key = id(chain)
    if key in _CACHE:
        return _CACHE[key][1]
    free = [i for i, j in enumerate(chain.joints) if not j.braked]
    balancing = chain.base.kind == "balancing"
    ml = chain.base.max_lean_rad if balancing else 0.0
    # Height, balance and link clearances as one CasADi Function with exact derivatives.
    z = ca.SX.sym("z", 1 + len(free))
    q = [ca.SX(j.lower) for j in chain.joints]
    for k, i in enumerate(free):
        q[i] = z[1 + k]
    base = (ca.SX(0.0), ca.SX(0.0), ca.SX(0.0))
    height = hand_point(chain, base, z[0], q)[2]
    balance = centre_of_mass(chain, base, z[0], q)[0]
    clear = ca.vertcat(*[c[2] - r for link, c, r in spheres(chain, base, z[0], q)
                         if not link.touches_ground])
    f = ca.Function("lowest", [z], [height, ca.gradient(height, z), balance,
                                    ca.gradient(balance, z), clear, ca.jacobian(clear, z)])
    ev = lambda x, k: np.array(f(x)[k]).squeeze()            # noqa: E731
    bounds = [(-ml, ml)] + [(chain.joints[i].lower, chain.joints[i].upper) for i in free]
    cons = [{"type": "ineq", "fun": lambda x: np.atleast_1d(ev(x, 4)),
             "jac": lambda x: np.atleast_2d(ev(x, 5))}]
    if balancing:
        cons.append({"type": "eq", "fun": lambda x: float(ev(x, 2)),
                     "jac": lambda x: np.atleast_1d(ev(x, 3))})
    lo = np.array([b[0] for b in bounds[1:]])
    hi = np.array([b[1] for b in bounds[1:]])
    if len(free) <= 3:
        grids = [np.linspace(a, b, GRID) for a, b in zip(lo, hi)]
        starts = np.stack(np.meshgrid(*grids, indexing="ij"), -1).reshape(-1, len(free)) \
            if free else np.zeros((1, 0))
    else:                       # a grid would be GRID^n: a fixed space-filling set instead
        starts = lo + qmc.Sobol(len(free), scramble=True, seed=0).random(MAX_STARTS) * (hi - lo)
    best = np.inf
    for z0 in starts:
        res = minimize(lambda x: float(ev(x, 0)), np.concatenate([[0.0], z0]),
                       jac=lambda x: np.atleast_1d(ev(x, 1)), method="SLSQP", bounds=bounds,
                       constraints=cons)
        x = res.x
        if res.success and np.all(np.atleast_1d(ev(x, 4)) >= -1e-6) and \
                (not balancing or abs(float(ev(x, 2))) < 1e-6):
            best = min(best, float(res.fun))
    if not np.isfinite(best):
        best = 0.0          # no stance found: no bound (the robot's own pose decides)
    _CACHE[key] = (chain, best)
    return best
