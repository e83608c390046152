"""A certificate that a lever node has no design: its lift-off conditions refuted over every
placement of the lever, by interval branch and bound.

A lever placed across its fulcrum's edge (``Model.place_across``) has three continuous
degrees of freedom that its statics depend on: how far the edge lies from the lift point
(``contact``), how far the lift point lies from the lever's tip (``bite``) and where the
hand pushes (``hand_offset``). In the vertical plane through the lift point every force of
the lift-off statics lies, and every moment is about an axis across it; there the
conditions of ``lever_moment`` are a few closed-form expressions in those three numbers
(below). Their interval enclosures over a box of the three refute the box when some
condition fails everywhere in it; splitting what is not refuted, a node none of whose boxes
survive has no design: the search's certificate "bound" (DESIGN §1, exit 10). Where the
tip's friction may be full or limited by what the load's ground holds at its pivot, and may
slide either way, each is a case with the condition that makes it so, and a box is refuted
when every case is; where the node also holds the stroke's end (``lever_stroke``, a load
with a slot), its conditions on contact and bite join the lift-off's (``refutation``).

What it proves and what it takes for granted: the conditions are those of the node's own
model (the same numbers: ``_check`` compares the planar expressions with the model's
residuals at sample points before any certificate is given, and gives none if they differ);
inequalities are refuted when violated by more than the re-check's slack; the placement is
the domain's (the lever square to the lift face, across the edge, centred on the lift point:
sideways offsets change none of the in-plane statics). It applies where the load's pivot
edge runs across that plane and the push is vertical; elsewhere it gives no certificate and
the node's failure stays unproven.
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, fields, replace

import casadi as ca
import numpy as np

from ..core.interval import Interval, atan2
from ..core.tolerances import TOL
from ..physics.mechanics import contact_friction, ground_friction, load_pivot
from ..physics.shared_geometry import tip_over_angle

# Boxes examined before giving up (no certificate): a node that survives that many is near
# feasible, where a proof would cost more than it is worth. The shipped proofs took up to
# 13 271 (the then 400 kg example's stroke ends); 5 000 lost that proof. The proofs are
# asked for only once a search has ended without a design, so a solvable problem pays none.
MAX_BOXES = 20000
# Sample placements at which the planar expressions are compared with the model's residuals.
CHECK_POINTS = 64
# Boxes a round of the branch and bound may split into (``_split``).
ROUND_BOXES = 64


@dataclass(frozen=True)
class Section:
    """A lever node's statics in the vertical plane through the lift point A: coordinates
    (h, z), h along the lift face's outward normal (towards the lever), origin at A's foot."""
    z_A: float
    dz: float                  # fulcrum edge height above A
    t: float                   # lever thickness across its bottom face
    L: float                   # lever length
    P: tuple[float, float]     # the load's pivot
    c_M: tuple[float, float]   # the load's centre of mass
    m_M: float
    m_L: float
    m_f: float
    g: float
    mu_tip: float
    mu_f: float
    mu_g: float
    fmax: float
    G_f: tuple[float, float]   # fulcrum's centre of mass relative to the edge C
    base: tuple[float, float]  # the fulcrum base's extent along h relative to C
    hand_min: float            # least hand offset from the effort end
    ranges: tuple[tuple[float, float], ...]   # contact, bite, hand offset
    depth: float = 0.0         # the slot's depth (0: none)
    face_h: float = 0.0        # the lift face's plane, along h
    theta: float = 0.0         # the load's tilt at tip-over
    # The fulcrum's outline in the plane (its convex polygon's corners but C), relative to C,
    # and C's two neighbours on it: where the turning lever comes down on a face its pivot
    # moves (``stroke._next_pivot``), first at one of those.
    corners_f: tuple[tuple[float, float], ...] = ()
    beside_f: tuple[tuple[float, float], ...] = ()
    # For each of ``beside_f``, the outline's other corners relative to it (as many for each:
    # one padded with a repeat of its own, which asks nothing new).
    rests_f: tuple[tuple[tuple[float, float], ...], ...] = ()
    mu_p: float | None = None  # the load on the ground at its pivot (None: the pivot holds)
    clearance: float = 0.0     # the lever's corners' least height at tip-over (``stroke_end``)
    # Many nodes' sections at once (``_stack``): each number an array, one entry per box of
    # a round of ``refute``, the boxes of all the nodes side by side (``_rows``).
    stacked: bool = False


def lift_off(s: Section, x_c, b, s_h, slip: float | None = None,
             pivot: str | None = None) -> dict[str, tuple]:
    """The lift-off conditions as (g, slack) with ``g <= slack`` required (intervals over
    boxes; numbers give points), in the units of the model's residuals, written as
    ``mechanics.lever_statics`` computes them, reduced to the plane (2-D cross product
    ``_cr``). The friction at the tip opposes the lever's slide along
    the load: its sign jumps where the slide changes direction, so a box that straddles
    that is taken one ``slip`` at a time (+1, -1, 0), each with the condition that the slide
    has that sign; None takes the sign of the slide (its interval hull on a box). Likewise
    the load's pivot, which holds the tip's full friction or slides under it (``pivot``,
    ``_tip_friction``)."""
    x_c, b, s_h = (Interval.of(v) for v in (x_c, b, s_h))
    m_h, m_z = _underside_normal(s, x_c)
    # The lever's axis (tip to effort end) and its top normal; A, C, G_L, H on it.
    d_h, d_z = m_z, -m_h
    A = (0.0, s.z_A)
    C = (x_c, s.z_A + s.dz)
    G = (A[0] + (s.L / 2 - b) * d_h - (s.t / 2) * m_h,
         A[1] + (s.L / 2 - b) * d_z - (s.t / 2) * m_z)
    H = (A[0] + (s.L - b - s_h) * d_h, A[1] + (s.L - b - s_h) * d_z)

    def sub(u, v):
        return (u[0] - v[0], u[1] - v[1])
    AC = sub(A, C)
    AP = (A[0] - s.P[0], A[1] - s.P[1])
    v_L = (AC[1], -AC[0])                    # the lever turning about the edge, tip up
    w_M = (-AP[1], AP[0])                    # the load turning about its pivot, A up
    k = (v_L[0] * m_h + v_L[1] * m_z) / (w_M[0] * m_h + w_M[1] * m_z)
    along = (v_L[0] - k * w_M[0]) * d_h + (v_L[1] - k * w_M[1]) * d_z
    consistent = {}
    if slip is None:
        slip = along.sign()                  # the lever slides along its axis, one way
    else:
        # The slide has this sign (0: none): refuted where it surely has another. A number,
        # or one per box (the cases side by side, ``_refute``).
        sig = np.asarray(slip, float)
        g = _select(sig == 0, along.abs(), _select(sig > 0, -along, along))
        consistent = {"the tip's slide in that direction": (g, 0.0)}
        slip = Interval.of(sig)
    tau_w = -(s.c_M[0] - s.P[0]) * s.m_M * s.g
    beta, held = _tip_friction(s, AP, (m_h, m_z), (slip * d_h, slip * d_z), tau_w, pivot)
    consistent.update(held)
    p_h, p_z = m_h + beta * slip * d_h, m_z + beta * slip * d_z
    tau_push = _cr(AP, (p_h, p_z))
    # Where the moment arms must be at least 0.01 (their conditions below), every design has
    # them so: divide by the arms cut to that (constraint propagation; the part of a box
    # that the cut removes is refuted by the arm's own condition). Without it, a box where an
    # arm's range reaches 0 gives forces of any size and is never refuted.
    arm = 0.01 - TOL.check_slack
    N = -tau_w / tau_push.clip(lo=arm)
    F_A = (N * p_h, N * p_z)
    W_L = (0.0, -s.m_L * s.g)
    u = (0.0, -1.0)
    tau_hand = -_cr(sub(H, C), u)
    tau_rest = -_cr(AC, (-F_A[0], -F_A[1])) - _cr(sub(G, C), W_L)
    F = -tau_rest / tau_hand.clip(lo=arm)
    R = (F_A[0] - W_L[0] - F * u[0], F_A[1] - W_L[1] - F * u[1])
    R_n = R[0] * m_h + R[1] * m_z
    R_t = (R[0] * d_h + R[1] * d_z).abs()
    # The fulcrum: the lever's push -R at C, its weight at G_f; the ground's reaction where
    # its moment balances (the centre of pressure, along h), and its friction.
    Fg = (-R[0], -R[1] - s.m_f * s.g)
    force = TOL.check_slack * s.fmax
    # The ground's friction condition (below) needs the fulcrum pressed down by at least
    # |F_h| / mu_g: cut the vertical load to that before dividing by it.
    press = Fg[1].clip(hi=-(Fg[0].abs().lo - force) / s.mu_g)
    # The centre of pressure from the edge, by the moments about C of the lever's push, the
    # fulcrum's weight and the ground's reaction (x_c, on which all of them depend, drops
    # out: taken about the origin as a quotient, its enclosure was 100-800 times the
    # condition's range on small boxes). Exact where the cut leaves the load as it is.
    cop_C = ((s.z_A + s.dz) * R[0] - s.G_f[0] * s.m_f * s.g) / press
    return {**consistent,
        "tip force's arm about the pivot": (0.01 - tau_push, TOL.check_slack),
        "push's arm about the fulcrum": (0.01 - tau_hand, TOL.check_slack),
        "hand force": (F - s.fmax, force),
        "hand force not negative": (-F, force),
        "fulcrum normal force": (-R_n, force),
        "fulcrum friction (lever slides)": (R_t - s.mu_f * R_n, force),
        "fulcrum centre of pressure inside its base (near)": (s.base[0] - cop_C,
                                                               TOL.check_slack),
        "fulcrum centre of pressure inside its base (far)": (cop_C - s.base[1],
                                                              TOL.check_slack),
        "fulcrum ground friction (fulcrum slides)": (Fg[0].abs() + s.mu_g * Fg[1], force),
    }


def _cr(u, v):
    """The plane's cross product u_h v_z - u_z v_h (numbers or intervals)."""
    return u[0] * v[1] - u[1] * v[0]


