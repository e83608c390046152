"""Quasi-static lever mechanics of DESIGN §5 at the moment the load starts to tip.

Written once for numpy vectors and CasADi SX alike (the ``geometry`` helpers dispatch on type),
so the solver's constraint and the verifier's recomputation use the same statics on different
inputs: the solver's symbolic poses, the verifier's poses read back from the plan.

Frames: everything in the world W. Forces in N, moments in N·m.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..core.geometry import cross, dot, is_symbolic, norm


@dataclass
class LeverInput:
    A: object          # (3,) where the lever's top face touches the load's lift point
    n: object          # (3,) unit normal of the lever's top face (the push direction on the load)
    P: object          # (3,) a point on the load's pivot axis (its bottom edge far from A)
    e_P: object        # (3,) unit pivot axis, oriented so rotating about it lifts A
    c_M: object        # (3,) the load's centre of mass
    m_M: float         # load mass (kg)
    C: object          # (3,) the lever's contact point on the fulcrum edge
    e_C: object        # (3,) unit direction of the fulcrum edge (any sign)
    G_L: object        # (3,) the lever's centre of mass
    m_L: float         # lever mass (kg)
    H: object          # (3,) the hand point on the lever
    u: object          # (3,) unit push direction
    mu_tip: float      # Coulomb coefficient lever–load
    mu_fulcrum: float  # Coulomb coefficient lever–fulcrum
    g: float           # gravity (m/s²)
    eps: float         # smoothing inside norms
    # (3,) the lever's top-face normal, the fulcrum contact's normal, where the load's contact
    # normal n is another (a tip corner on a slot's ceiling); None: n.
    n_L: object = None
    # Coulomb coefficient load–ground at the pivot; None: the pivot holds any sideways force.
    mu_pivot: float | None = None
    # (3,) the lever's axis (either way): the statics then also return how fast the lever
    # slides along it on the load (``slide``, for unit lever rotation), and with ``slide_sign``
    # +-1 the friction is the slide's that way along it, however it slides (the state just
    # after the slide turns, where its own direction is none).
    axis: object = None
    slide_sign: object = 0.0


def _vec(x, like):
    return ca.DM(np.asarray(x, float).reshape(3)) if is_symbolic(like) and not is_symbolic(x) else x


def _sign(x):
    return ca.sign(x) if is_symbolic(x) else float(np.sign(x))


def _where(cond, a, b):
    if isinstance(cond, (bool, np.bool_)):
        return a if cond else b
    return ca.if_else(cond, a, b) if is_symbolic(cond, a, b) else (a if cond else b)


def _clip(x, lo, hi):
    return ca.fmin(ca.fmax(x, lo), hi) if is_symbolic(x) else min(max(x, lo), hi)


def tip_friction(AP, e_P, n, slip, tau_weight, W: float, mu: float, mu_ground: float | None,
                 eps: float):
    """The tip's friction per newton of its normal force, ``beta`` (-mu <= beta <= mu), where
    the tip's contact normal is n, the lever slides along the load in direction ``slip``,
    ``AP`` runs from the load's pivot to the tip, the load's weight W has moment
    ``tau_weight`` about the pivot axis ``e_P`` and the pivot's ground has ``mu_ground``.

    With the pivot held, the lever slides along the load and its friction is the full
    mu_tip N, dragging the load along the slide. The ground holds the pivot against that
    drag only up to mu_ground times its normal force (the load's weight less the tip's lift),
    and past it the pivot slides instead and the tip holds: its friction is then what the
    pivot's sliding leaves (the largest beta with the pivot at its limit), less than the
    full. Measured (docs/physics.md): MuJoCo's load slides at the pivot and its tip friction
    stays 0.23-0.34 of the normal force where full friction needed the ground to hold 0.83-1.66
    of its own, and the full-friction statics over-predicted those designs by 14-40 %.

    The sideways drag is taken along its direction at full friction, d: for another beta its
    size along d is at most its whole size, so the beta found is at least the exact one (the
    direction barely turns in a lever's vertical plane, where it is exact).

    Where even a frictionless tip leaves the pivot more than it holds, the tip holds the load
    back (beta < 0: its friction against the slide), as much as puts the pivot at its limit:
    the load's sliding reverses the lever's slip along it, or the tip sticks. Measured
    (docs/physics.md): sweep seed 5's design, where beta was cut at 0 and the model asked
    10.56 N at lift-off, tips in MuJoCo at 5.84 N with the tip's friction 0.18 of its normal
    force against the slide; with beta below 0 the model asks 5.90 N and its tip force is
    254 N with 0.23 against the slide (MuJoCo: 242 N, 0.18). Past even the full friction
    held back, beta is -mu: the pivot slides whatever the tip does, as before."""
    if mu_ground is None:
        return mu
    z = _vec(np.array([0.0, 0.0, 1.0]), n)
    full = n + mu * slip
    side = full - dot(full, z) * z
    d = side / norm(side, eps)
    # The pivot holds while N (n_d + beta s_d) <= mu_g (W - N (n_z + beta s_z)), with
    # N = a / (tau_n + beta tau_s): linear in beta, beta K <= Q.
    a = -tau_weight
    tau_n = dot(e_P, cross(AP, n))
    tau_s = dot(e_P, cross(AP, slip))
    mg = mu_ground
    K = a * (dot(slip, d) + mg * dot(slip, z)) - mg * W * tau_s
    Q = mg * W * tau_n - a * (dot(n, d) + mg * dot(n, z))
    # K <= 0: more friction never makes the pivot slide (or it slides whatever the tip does):
    # the full friction, as with a held pivot.
    return _where(K > 0, _clip(Q / _where(K > 0, K, 1.0), -mu, mu), mu)


def lever_statics(q: LeverInput) -> dict:
    """Forces at lift-off. Returns tip normal force, the tip force vector on the load, the hand
    force, the fulcrum's force on the lever, and the friction ratio it needs at the fulcrum."""
    like = q.n
    A, P, e_P, c_M, C = (_vec(v, like) for v in (q.A, q.P, q.e_P, q.c_M, q.C))
    e_C, G_L, H, u, n = (_vec(v, like) for v in (q.e_C, q.G_L, q.H, q.u, q.n))
    z = _vec([0.0, 0.0, 1.0], like)
    # Orient the fulcrum axis so that a positive rotation about it lifts the lever's tip.
    e_C = e_C * _sign(dot(cross(e_C, A - C), z))
    # Velocities at A for unit lever rotation; the load's rotation keeps the contact closed.
    v_L = cross(e_C, A - C)
    w_M = cross(e_P, A - P)
    k = dot(v_L, n) / dot(w_M, n)
    v_rel = v_L - k * w_M                     # lever relative to load, tangent to the contact
    slip = v_rel / norm(v_rel, q.eps)
    slide = None
    if q.axis is not None:
        a = _vec(q.axis, like)
        t = a - dot(a, n) * n
        t = t / norm(t, q.eps)
        slide = dot(v_rel, t)
        slip = _where(q.slide_sign != 0, q.slide_sign * t, slip)
    W_M = _vec([0.0, 0.0, -q.m_M * q.g], like)
    W_L = _vec([0.0, 0.0, -q.m_L * q.g], like)
    tau_weight = dot(e_P, cross(c_M - P, W_M))          # < 0: the load's weight resists
    # Friction drags the load along the lever's slip; the lever feels the opposite.
    beta = tip_friction(A - P, e_P, n, slip, tau_weight, q.m_M * q.g, q.mu_tip, q.mu_pivot,
                        q.eps)
    push_dir = n + beta * slip                # tip force on the load per newton of normal force
    tau_push = dot(e_P, cross(A - P, push_dir))         # > 0: the push can tip the load
    N_tip = -tau_weight / tau_push
    F_A = N_tip * push_dir                              # on the load; the lever gets -F_A
    tau_hand = dot(e_C, cross(H - C, u))                # > 0: pushing along u lifts the tip
    tau_rest = dot(e_C, cross(A - C, -F_A)) + dot(e_C, cross(G_L - C, W_L))
    F_hand = -tau_rest / tau_hand
    R = F_A - W_L - F_hand * u                          # fulcrum on lever (equilibrium)
    n_L = n if q.n_L is None else _vec(q.n_L, like)
    R_n = dot(R, n_L)
    R_t = norm(R - R_n * n_L, q.eps)
    return {"N_tip": N_tip, "F_A": F_A, "tip_force": norm(F_A), "tau_push": tau_push,
            "tau_hand": tau_hand, "hand_force": F_hand, "R": R, "R_n": R_n, "R_t": R_t,
            "load_weight": q.m_M * q.g, "tau_weight": tau_weight, "tip_friction": beta,
            "slide": slide}


def support_reaction(R_on_lever, C, G_f, m_f: float, g: float):
    """The fulcrum's ground reaction: total force on the fulcrum (excluding the ground) and the
    centre of pressure (x, y) where the ground must push back (DESIGN §5, fulcrum stable)."""
    like = R_on_lever
    C, G_f = _vec(C, like), _vec(G_f, like)
    W_f = _vec([0.0, 0.0, -m_f * g], like)
    F = -R_on_lever + W_f
    M = cross(C, -R_on_lever) + cross(G_f, W_f)
    cop_x, cop_y = -M[1] / F[2], M[0] / F[2]
    horiz = norm(ca.vertcat(F[0], F[1]) if is_symbolic(F) else np.array([F[0], F[1]]), 0.0)
    return F, cop_x, cop_y, horiz


def face_inward_distances(face, p_O) -> list:
    """Signed distances of p_O (in the face's object frame, numpy or SX) from each edge of the
    face's convex polygon, positive inside: the polygon winds counter-clockwise about the
    outward normal, so the inside is to the left of every edge."""
    V, n = face.vertices_O, face.normal_O
    E = np.roll(V, -1, axis=0) - V
    inward = np.cross(n, E) / np.linalg.norm(E, axis=1)[:, None]   # in-plane, pointing inside
    offset = np.einsum("ij,ij->i", inward, V)
    if is_symbolic(p_O):
        # One matrix product for all edges: building a node's model spends its time in
        # CasADi's per-operation overhead, and a stack's stability adds hundreds of these.
        d = ca.mtimes(ca.DM(inward), p_O) - ca.DM(offset)
        return [d[i] for i in range(len(offset))]
    return [float(v) for v in inward @ np.asarray(p_O, float) - offset]


def load_pivot(load, A_W: np.ndarray):
    """The load's pivot: the edge of its ground face farthest from the lift point, as a point
    and a unit axis oriented so that a positive rotation about it lifts A (world frame)."""
    body = load.body
    down = min(body.faces.values(), key=lambda f: float((load.R_WO @ f.normal_O)[2]))
    V = down.vertices_O @ load.R_WO.T + load.p_WO
    best = None
    for a, b in zip(V, np.roll(V, -1, axis=0)):
        e = (b - a) / np.linalg.norm(b - a)
        off = (A_W - a) - ((A_W - a) @ e) * e
        off[2] = 0.0
        dist = float(np.linalg.norm(off))
        if best is None or dist > best[0]:
            best = (dist, a, e)
    _, P, e_P = best
    if np.cross(e_P, A_W - P)[2] < 0:
        e_P = -e_P
    return P, e_P


def ground_friction(obj, default: float) -> float:
    """Coulomb coefficient of an object on the ground: its own, else the world's."""
    return obj.friction if obj.friction is not None else default


def contact_friction(problem, a: str, b: str, default: float) -> float:
    """Coulomb coefficient of a contact: the smaller of the two objects' own, else the world's."""
    own = [problem.object(n).friction for n in (a, b) if problem.object(n).friction is not None]
    return min(own) if own else default
