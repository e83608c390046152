"""How low and how high a robot can bring its hand: the extreme hand heights of its push
stance, balanced, with no push.

The solver keeps a lever's hand point at the end of its stroke above the lowest
(``constraints.robot.HandInReach``), so that the search finds designs whose stroke the robot
can follow to the end rather than ones it loses in the last centimetres (the most common
refusal of the re-check once the stroke's statics were design constraints), and at lift-off
below the highest (designs whose hand the robot could never lift its hand to).
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from ..core import budget
from ..core.buffers import bound
from .kinematics import centre_of_mass, hand_point, spheres
from .model import Chain

# Starts of the local minimisations: a grid over the free joints' ranges (per joint), lean 0.
GRID = 3
MAX_STARTS = 16

# Per chain (kept alive with its entry, so that its id is not reused): its tables and its
# stance's expressions.
_CACHE: dict = {}


# Push forces (N) at which ``highest_hand`` is tabulated.
FORCES = (0.0, 50.0, 100.0, 200.0, 300.0, 500.0, 1000.0)


def highest_hand(chain: Chain) -> tuple[np.ndarray, np.ndarray]:
    """The highest hand height (m) while pushing down with each force of FORCES: the push's
    reaction lifts the hand, which a balancing base meets by leaning its mass forward, and
    leaning lowers the hand. (FORCES, heights), for interpolation."""
    key = (id(chain), "high")
    if key not in _CACHE:
        heights, start = [], None
        for f in FORCES:
            # Each force from the optimum at the force before (the stance moves little).
            h, start = _extreme(chain, -1.0, f, start)
            heights.append(-h)
        _CACHE[key] = (chain, (np.array(FORCES), np.array(heights)))
    return _CACHE[key][1]


def hand_height_range(chain: Chain) -> tuple[float, float]:
    """The lowest and highest hand heights (m) over the chain's free joints and lean within their limits,
    balanced (its centre of mass over the wheel axis) when the base balances, every link that
    does not touch the ground above it; braked joints at their posture. A local search from
    a grid of starts (SLSQP): deterministic, and a search device, not a bound."""
    key = id(chain)
    if key in _CACHE:
        return _CACHE[key][1]
    _CACHE[key] = (chain, (_extreme(chain, 1.0)[0], -_extreme(chain, -1.0)[0]))
    return _CACHE[key][1]


def _stance(chain: Chain):
    """The push stance's symbols and expressions, built once per chain (the kinematics'
    expressions were two thirds of a process's reach tables, nine of the same stance): the
    lean and free joints ``z``, the hand point, the centre of mass and the link clearances."""
    key = (id(chain), "stance")
    if key not in _CACHE:
        free = [i for i, j in enumerate(chain.joints) if not j.braked]
        z = ca.SX.sym("z", 1 + len(free))
        q = [ca.SX(j.lower) for j in chain.joints]
        for k, i in enumerate(free):
            q[i] = z[1 + k]
        base = (ca.SX(0.0), ca.SX(0.0), ca.SX(0.0))
        clear = ca.vertcat(*[c[2] - r for link, c, r in spheres(chain, base, z[0], q)
                             if not link.touches_ground])
        _CACHE[key] = (chain, (z, hand_point(chain, base, z[0], q),
                               centre_of_mass(chain, base, z[0], q), clear))
    return _CACHE[key][1]


def _extreme(chain: Chain, sign: float, force: float = 0.0, start=None):
    """min of sign * hand height (see ``hand_height_range``), pushing down with ``force``,
    and where (None if nowhere); from ``start`` alone when given."""
    # Imported here, as scipy.stats below: SciPy's optimize and stats are most of a second of
    # import that `smplan validate` and `list`, which reach this module through the
    # constraint templates, never use.
    from scipy.optimize import minimize
    free = [i for i, j in enumerate(chain.joints) if not j.braked]
    balancing = chain.base.kind == "balancing"
    ml = chain.base.max_lean_rad if balancing else 0.0
    z, hand, com, clear = _stance(chain)
    height = sign * hand[2]
    # Balance about the wheel axis (the base facing +x): the body's weight at its centre of
    # mass against the push's reaction, straight up, at the hand.
    balance = chain.mass_kg * 9.81 * com[0] - force * hand[0]
    # Dense outputs: a buffer holds each output's nonzeros only.
    f = ca.Function("lowest", [z], [ca.densify(e) for e in (
        height, ca.gradient(height, z), balance, ca.gradient(balance, z), clear,
        ca.jacobian(clear, z))])
    # SLSQP asks for the objective, the constraints and their derivatives apart, at the same
    # x: one evaluation serves all six, in place (the DM conversions of plain calls were
    # most of the time).
    arg = np.zeros(z.numel())
    shapes = [f.size_out(i) for i in range(f.n_out())]
    outs = [np.zeros(r * c) for r, c in shapes]
    buf, run = bound(f, (arg,), outs)
    last: list = [None, buf]        # the buffer lives as long as ev is called

    def ev(x, k):
        key = np.asarray(x, float).tobytes()
        if last[0] != key:
            arg[:] = x
            run()
            last[0] = key
        o = outs[k]
        # A copy: SLSQP may keep what it was given while the buffer moves on.
        return (o.reshape(shapes[k][::-1]).T if o.size > 1 else o).squeeze().copy()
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
        from scipy.stats import qmc
        starts = lo + qmc.Sobol(len(free), scramble=True, seed=0).random(MAX_STARTS) * (hi - lo)
    best, where = np.inf, None
    for z0 in ([start] if start is not None else
               [np.concatenate([[0.0], z]) for z in starts]):
        budget.check()      # a table is cached only once whole
        res = minimize(lambda x: float(ev(x, 0)), z0,
                       jac=lambda x: np.atleast_1d(ev(x, 1)), method="SLSQP", bounds=bounds,
                       constraints=cons)
        x = res.x
        if res.success and np.all(np.atleast_1d(ev(x, 4)) >= -1e-6) and \
                (not balancing or abs(float(ev(x, 2))) < 1e-4):
            if res.fun < best:
                best, where = float(res.fun), x
    if where is None and start is not None:
        return _extreme(chain, sign, force)
    if not np.isfinite(best):       # no stance found: no bound (the robot's pose decides)
        best = 0.0 if sign > 0 else -np.inf
    return best, where