def _tip_friction(s: Section, AP, n, sl, tau_w: float, pivot: str | None = None):
    """``mechanics.tip_friction`` in the plane, over a box, and the condition of the case:
    the tip's friction per newton of its normal force, the full mu_tip where the load's
    ground holds the pivot against it, less where it cannot. The sideways direction is the
    full-friction drag's along h (its sign). ``pivot``: "holds" (the full friction, with the
    condition that the ground holds it) or "slides" (the pivot at its limit, with the
    condition that it could not hold the full friction), one case at a time as the slide's
    sign is; None: both in one enclosure (where the pivot-limited friction's denominator K
    is not surely positive or surely not, any friction between the full held back, -mu, and
    the full)."""
    mu = s.mu_tip
    if s.mu_p is None:
        return Interval.of(mu), {}
    side = (n[0] + sl[0] * mu).sign()
    a, W, mg = -tau_w, s.m_M * s.g, s.mu_p
    K = a * (sl[0] * side + sl[1] * mg) - _cr(AP, sl) * (mg * W)
    Q = _cr(AP, n) * (mg * W) - a * (n[0] * side + n[1] * mg)
    K, Q = Interval.of(K), Interval.of(Q)
    # The ground cannot hold the full friction where both K > 0 and mu K > Q.
    over = K.min(K * mu - Q)
    with np.errstate(all="ignore"):
        r = (Q / K.clip(lo=np.finfo(float).tiny)).clip(-mu, mu)
    if pivot is not None:
        # "holds" or "slides", or one of them per box: each case's condition stands aside
        # (-inf, never refuting) in the other's boxes.
        holds = np.asarray(pivot) == "holds"
        aside = Interval(np.full(np.shape(holds), -np.inf))
        return _select(holds, Interval.of(mu), r), {
            "the pivot holding the full friction": (_select(holds, over, aside), 0.0),
            "the pivot sliding under the full friction": (_select(holds, aside, -over), 0.0)}
    pos, nonpos = K.lo > 0, K.hi <= 0
    return Interval(np.where(pos, r.lo, np.where(nonpos, mu, -mu)),
                    np.where(pos, r.hi, mu)), {}


def _select(where, a: Interval, b: Interval) -> Interval:
    """a in the boxes where ``where`` holds, b in the others."""
    a, b = Interval.of(a), Interval.of(b)
    return Interval(np.where(where, a.lo, b.lo), np.where(where, a.hi, b.hi))


def _touches(s: Section, x_c: Interval) -> tuple:
    """Where the edge lies closer to the lift point than the lever is thick, no lever lies
    on the edge under the point (the placement's contact, ``edge_on_face``, fails by the
    difference): refuted past the re-check's contact tolerance."""
    return (s.t - (x_c.square() + s.dz ** 2).sqrt(), TOL.contact_m)


def _underside_normal(s: Section, x_c: Interval) -> tuple[Interval, Interval]:
    """The lever's bottom-to-top normal m in the plane, as ``Model.place_across`` computes
    it: at the angle of the edge-to-point direction less acos(t / rho). The direction's
    angle is atan2(-dz, -contact), away from atan2's branch cut unless the edge is level
    with the lift point (dz = 0), where it is pi itself (the same cos and sin as -pi)."""
    rho = (x_c.square() + s.dz ** 2).sqrt()
    turn = (s.t / rho).min(1.0).acos()
    if np.all(np.not_equal(s.dz, 0)):     # (a stack's sections all or none: ``_kind``)
        beta = atan2(Interval(np.broadcast_to(np.negative(s.dz), np.shape(x_c.lo))),
                     -x_c) - turn
    else:
        beta = np.pi - turn
    return beta.cos(), beta.sin()


def stroke_end(s: Section, x_c, b, *_) -> dict[str, tuple]:
    """``lever_stroke``'s conditions (a load with a slot) and ``in_slot``'s and
    ``above_ground``'s at lift-off, as (g, slack) with g <= slack required: at the load's
    tip-over the lever, turned about the edge until its tip's top corner meets the tilted
    ceiling — or, where it comes down on a face of the fulcrum first, about that face's far
    corner from there (``stroke._next_pivot``) — still has that corner inside the slot and
    every corner above the ground (by ``s.clearance`` at tip-over). Where it is not certain
    which of the two happens, a condition is refuted only where it fails either way. (A
    third box dimension, the hand's offset, changes none of it.)"""
    x_c, b = Interval.of(x_c), Interval.of(b)
    m_h, m_z, C, corners = _lever_in_plane(s, x_c, b)
    X = corners[0]                                      # the tip's top corner
    g1, (mt_h, mt_z) = _end(s, C, X, *_tip_from_edge(s, x_c, b))
    reach1 = g1["lever reaches the load at tip-over"]
    # Per fulcrum corner: surely on the fulcrum's side at rest, surely on the lever's (a
    # lever through the fulcrum: a corner it never comes down on, as stroke._next_pivot),
    # and whether the turned lever keeps it on the far side surely, or surely not (a
    # corner's side changes once per half turn: the rest and the turned end hold the whole
    # way).
    sure = reach1.hi <= 0            # about the edge all the way
    passed = reach1.lo > 0           # surely not
    for w in s.corners_f:
        a = m_h * w[0] + m_z * w[1]
        d1 = -(mt_h * w[0] + mt_z * w[1])
        sure &= (a.lo > 0) | (d1.lo > 0)
        passed |= (a.hi < 0) & (d1.hi < 0)
    out = {"the lever touches the edge": _touches(s, x_c)}
    need = np.flatnonzero(~np.atleast_1d(sure))
    if len(need):
        pick = lambda v: Interval(np.broadcast_to(v.lo, sure.shape)[need],  # noqa: E731
                                  np.broadcast_to(v.hi, sure.shape)[need])
        g_sw = _switched(_rows(s, need), pick(x_c), pick(b))
    for k, v in g1.items():
        lo = np.array(np.broadcast_to(v.lo, np.shape(sure)), float)
        if len(need):
            p_ = np.atleast_1d(passed)[need]
            lo_n = np.atleast_1d(lo)[need]
            lo_n = np.where(p_, g_sw[k], np.minimum(lo_n, g_sw[k]))
            lo = np.atleast_1d(lo)
            lo[need] = lo_n
            lo = lo.reshape(np.shape(sure))
        out[k] = (Interval(lo, np.maximum(lo, v.hi)), TOL.check_slack)
    for i, Z in enumerate(corners):
        out[f"lever corner {i} above the ground"] = (-Z[1], TOL.check_slack)
        out[f"lever corner {i} no deeper than the slot"] = (s.face_h - s.depth - Z[0],
                                                            TOL.check_slack)
    out["tip under the slot's ceiling"] = (X[1] - s.z_A, TOL.check_slack)
    return out


def _lever_in_plane(s: Section, x_c: Interval, b: Interval):
    """The lever at rest in the plane: its top normal m, the edge point C and its corners
    (tip and effort end, top (through A) and bottom; the tip's top corner first)."""
    m_h, m_z = _underside_normal(s, x_c)
    d_h, d_z = m_z, -m_h
    C = (x_c, s.z_A + s.dz)
    corners = []
    for along in (-b, s.L - b):
        for across in (0.0, -s.t):
            corners.append((along * d_h + across * m_h, s.z_A + along * d_z + across * m_z))
    return m_h, m_z, C, corners


def _tip_from_edge(s: Section, x_c: Interval, b: Interval) -> tuple[Interval, Interval]:
    """The tip's top corner X relative to the edge C in the lever's own frame: along it (tip
    to effort end) and across (bottom to top). The edge lies on the bottom face, t below
    the top face through A and sqrt(|C - A|^2 - t^2) from A along it; where |C - A| < t
    (no lever lies so: ``_touches``) the placement's construction leaves the lever's face
    through C square to C - A (across |C - A|, along 0)."""
    rho2 = x_c.square() + s.dz ** 2
    return -b - (rho2 - s.t ** 2).sqrt(), rho2.sqrt().min(s.t)


def _end(s: Section, C, X, along, across):
    """The end-state conditions (g, with g <= slack required) with the lever's tip corner X
    turned about C onto the ceiling at tip-over, and the turned lever's top normal. ``along``
    and ``across``: X - C in the lever's frame (``_tip_from_edge``). Turned, X lies where
    the circle about C through it meets the ceiling, at the meeting point nearer X (the
    turn nearest 0, ``stroke.solve_turn``: the shorter chord), or, where they do not meet,
    at the circle's point nearest the ceiling (the model's turn there); the lever's frame
    turns with it. Written so and not as a turn angle: the enclosures of the angle's atan2
    and acos and of the rotations by it were 30-95 times the conditions' ranges on boxes of
    any size (the 500 kg example's stroke ends), these are close to them."""
    c, sn = np.cos(s.theta), np.sin(s.theta)
    rot = lambda p: (s.P[0] + c * (p[0] - s.P[0]) - sn * (p[1] - s.P[1]),  # noqa: E731
                     s.P[1] + sn * (p[0] - s.P[0]) + c * (p[1] - s.P[1]))
    A1 = rot((0.0, s.z_A))
    up = (-sn, c)                                       # the ceiling's normal at tip-over
    h1 = (c, sn)                                        # the lift face's normal, along it
    face1 = rot((s.face_h, 0.0))
    along, across = Interval.of(along), Interval.of(across)
    rr = along.square() + across.square() + TOL.norm_eps ** 2
    rho = rr.sqrt()
    height = up[0] * (A1[0] - C[0]) + up[1] * (A1[1] - C[1])   # of the ceiling above C
    reach = height.abs() - rho
    h = height.clip(lo=-rho, hi=rho)
    chord = h1[0] * (X[0] - C[0]) + h1[1] * (X[1] - C[1])
    side = Interval(np.where(chord.lo > 0, 1.0, -1.0), np.where(chord.hi < 0, -1.0, 1.0))
    k = side * (rr - h.square()).sqrt()
    w = (h * up[0] + k * h1[0], h * up[1] + k * h1[1])         # the turned X - C
    Y = (C[0] + w[0], C[1] + w[1])
    # The frame (d along, m = d turned a quarter across) that has X - C at (along, across)
    # has w there once turned: w = along d + across m, so d = (along w - across m_w) / |w|^2
    # with m_w = w turned a quarter.
    d = ((along * w[0] + across * w[1]) / rr, (along * w[1] - across * w[0]) / rr)
    m = (-d[1], d[0])
    depth = -(h1[0] * (Y[0] - face1[0]) + h1[1] * (Y[1] - face1[1]))
    g = {"lever reaches the load at tip-over": reach,
         "tip corner inside the slot at tip-over": -depth,
         "tip corner within the slot's depth at tip-over": depth - s.depth}
    # The corners as ``_lever_in_plane`` orders them, from the tip's top one.
    for i, (u, v) in enumerate(((0.0, 0.0), (0.0, -s.t), (s.L, 0.0), (s.L, -s.t))):
        g[f"lever corner {i} height at tip-over"] = s.clearance - (Y[1] + u * d[1] + v * m[1])
    return g, m


def _switched(s: Section, x_c: Interval, b: Interval) -> dict[str, np.ndarray]:
    """The end-state conditions' lower bounds where the lever comes down on the fulcrum's
    face at a corner W beside the edge first (the least turn at which the bottom face's line
    reaches one) and turns on about W: the least over the corners that can be first, +inf
    where none can be (or the lever's end went through the ground on the way), -inf where a
    further corner is passed after W (not followed). Both corners in one pass, the boxes
    repeated once per corner: each operation one numpy call for both (the calls' overhead,
    not their length, is the cost)."""
    n, k = np.size(x_c.lo), len(s.beside_f)
    rep = lambda v: Interval(np.tile(v.lo, k), np.tile(v.hi, k))  # noqa: E731
    # A point per box for each corner, the corners one after the other (as ``rep``).
    per = lambda vs: np.concatenate([np.broadcast_to(v, (n,)) for v in vs])  # noqa: E731
    w_h, w_z = per([w[0] for w in s.beside_f]), per([w[1] for w in s.beside_f])
    rest = [(per([r[i][0] for r in s.rests_f]), per([r[i][1] for r in s.rests_f]))
            for i in range(len(s.rests_f[0]))]
    s = _rows(s, np.tile(np.arange(n), k))
    m_h, m_z, C, corners = _lever_in_plane(s, rep(x_c), rep(b))
    X = corners[0]
    # In the plane a positive turn lowers the tip: the tip rises (the hand goes down) at
    # negative turns, and corner w is reached at the root of -(m_turned . w) in (-pi, 0).
    a = m_h * w_h + m_z * w_z
    phi_w = atan2(-a, m_h * w_z - m_z * w_h) - np.pi
    usable = ~(a.lo > 0)
    first = np.where(usable, phi_w.lo, -np.inf).reshape(k, n).max(axis=0)
    possible = usable & (phi_w.hi >= np.tile(first, k))
    cw, sw_ = phi_w.cos(), phi_w.sin()
    on = _turned(C, cw, sw_)
    C2 = (C[0] + w_h, C[1] + w_z)
    # X - W in the turned lever's frame: across as X - C (W is on the bottom face, as C),
    # along less W's distance from C, which is |W - C| either way along.
    along, across = _tip_from_edge(s, rep(x_c), rep(b))
    wd = w_h * (cw * m_z + sw_ * m_h) + w_z * (sw_ * m_z - cw * m_h)
    wn = np.hypot(w_h, w_z)
    wd = Interval(np.where(wd.lo > 0, wn, np.maximum(wd.lo, -wn)),
                  np.where(wd.hi < 0, -wn, np.minimum(wd.hi, wn)))
    g2, (mh2, mz2) = _end(s, C2, on(X), along - wd, across)
    # A corner surely under the ground by then went through it on the way: that stroke
    # ends on the ground (``stroke.run`` fails it), the path is no design.
    for Z in corners:
        possible &= ~(on(Z)[1].hi < -1e-4)
    ok = _clear_of(rest, (0.0, 0.0), mh2, mz2)
    return {key: np.where(possible, np.where(ok, np.broadcast_to(v.lo, possible.shape),
                                             -np.inf), np.inf).reshape(k, n).min(axis=0)
            for key, v in g2.items()}


def _turned(C, cp, sp):
    """Points turned about C by the angle of cosine cp and sine sp."""
    return lambda p: (C[0] + cp * (p[0] - C[0]) - sp * (p[1] - C[1]),
                      C[1] + sp * (p[0] - C[0]) + cp * (p[1] - C[1]))


def _clear_of(ws, origin, mt_h, mt_z) -> np.ndarray:
    """Where (per box) the lever of top normal (``mt_h``, ``mt_z``) about ``origin``
    certainly keeps every point of ``ws`` (relative to that pivot) on the far side of its
    bottom face."""
    clear = np.ones(np.shape(np.asarray(Interval.of(mt_h).lo)), bool)
    for w_h, w_z in ws:
        clear &= (-(mt_h * (w_h - origin[0]) + mt_z * (w_z - origin[1]))).lo > 0.0
    return clear


def section(model, args) -> tuple[Section, list[int]] | None:
    """The node's ``Section`` from its model and the indices of its three variables, or
    None where the planar reduction does not
    apply (a lever not placed across its fulcrum, a push that is not vertical, a load whose
    pivot edge does not run across the plane)."""
    prob = model.problem
    bottom, edge_f = args["lever_face"], args["edge"]
    lever, fulc = prob.object(bottom.obj), prob.object(edge_f.obj)
    load = prob.object(args["load"])
    pl = model.placements.get(lever.name)
    if pl is None or pl.kind != "across" or not load.fixed or not np.allclose(
            np.asarray(args.get("push", (0, 0, -1)), float), (0, 0, -1)):
        return None
    names = [v.name for v in model.vars]
    keys = ("contact", "bite", "hand_offset") if f"{lever.name}.hand_offset" in names else \
        ("contact", "bite")
    try:
        idx = [names.index(f"{lever.name}.{k}") for k in keys]
    except ValueError:
        return None
    A = load.R_WO @ np.asarray(args["lift"].p_O, float) + load.p_WO
    face = load.body.faces[load.body.nearest_face(args["lift"].p_O)]
    n_W = load.R_WO @ face.normal_O
    h = np.array([n_W[0], n_W[1], 0.0]) / np.hypot(n_W[0], n_W[1])
    P, e_P = load_pivot(load, A)
    if abs(e_P @ h) > 1e-9 or abs(e_P[2]) > 1e-9:
        return None
    # The fulcrum's geometry relative to the edge, read off the model at one placement.
    x0 = np.array([(v.lo + v.hi) / 2 for v in model.vars])
    R_f, p_f = model.pose(fulc.name)
    C = model.point_W(fulc.name, fulc.body.edges[edge_f.name].p0_O)
    C1 = model.point_W(fulc.name, fulc.body.edges[edge_f.name].p1_O)
    base = fulc.body.faces[model.placements[fulc.name].face]
    V = ca.horzcat(*[model.point_W(fulc.name, v) for v in base.vertices_O])
    G = model.point_W(fulc.name, fulc.body.com_O)
    W = ca.horzcat(*[model.point_W(fulc.name, v)
                     for v in fulc.body.mesh.convex_hull.vertices])
    f = ca.Function("geom", [model.x], [(C + C1) / 2, G, V, C1 - C, W])
    Cn, Gn, Vn, En, Wn = (np.array(v) for v in f(x0))
    Cn, Gn, En = Cn.ravel(), Gn.ravel(), En.ravel()
    if abs(En @ h) > 1e-9 * np.linalg.norm(En) or abs(En[2]) > 1e-9 * np.linalg.norm(En):
        return None             # the edge does not run square across the plane
    hc = lambda p: float(h @ (p - A))                      # noqa: E731
    u = [hc(Vn[:, i]) - hc(Cn) for i in range(Vn.shape[1])]
    mu = float(args.get("friction", prob.world.friction))
    Lb = lever.body
    t = float(Lb.extents_m[int(np.argmax(np.abs(Lb.faces[bottom.name].normal_O)))])
    c_M = load.R_WO @ load.body.com_O + load.p_WO
    # The ranges every design of the node lies in (not the variables' sampling boxes): the
    # edge on the lift face's outer side (min_distance) and under the lever (edge_on_face:
    # within its length of the lift point), the bite within the slot (in_slot), the hand on
    # the effort half (lever_moment).
    L = float(Lb.extents_m[Lb.long_axis])
    gap = float(h @ (A - (load.R_WO @ face.center_O + load.p_WO)))
    depth = load.slot.depth_m if load.slot is not None else float(args.get("bare_bite", 0.02))
    hand_min = float(args.get("min_hand_offset", 0.05))
    ranges = ((max(0.0, -gap), float(np.hypot(L, t))), (0.0, depth), (hand_min, L / 2))
    theta = tip_over_angle(P, e_P, load.R_WO @ load.body.com_O + load.p_WO)
    return Section(
        z_A=float(A[2]), dz=float(Cn[2] - A[2]), t=t, L=float(Lb.extents_m[Lb.long_axis]),
        P=(hc(P), float(P[2])), c_M=(hc(c_M), float(c_M[2])), m_M=load.mass_kg,
        m_L=lever.mass_kg, m_f=fulc.mass_kg, g=prob.world.gravity_mps2,
        mu_tip=contact_friction(prob, lever.name, load.name, mu),
        mu_f=contact_friction(prob, lever.name, fulc.name, mu),
        mu_g=ground_friction(fulc, mu), mu_p=ground_friction(load, mu),
        fmax=float(args.get("max_force", np.inf)),
        G_f=(hc(Gn) - hc(Cn), float(Gn[2] - Cn[2])), base=(min(u), max(u)),
        hand_min=hand_min, ranges=ranges[:len(idx)],
        depth=load.slot.depth_m if load.slot is not None else 0.0, face_h=-gap,
        theta=float(theta),
        **_outline([(hc(Wn[:, i]) - hc(Cn), float(Wn[2, i] - Cn[2]))
                    for i in range(Wn.shape[1])])), idx


def _outline(ws) -> dict:
    """``corners_f``, ``beside_f`` and ``rests_f`` of a Section from the fulcrum's corners in
    the plane relative to the edge: the corners of their convex polygon (the edge's own
    projects to the origin, a corner of it) but the origin, counter-clockwise, the origin's
    two neighbours, and the others relative to each of those."""
    # Imported here: scipy.spatial is most of the constraint templates' import, which
    # `smplan list` and `validate` (a domain file, a problem) pay and never use.
    from scipy.spatial import ConvexHull
    P = np.vstack([np.zeros((1, 2)), np.round(np.asarray(ws, float), 12)])
    order = list(ConvexHull(P).vertices)
    if 0 not in order:
        return {}
    k = order.index(0)
    ring = order[k + 1:] + order[:k]
    pts = [tuple(float(v) for v in P[i]) for i in ring]
    beside = (pts[0], pts[-1])
    rests = [[(v[0] - w[0], v[1] - w[1]) for v in pts
              if abs(v[0] - w[0]) + abs(v[1] - w[1]) > 1e-9] for w in beside]
    most = max(map(len, rests))
    return {"corners_f": tuple(pts), "beside_f": beside,
            "rests_f": tuple(tuple(r + r[:1] * (most - len(r))) for r in rests)}


@dataclass(frozen=True)
class Refutation:
    """One node's branch and bound, to be run with others' (``refute``): its section, its
    conditions ``conditions(s, *box, **case)`` in each of ``cases`` and ``shared(s, *box)``
    the same in every case (both ``{name: (g, slack)}``, g <= slack required), and the
    message's words."""
    s: Section
    conditions: Callable
    cases: tuple[dict, ...]
    claim: str
    dims: str
    shared: Callable | None = None

    # The nodes' certificates are asked for together (``search.algorithm._certify_late``).
    @staticmethod
    def refute(jobs: list["Refutation"], deadline: float | None = None) -> list[str | None]:
        return refute(jobs, deadline)


def refutation(model, args) -> Refutation | None:
    """The branch and bound (``refute``) that proves the node infeasible by its lift-off
    conditions, with the stroke's end (``stroke_end``) where the node holds that too, or None
    where the node's conditions are not the planar ones. ``args``: a ``lever_moment`` use of
    the node (``LeverMoment.certify`` runs it alone). The lift-off and the stroke's end
    together, because each may be met where
    the other is not: a node whose lift-off needs the lever far out over the fulcrum and
    whose stroke's end needs it near (measured: the low-fulcrum example's lever on its side,
    whose lift-off alone the tip's friction limited by the pivot no longer refutes)."""
    got = section(model, args)
    if got is None or len(got[1]) != 3 or not _check(model, *got):
        return None
    s = got[0]
    clearance = _stroke_clearance(model, args, *got)
    claim = "no lever placement meets the lift-off conditions" + (
        "" if clearance is None else " and reaches the tip-over still in the slot")
    return Refutation(
        s if clearance is None else replace(s, clearance=clearance), lift_off,
        tuple({"slip": d, "pivot": p} for d in (1.0, -1.0, 0.0) for p in ("holds", "slides")),
        claim, "contact, bite and hand offset", None if clearance is None else stroke_end)


def _stroke_clearance(model, args, s: Section, idx) -> float | None:
    """The clearance of the node's own ``lever_stroke`` for the same lever (the limit of its
    corners' heights at tip-over), where it has one that ``_check_stroke`` reproduces."""
    label = f"lever_stroke[{args['lever_face'].obj}]"
    limits = {r.limit for r in model.residuals if r.constraint == label
              and r.what.startswith("lever corner") and "tip-over" in r.what}
    if s.depth <= 0 or len(limits) != 1 or not _check_stroke(model, args, s, idx[:2]):
        return None
    return limits.pop()


def refutation_stroke(model, args) -> Refutation | None:
    """The branch and bound that proves the node infeasible by the stroke's end
    (``lever_stroke``, a load with a slot) with the lever's lift-off placement (``in_slot``,
    ``above_ground``), or None (no slot, or conditions that are not the planar ones).
    ``args``: a ``lever_stroke`` use of the node."""
    got = section(model, args)
    if got is None or got[0].depth <= 0 or not _check_stroke(model, args, *got):
        return None
    return Refutation(replace(got[0], clearance=float(args.get("clearance", 0.02))),
                      stroke_end, ({},),
                      "no lever placement reaches the tip-over still in the slot and above "
                      "the ground", "contact and bite")


def refute(jobs: list[Refutation], deadline: float | None = None) -> list[str | None]:
    """Each job's message (``_refute``), or None; the jobs alike (``_kind``) in one branch and
    bound, a round's boxes of all of them evaluated in one pass: a round's cost is mostly
    numpy's per-operation overhead, which one node's few boxes pay as much as many nodes'
    (measured: the 500 kg proofs' 24 nodes took 5.6 s one at a time)."""
    out: list[str | None] = [None] * len(jobs)
    kinds: dict[tuple, list[int]] = {}
    for i, j in enumerate(jobs):
        kinds.setdefault(_kind(j), []).append(i)
    for idx in kinds.values():
        for i, msg in zip(idx, _refute([jobs[i] for i in idx], deadline)):
            out[i] = msg
    return out


def _kind(j: Refutation) -> tuple:
    """What jobs must share to be stacked: their conditions, cases and box dimensions, and
    the sections' branches (``if`` on a section's number in the conditions)."""
    s = j.s
    return (j.conditions, j.shared, repr(j.cases), len(s.ranges), s.mu_p is None,
            s.dz == 0, len(s.beside_f), tuple(len(r) > 0 for r in s.rests_f))


def _stack(sections: list[Section]) -> Section:
    """The sections as one whose numbers are arrays, one entry per section (``_rows`` picks
    one per box). The fulcrum's corners are padded to the same count with repeats of each
    one's first, which ask nothing new."""
    def corners(pts, n):
        return tuple(pts) + tuple(pts[:1]) * (n - len(pts))

    def col(vals):
        return tuple(np.array(v, float) for v in zip(*vals)) if vals[0] else ()
    n_f = max(len(s.corners_f) for s in sections)
    n_r = max((len(r) for s in sections for r in s.rests_f), default=0)
    k = len(sections[0].rests_f)
    got = {}
    for f in fields(Section):
        vals = [getattr(s, f.name) for s in sections]
        if f.name == "ranges":
            got[f.name] = ()
        elif f.name == "stacked":
            got[f.name] = True
        elif f.name == "mu_p" and vals[0] is None:
            got[f.name] = None
        elif f.name in ("corners_f", "beside_f"):
            n = n_f if f.name == "corners_f" else len(vals[0])
            got[f.name] = tuple(tuple(np.array([corners(v, n)[i][a] for v in vals], float)
                                      for a in (0, 1)) for i in range(n))
        elif f.name == "rests_f":
            got[f.name] = tuple(
                tuple(tuple(np.array([corners(v[j], n_r)[i][a] for v in vals], float)
                            for a in (0, 1)) for i in range(n_r)) for j in range(k))
        elif isinstance(vals[0], tuple):
            got[f.name] = col(vals)
        else:
            got[f.name] = np.array(vals, float)
    return Section(**got)


def _rows(s: Section, idx) -> Section:
    """A stacked section's numbers at the entries ``idx`` (one per box); a section of one
    node as it is (its numbers broadcast)."""
    if not s.stacked:
        return s

    def at(v):
        if isinstance(v, np.ndarray):
            return v[idx]
        return tuple(at(e) for e in v) if isinstance(v, tuple) else v
    return Section(**{f.name: at(getattr(s, f.name)) for f in fields(Section)})


def _refute(jobs: list[Refutation], deadline: float | None = None) -> list[str | None]:
    """Interval branch and bound over each job's ranges: refute every box (in every one of
    the cases: a box is refuted when each case is), splitting the survivors; a job's
    message when none of its boxes survives, None when one's centre meets every condition
    (nothing to refute), its boxes run out (MAX_BOXES) or the ``deadline`` passes first. The
    shared conditions are held once per round (measured: the stroke's end asked
    again in each of 6 cases was 50 of an 85 s search on a sweep problem without a
    design)."""
    own, shared, cases = jobs[0].conditions, jobs[0].shared, jobs[0].cases
    S = _stack([j.s for j in jobs])
    reps = len(cases)

    def conditions(s, *box):      # all of them, where a box's centre is asked (_at_points)
        got = own(s, *box)
        return got if shared is None else {**got, **shared(s, *box)}
    out: list[str | None] = [None] * len(jobs)
    # Each job's boxes' lower and upper corners, and the cases each box has still open: a
    # case refuted on a box fails at every point of it, so in each of its halves too, which
    # are asked only the cases their box left open.
    live = {}
    for i, j in enumerate(jobs):
        lo0, hi0 = (np.array([r[e] for r in j.s.ranges]) for e in (0, 1))
        live[i] = (lo0[None], hi0[None], np.ones((1, reps), bool))
    seen = [0] * len(jobs)
    counts: list[dict[str, int]] = [{} for _ in jobs]
    case_of = {k: np.array([c[k] for c in cases]) for k in cases[0]}
    while live:
        if deadline is not None and time.monotonic() > deadline:
            return out            # the proofs complete by then, and None for the rest
        for i in [i for i, (lo, _, _) in live.items() if seen[i] + len(lo) > MAX_BOXES]:
            del live[i]
        if not live:
            break
        order = list(live)
        sizes = [len(live[i][0]) for i in order]
        lo, hi, open_ = (np.vstack([live[i][e] for i in order]) for e in (0, 1, 2))
        job_of = np.repeat(order, sizes)          # each box's job
        pos = np.repeat(np.arange(len(order)), sizes)
        for i, m in zip(order, sizes):
            seen[i] += m
        m = len(lo)
        box = [Interval(lo[:, d], hi[:, d]) for d in range(lo.shape[1])]
        common = {} if shared is None else shared(_rows(S, job_of), *box)
        # Every box's open cases in one evaluation, a row per (box, case); the shared
        # conditions, evaluated once per box, repeated alike.
        at_box, at_case = np.nonzero(open_)
        rows = [Interval(v.lo[at_box], v.hi[at_box]) for v in box]
        params = {k: v[at_case] for k, v in case_of.items()}
        per = lambda v: np.broadcast_to(v, (m,))[at_box] if np.ndim(v) else v  # noqa: E731
        lows = {**{k: (g.lo, slack) for k, (g, slack) in
                   own(_rows(S, job_of[at_box]), *rows, **params).items()},
                **{k: (per(g.lo), per(slack)) for k, (g, slack) in common.items()}}
        refuted = np.zeros(len(at_box), bool)
        at_pos = pos[at_box]
        for name, (g_lo, slack) in lows.items():
            fail = ~refuted & (g_lo > slack)
            got = np.bincount(at_pos[fail], minlength=len(order))
            for p, i in enumerate(order):
                counts[i][name] = counts[i].get(name, 0) + int(got[p])
            refuted |= fail
        open_[at_box[refuted], at_case[refuted]] = False
        keep = open_.any(axis=1)
        for p, i in enumerate(order):
            if not keep[pos == p].any():
                del live[i]
                top = sorted(counts[i].items(), key=lambda kv: -kv[1])
                why = ", ".join(f"{k} ({v})" for k, v in top if v)
                out[i] = f"{jobs[i].claim} ({seen[i]} boxes of {jobs[i].dims} refuted by: {why})"
        lo, hi, open_, job_of, pos = lo[keep], hi[keep], open_[keep], job_of[keep], pos[keep]
        if not len(lo):
            break
        at = _at_points(conditions, S, job_of, lo, hi)
        met = np.all([g[0] <= 0 for g in at.values()], axis=0)
        split = _split_order(at)
        for p in np.unique(pos):
            mine, i = pos == p, order[p]
            if met[mine].any():
                del live[i]       # a placement meets the conditions: nothing to refute
            else:
                live[i] = _split(lo[mine], hi[mine], split[mine], open_[mine])
    return out


def _at_points(conditions, s: Section, job_of, lo: np.ndarray, hi: np.ndarray
               ) -> dict[str, np.ndarray]:
    """The conditions' lower bounds at each box's centre and at the centre moved to the box's
    upper side along each axis in turn: ``{name: array (1 + n, boxes)}``, row 0 the centres.
    One call on all the points stacked (the conditions are elementwise over boxes): a
    call's cost is mostly numpy's per-operation overhead, not its rows, and one call per
    point set made the centre and split points 5 of a lift-off round's 8 calls. ``job_of``:
    each box's entry of the stacked section ``s``."""
    c = (lo + hi) / 2
    n = lo.shape[1]
    pts = [c]
    for i in range(n):
        x = c.copy()
        x[:, i] = hi[:, i]
        pts.append(x)
    X = np.vstack(pts)
    got = conditions(_rows(s, np.tile(job_of, 1 + n)), *[X[:, j] for j in range(n)])
    return {name: np.broadcast_to(g.lo, (len(X),)).reshape(1 + n, len(lo))
            for name, (g, _) in got.items()}


def _split_order(at: dict[str, np.ndarray]) -> np.ndarray:
    """For each box, its sides in the order to split them: where the conditions change most
    across it first (their change over half the side at the box's centre, from
    ``_at_points``, each relative to its own change over the box), so that a box is cut
    where its enclosures are widest, not where it merely is longest (near an upright lever
    the geometry turns fast with the contact and barely with the hand: splitting the
    longest side instead took 20 000 boxes where this takes 100)."""
    smear = None
    for g in at.values():
        with np.errstate(invalid="ignore"):          # -inf - -inf: a condition standing aside
            dg = np.abs(g[1:] - g[0]).T
        dg = np.where(np.isfinite(dg), dg, 1e300)
        part = dg / np.maximum(dg.max(axis=1, keepdims=True), 1e-300)
        smear = part if smear is None else smear + part
    return np.argsort(-smear, axis=1, kind="stable")


def _split(lo: np.ndarray, hi: np.ndarray, order: np.ndarray, open_: np.ndarray):
    """The boxes halved along their first side in ``order``, and along the next ones too
    while a round stays within ROUND_BOXES: a round's cost is mostly numpy's per-operation
    overhead, nearly the same for 1 box as for a few hundred, so the first rounds, with a
    handful of boxes, take several levels of the tree at once. Each half keeps its box's
    cases still ``open_`` (one row of booleans per box)."""
    levels = 1
    while levels < order.shape[1] and len(lo) << (levels + 1) <= ROUND_BOXES:
        levels += 1
    for j in range(levels):
        k = order[:, j]
        rows = np.arange(len(lo))
        mid = (lo[rows, k] + hi[rows, k]) / 2
        lo2, hi1 = lo.copy(), hi.copy()
        hi1[rows, k] = mid
        lo2[rows, k] = mid
        lo, hi, order = np.vstack([lo, lo2]), np.vstack([hi1, hi]), np.vstack([order, order])
        open_ = np.vstack([open_, open_])
    return lo, hi, open_


def _check_stroke(model, args, s: Section, idx) -> bool:
    """As ``_check``, for ``stroke_end``: the model's depth of the tip corner in the slot and
    its lowest corner at tip-over, at sample placements."""
    label = f"lever_stroke[{args['lever_face'].obj}]"
    depth = [i for i, r in enumerate(model.residuals) if r.constraint == label
             and r.what == "tip corner inside the slot at tip-over" and r.op == ">="]
    heights = [i for i, r in enumerate(model.residuals) if r.constraint == label
               and r.what.startswith("lever corner") and "tip-over" in r.what]
    if not depth or not heights:
        return False
    reach = [i for i, r in enumerate(model.residuals) if r.constraint == label
             and r.what == "lever cannot reach the load at tip-over"]
    if not reach:
        return False
    f = ca.Function("chk", [model.x], [model.residuals[depth[0]].value,
                                       ca.mmin(ca.vertcat(*[model.residuals[i].value
                                                             for i in heights])),
                                       model.residuals[reach[0]].value])
    rng = np.random.default_rng(0)
    lo = np.array([v.lo for v in model.vars])
    hi = np.array([v.hi for v in model.vars])
    X = lo + rng.random((CHECK_POINTS, len(lo))) * (hi - lo)
    d_model, z_model, r_model = (np.array(v).ravel() for v in f.map(CHECK_POINTS)(X.T))
    conds = stroke_end(replace(s, clearance=0.0), X[:, idx[0]], X[:, idx[1]])
    r_mine = conds["lever reaches the load at tip-over"][0].lo
    # Where the lever may come down on the fulcrum's face the planar conditions stand aside
    # (-inf) and the model's pivot moves: compared only where it surely does not.
    clear = np.isfinite(r_mine)
    if not clear.any() or not np.allclose(r_mine[clear], r_model[clear], atol=1e-7):
        return False
    d_mine = -conds["tip corner inside the slot at tip-over"][0].lo
    z_mine = -np.max([conds[f"lever corner {i} height at tip-over"][0].lo for i in range(4)],
                     axis=0)
    # The turned lever is compared where its turn exists (else both are fallback values).
    use = clear & (r_mine < -1e-6)
    return bool(np.allclose(d_mine[use], d_model[use], atol=1e-7) and
                np.allclose(z_mine[use], z_model[use], atol=1e-7))


def _check(model, s: Section, idx) -> bool:
    """Whether the planar expressions give the model's own residual values (hand force, the
    moment arms, the fulcrum's friction) at sample placements: a certificate is given only
    for conditions it has been seen to reproduce."""
    want = {"hand force": "hand force", "lever arm of the tip force about the load's pivot":
            "tip force's arm about the pivot",
            "lever arm of the push about the fulcrum": "push's arm about the fulcrum"}
    rows = {}
    for i, r in enumerate(model.residuals):
        if r.constraint.startswith("lever_moment[") and r.what in want and r.op in (">=", "<="):
            rows.setdefault(want[r.what], i)
    if len(rows) < 3:
        return False
    f = ca.Function("chk", [model.x], [ca.vertcat(*[model.residuals[i].value
                                                    for i in rows.values()])])
    rng = np.random.default_rng(0)
    lo = np.array([v.lo for v in model.vars])
    hi = np.array([v.hi for v in model.vars])
    X = lo + rng.random((CHECK_POINTS, len(lo))) * (hi - lo)
    got = np.array(f.map(CHECK_POINTS)(X.T)).reshape(len(rows), CHECK_POINTS)
    got = dict(zip(rows, got))
    conds = lift_off(s, X[:, idx[0]], X[:, idx[1]], X[:, idx[2]])
    arms = {k: 0.01 - conds[k][0].lo for k in ("tip force's arm about the pivot",
                                               "push's arm about the fulcrum")}
    for k, v in arms.items():
        if not np.allclose(v, got[k], rtol=1e-6, atol=1e-9, equal_nan=True):
            return False
    # The forces are compared where the arms hold (see ``lift_off``).
    use = (np.minimum(*arms.values()) >= 0.01) & np.isfinite(got["hand force"])
    mine = conds["hand force"][0].lo[use] + s.fmax
    want = got["hand force"][use]
    return use.sum() >= 3 and bool(np.all(np.abs(mine - want) <= 1e-6 * np.maximum(
        1.0, np.abs(want))))
