"""The whole lever stroke, quasi-statically (DESIGN §5 "beyond the seed").

The design constraints hold at lift-off. Here the load is turned about its pivot in small
steps up to its tip-over angle (its centre of mass over the pivot); at each step the lever,
pivoting on the fulcrum edge without sliding, is turned until it touches the load again, and
the statics of ``mechanics.lever_statics`` are solved on the new geometry. The lever touches
the load either with its top face on the slot's front edge (the lift point) or, once the load
has tilted more than the lever, with its tip's top corner on the slot's ceiling: whichever the
lever reaches first as it rises is the contact. When the lever comes down on its fulcrum's
face, it pivots from there on about that face's far corner (seed 002 Fig. 10b: the fulcrum
point shifts), up to MAX_PIVOTS times a step. The stroke stops early when the tip leaves the
slot, hits its back wall, the lever's end reaches the ground, or the lever cannot reach the
load.

Reach along the stroke: at every few steps the robot's push pose is re-solved by numeric
inverse kinematics (the wheels may roll; yaw and braked joints stay) for the hand at the
lever's new hand point, balanced under that step's force, with the joint torques it needs.

Numpy only, from a plan's numbers (``scene.Scene``): the planner writes the block it returns
into ``mechanics.stroke`` and the re-check recomputes and compares it.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..core.geometry import cross
from ..core.lm import levenberg_marquardt
from ..robots import robot_config
from ..robots.kinematics import centre_of_mass, hand_point, hand_jacobian
from .mechanics import LeverInput, face_inward_distances, lever_statics, support_reaction
from .shared_geometry import tip_over_angle

# Steps of the load's tilt from lift-off to tip-over; reach is re-solved every REACH_EVERY.
STEPS = 48
REACH_EVERY = 6
# The grid (m, rad) the stroke's robot poses are snapped to: 2^-24, about 6e-8.
IK_GRID = 2.0 ** -24
# The stroke pose search aims this far under each nominal torque (the check allows 1.0).
TORQUE_AIM = 0.97
# A step's pose search whose cost (residuals in mm, see ``_ik_function``) ends above this is
# tried again from the braked push posture.
IK_RETRY_COST = 1e-6


def rot(e: np.ndarray, a: float) -> np.ndarray:
    K = np.array([[0, -e[2], e[1]], [e[2], 0, -e[0]], [-e[1], e[0], 0]])
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * (K @ K)


def solve_turn(e, v, m, target, near: float) -> float | None:
    """The angle φ nearest ``near`` with m · Rot(e, φ) v = target, or None if there is none."""
    a = m @ v - (e @ v) * (e @ m)
    b = m @ cross(e, v)
    c = target - (e @ v) * (e @ m)
    r = float(np.hypot(a, b))
    if r < 1e-12 or abs(c) > r:
        return None
    base, half = float(np.arctan2(b, a)), float(np.arccos(np.clip(c / r, -1.0, 1.0)))
    roots = [base + half, base - half]
    roots = [near + np.remainder(x - near + np.pi, 2 * np.pi) - np.pi for x in roots]
    return float(min(roots, key=lambda x: abs(x - near)))


@dataclass
class Setup:
    """Everything of one lever design the stroke needs, at lift-off, in the world frame."""
    q: LeverInput               # the statics inputs at lift-off
    corners_W: np.ndarray       # (k, 3) the lever's hull corners
    tip_top_W: np.ndarray       # (j, 3) its tip end's top corners
    tip_n: np.ndarray           # outward normal of the tip end face
    tip_c: np.ndarray           # a point on it
    load_R: np.ndarray          # the load's pose at rest
    load_p: np.ndarray
    load_half: np.ndarray
    slot: object                # planner.inputs.slot.Slot or None
    fulcrum_base: object        # the fulcrum's base Face, pose, mass, COM (for the CoP)
    fulcrum_R: np.ndarray
    fulcrum_p: np.ndarray
    m_f: float
    G_f: np.ndarray
    mu_ground: float
    fulcrum_W: np.ndarray | None = None   # (k, 3) the fulcrum's hull corners
    bottom_n: np.ndarray | None = None    # outward normal of the lever's face on the edge
    top_W: np.ndarray | None = None       # a point of the lever's top plane (None: q.A)


def _contact(s: Setup, theta: float, phi_prev: float):
    """The lever angle and contact at load tilt θ: (φ, contact point, normal on the load,
    kind) or None when the lever cannot touch the load."""
    q = s.q
    RP = rot(q.e_P, theta)
    A = q.P + RP @ (q.A - q.P)
    cands = []
    top = q.A if s.top_W is None else s.top_W
    h = q.n @ (top - q.C)                       # the top plane's offset from the fulcrum line
    phi = solve_turn(q.e_C, q.n, A - q.C, h, phi_prev)
    if phi is not None:
        R = rot(q.e_C, phi)
        bite = float(R @ s.tip_n @ (A - (q.C + R @ (s.tip_c - q.C))))
        if bite <= 1e-9:                        # A on the lever's side of its tip end
            cands.append((phi, A, R @ q.n, "edge"))
    if s.slot is not None:
        up = RP @ s.load_R[:, 2]                # the ceiling's normal, into the load
        for X in s.tip_top_W:
            phi_c = solve_turn(q.e_C, X - q.C, up, up @ (A - q.C), phi_prev)
            if phi_c is None:
                continue
            Y = q.C + rot(q.e_C, phi_c) @ (X - q.C)
            d = float(_depth(s, theta, Y))
            if 0.0 <= d <= s.slot.depth_m:
                cands.append((phi_c, Y, up, "ceiling"))
    if not cands:
        return None
    return min(cands, key=lambda c: c[0])


# How many times the lever may come down on a face of its fulcrum within one step.
MAX_PIVOTS = 3


def _turned(R: np.ndarray, axis):
    """The lever's axis (``LeverInput.axis``) turned with it, None where there is none."""
    return None if axis is None else R @ axis


def _next_pivot(s: Setup, phi_from: float, phi_to: float | None):
    """Whether the lever, turning about its pivot line from ``phi_from`` to ``phi_to`` (None:
    on, tip up, for up to a half turn: it reaches no contact), comes
    down on a face of the fulcrum (a fulcrum corner off the pivot line would pass to the
    lever's side of its bottom face's plane). If it does: (the Setup re-based on the lever's
    pose as it lies on that face, pivoting on the line through the corner it reached parallel
    to the old pivot — a box's or a prism's far edge of that face —, the turn at which it got
    there, that pose's rotation R about the old pivot point C: X -> C + R (X - C)), else None.
    The new pivot point is the old one's foot on the new line (where the lever's centre line
    crosses it)."""
    q = s.q
    if s.fulcrum_W is None or not len(s.fulcrum_W):
        return None
    d = s.fulcrum_W - q.C
    # Corners off the pivot line, on the fulcrum's side of the bottom face where the turn
    # starts (one already on the lever's side — a lever through the fulcrum — is none it
    # comes down on).
    off = (np.linalg.norm(d - np.outer(d @ q.e_C, q.e_C), axis=1) > 1e-6) & \
        (d @ (rot(q.e_C, phi_from) @ s.bottom_n) > 1e-9)
    if not off.any():
        return None
    V = s.fulcrum_W[off]
    if phi_to is None:
        # No contact ahead: the lever turns on (tip up) until it lies on a face, if it does
        # within a half turn.
        phi_to = phi_from + np.pi
    elif float(((V - q.C) @ (rot(q.e_C, phi_to) @ s.bottom_n)).min()) >= -1e-9:
        return None
    # The first corner the bottom plane reaches past phi_from, in the direction of the turn.
    sgn = 1.0 if phi_to >= phi_from else -1.0
    best, X_best = None, None
    for X in V:
        r = solve_turn(q.e_C, s.bottom_n, X - q.C, 0.0, phi_from)
        if r is None or sgn * (r - phi_from) < -1e-12 or sgn * (r - phi_to) > 1e-12:
            continue
        if best is None or sgn * (r - best) < 0:
            best, X_best = r, X
    if best is None:
        return None
    R = rot(q.e_C, best)
    e = q.e_C
    C = X_best + ((q.C - X_best) @ e) * e
    pose = lambda X: q.C + (np.atleast_2d(X) - q.C) @ R.T            # noqa: E731
    top = q.A if s.top_W is None else s.top_W
    q2 = LeverInput(**{**q.__dict__, "C": C, "n": R @ q.n, "G_L": pose(q.G_L)[0],
                       "H": pose(q.H)[0], "axis": _turned(R, q.axis)})
    s2 = Setup(**{**s.__dict__, "q": q2, "corners_W": pose(s.corners_W),
                  "tip_top_W": pose(s.tip_top_W), "tip_n": R @ s.tip_n,
                  "tip_c": pose(s.tip_c)[0], "bottom_n": R @ s.bottom_n,
                  "top_W": pose(top)[0]})
    return s2, best, R


def _follow(s: Setup, thetas):
    """The lever along the load's tilts ``thetas`` (ascending from 0), each contact continued
    from the step before (``_contact``), the pivot moving on where the lever comes down on a
    face of its fulcrum (``_next_pivot``). Yields per tilt (theta, the setup of the pivot it
    turns about then, the contact (phi, A, n, kind) or None, the lever's motion from rest
    as (M, t): X -> M X + t — or "ground" where it went through the ground on its way down
    to a face —, the total turn); stops after the first tilt without contact.
    ``s.q.e_C`` must be oriented so that a positive turn lifts the tip."""
    phi, turned = 0.0, 0.0
    M, t = np.eye(3), np.zeros(3)          # rest -> the current pivot's base pose
    for theta in thetas:
        theta = float(theta)
        c = _contact(s, theta, phi)
        for _ in range(MAX_PIVOTS):
            moved = _next_pivot(s, phi, c[0] if c is not None else None)
            if moved is None:
                break
            # The lever came down on a face of its fulcrum on the way: it lies on it and
            # turns on about the face's far edge from there.
            C = s.q.C
            if float(moved[0].corners_W[:, 2].min()) < -1e-4:
                # On its way down to the face the lever's end went through the ground.
                yield theta, s, None, "ground", turned + moved[1]
                return
            s, phi_s, R = moved
            M, t = R @ M, C + R @ (t - C)
            turned += phi_s
            phi = 0.0
            c = _contact(s, theta, phi)
        if c is None:
            yield theta, s, None, None, turned + phi
            return
        phi = c[0]
        R = rot(s.q.e_C, phi)
        yield theta, s, c, (R @ M, s.q.C + R @ (t - s.q.C)), turned + phi


def _load_pose(s: Setup, theta: float):
    RP = rot(s.q.e_P, theta)
    return RP @ s.load_R, s.q.P + RP @ (s.load_p - s.q.P)


def _depth(s: Setup, theta: float, Y: np.ndarray):
    """How far point(s) Y (world, (3,) or (k, 3)) lie inside the lift face, the load at θ."""
    R, p = _load_pose(s, theta)
    return s.slot.depth_of((np.asarray(Y) - p) @ R, s.load_half)


def trace(s: Setup) -> tuple[list[dict], str | None, float]:
    """The stroke step by step, from lift-off to tip-over or to where it fails: per step the
    load's tilt ``theta``, the hand force ``F``, the hand point ``H``, the lever's lowest
    corner ``low``, the bite ``bite``, the statics ``st`` (``mechanics.lever_statics``), the
    contact (``A`` where, ``n`` its normal on the load, ``ceiling``: the tip's corner on the
    slot's ceiling, else the lever's top face on its front edge) and the fulcrum contact
    ``C``. Returns the steps, why the stroke stopped early (None: it did not) and the
    lever's total turn (rad)."""
    q = s.q
    theta_star = tip_over_angle(q.P, q.e_P, q.c_M)
    e_C = q.e_C * np.sign(np.cross(q.e_C, q.A - q.C)[2])      # + lifts the tip
    q = LeverInput(**{**q.__dict__, "e_C": e_C})
    s = Setup(**{**s.__dict__, "q": q})
    out, failure, turned = [], None, 0.0
    for theta, s_k, c, motion, total in _follow(s, np.linspace(0.0, theta_star, STEPS + 1)):
        turned = total
        if c is None:
            failure = ("the lever's end reaches the ground" if motion == "ground" else
                       "the lever can no longer reach the load (the tip left the slot)")
            break
        q = s_k.q
        phi, A, n, kind = c
        R = rot(q.e_C, phi)
        pose = lambda X: q.C + (np.atleast_2d(X) - q.C) @ R.T            # noqa: E731
        corners = pose(s_k.corners_W)
        low = float(corners[:, 2].min())
        if low < -1e-4:
            failure = "the lever's end reaches the ground"
            break
        if s.slot is not None and _depth(s, theta, corners).max() > s.slot.depth_m + 1e-4:
            failure = "the lever's tip hits the slot's back wall"
            break
        RP = rot(q.e_P, theta)
        H = pose(q.H)[0]
        st = lever_statics(LeverInput(**{**q.__dict__, "A": A, "n": n, "G_L": pose(q.G_L)[0],
                                         "c_M": q.P + RP @ (q.c_M - q.P), "H": H,
                                         "n_L": R @ q.n, "axis": _turned(R, q.axis)}))
        F = float(st["hand_force"])
        if not np.isfinite(F) or st["tau_push"] <= 0 or st["tau_hand"] <= 0:
            failure = "the push no longer turns the load"
            break
        bite = float(-(R @ s_k.tip_n) @ (A - pose(s_k.tip_c)[0])) if kind == "edge" else 0.0
        out.append({"theta": theta, "F": F, "H": H, "low": low, "bite": bite, "st": st,
                    "ceiling": kind == "ceiling", "C": q.C, "A": A, "n": n})
    return out, failure, turned


def run(s: Setup, reach=None) -> dict:
    """Follow the stroke. ``reach(H, u, F) -> (error_m, torque_ratio, config)`` re-solves the
    robot's pose (None: no robot). Returns the ``mechanics.stroke`` block.

    Once the hand force needed is <= 0 for the rest of the stroke, the load goes over by
    itself (the quasi-static balance no longer holds: it accelerates): the robot's part, and
    the friction and reach conditions on it, end there. A force <= 0 before that point means
    the load runs away from the hand mid-stroke (the lever's own weight lifts it) and then
    stops where it is needed again: ``min_hand_force_N`` says so, and the re-check refuses it
    (in MuJoCo such a design tipped with no push at all)."""
    q = s.q
    theta_star = tip_over_angle(q.P, q.e_P, q.c_M)
    steps, failure, turned = trace(s)          # (which orients the fulcrum axis itself)
    # The robot's part: up to the last step that needs a push.
    pushed = [k for k, x in enumerate(steps) if x["F"] > 0]
    own = steps[: pushed[-1] + 1] if pushed else steps[:1]
    out = {"tilt_needed_rad": theta_star,
           "tilt_reached_rad": steps[-1]["theta"] if steps else 0.0,
           "complete": failure is None, "failure": failure, "stroke_m": 0.0,
           "lever_turn_rad": float(turned), "initial_hand_force_N": None,
           "min_hand_force_N": None,
           "peak_hand_force_N": None, "peak_at_tilt_rad": None, "self_finishing_tilt_rad":
           steps[len(own)]["theta"] if len(own) < len(steps) else None,
           "ceiling_contact_from_tilt_rad": next((x["theta"] for x in steps if x["ceiling"]),
                                                 None),
           "min_bite_m": None, "min_lever_height_m": None, "max_fulcrum_friction_ratio": None,
           "min_fulcrum_cop_inside_m": None, "max_fulcrum_ground_friction_ratio": None,
           "max_reach_error_m": None, "max_torque_ratio": None,
           "samples": [[x["theta"], x["F"]] for x in steps]}
    if not steps:
        return out
    peak = max(own, key=lambda x: x["F"])
    worst = {"cop": np.inf, "ground": 0.0}
    for x in own:
        _fulcrum_stays(s, x["st"]["R"], worst, x["C"])
    out.update({
        "stroke_m": float(sum(np.linalg.norm(b["H"] - a["H"]) for a, b in zip(own, own[1:]))),
        "initial_hand_force_N": steps[0]["F"], "peak_hand_force_N": peak["F"],
        "min_hand_force_N": min(x["F"] for x in own),
        "peak_at_tilt_rad": peak["theta"],
        "min_bite_m": min(x["bite"] for x in steps),
        "min_lever_height_m": min(x["low"] for x in steps),
        "max_fulcrum_friction_ratio": max(float(x["st"]["R_t"] / max(x["st"]["R_n"], 1e-12))
                                          for x in own),
        "min_fulcrum_cop_inside_m": worst["cop"],
        "max_fulcrum_ground_friction_ratio": worst["ground"]})
    if reach is not None:
        errs, taus = [0.0], [0.0]
        for k, x in enumerate(own):
            if x["F"] > 0 and (k % REACH_EVERY == 0 or k == len(own) - 1):
                e, t, _ = reach(x["H"], q.u, x["F"])
                errs.append(e)
                taus.append(t)
        out["max_reach_error_m"], out["max_torque_ratio"] = max(errs), max(taus)
    return out


def samples(s: Setup, k: int) -> list[dict]:
    """The states at which ``constraints.lever.StrokeStatics`` holds its conditions, in
    numpy: every (STEPS // k)-th step of the stroke, each contact taken with the turn nearest
    0 rather than continued from the step before, about the fulcrum's far edge past where the
    lever comes down on its face (``_next_pivot``). Per sample: whether the lever reaches the
    load, its lowest corner, its deepest corner into the slot, the statics' moment arms and
    hand force and, for the fulcrum, how far friction and the centre of pressure are from
    failing (positive: failing)."""
    q = s.q
    theta_star = tip_over_angle(q.P, q.e_P, q.c_M)
    e_C = q.e_C * np.sign(np.cross(q.e_C, q.A - q.C)[2])
    q = LeverInput(**{**q.__dict__, "e_C": e_C})
    s = Setup(**{**s.__dict__, "q": q})
    every = max(1, STEPS // k)
    out = []
    for step in range(every, STEPS + 1, every):
        theta = theta_star * step / STEPS
        s_k = s
        c = _contact(s, theta, 0.0)
        moved = _next_pivot(s, 0.0, c[0] if c is not None else None)
        if moved is not None:
            # Past where the lever comes down on its fulcrum's face: about the far edge
            # (once; ``run`` follows any further ones).
            s_k = moved[0]
            c = _contact(s_k, theta, 0.0) if s_k.corners_W[:, 2].min() >= -1e-4 else None
        if c is None:
            out.append({"theta": theta, "reaches": False})
            continue
        q = s_k.q
        phi, A, n, _ = c
        R = rot(q.e_C, phi)
        pose = lambda X: q.C + (np.atleast_2d(X) - q.C) @ R.T            # noqa: E731
        corners = pose(s_k.corners_W)
        RP = rot(q.e_P, theta)
        st = lever_statics(LeverInput(**{**q.__dict__, "A": A, "n": n, "G_L": pose(q.G_L)[0],
                                         "c_M": q.P + RP @ (q.c_M - q.P), "H": pose(q.H)[0],
                                         "n_L": R @ q.n, "axis": _turned(R, q.axis)}))
        F_g, cx, cy, horiz = support_reaction(st["R"], q.C, s.G_f, s.m_f, q.g)
        cop_O = s.fulcrum_R.T @ (np.array([cx, cy, 0.0]) - s.fulcrum_p)
        out.append({
            "theta": theta, "reaches": True, "lowest_m": float(corners[:, 2].min()),
            "deepest_m": (float(_depth(s, theta, corners).max()) if s.slot is not None
                          else None),
            "tau_push": float(st["tau_push"]), "tau_hand": float(st["tau_hand"]),
            "hand_force_N": float(st["hand_force"]),
            "fulcrum_friction_excess_N": float(st["R_t"] - q.mu_fulcrum * st["R_n"]),
            "fulcrum_cop_inside_m": float(min(face_inward_distances(s.fulcrum_base, cop_O))),
            "ground_friction_excess_N": float(horiz + s.mu_ground * F_g[2])})
    return out


def _fulcrum_stays(s: Setup, R_on_lever, worst, C=None) -> None:
    F, cx, cy, horiz = support_reaction(R_on_lever, s.q.C if C is None else C, s.G_f, s.m_f,
                                        s.q.g)
    cop_O = s.fulcrum_R.T @ (np.array([cx, cy, 0.0]) - s.fulcrum_p)
    worst["cop"] = min(worst["cop"], float(min(face_inward_distances(s.fulcrum_base, cop_O))))
    worst["ground"] = max(worst["ground"], float(horiz / max(-F[2], 1e-12)))


def ready_for(plan: dict, peak_N: float) -> float:
    """The push force the robot must be ready for, given the planned pose's peak: under a
    tolerance box the worst corner's peak if larger (placed anywhere in the box, the robot
    cannot know where). The executor's push step and ``planned_force`` hold it."""
    box = (plan.get("verification") or {}).get("tolerance")
    if box and box.get("worst_peak_hand_force_N") is not None:
        return max(float(peak_N), float(box["worst_peak_hand_force_N"]))
    return float(peak_N)


def planned_force(plan: dict) -> float:
    """The force the plan tells the robot to push with: the stroke's peak, else lift-off's;
    under a tolerance box the worst corner's peak if larger (the executor's push step, and
    what ``simulate`` pushes with)."""
    mech = plan["mechanics"]
    st = mech.get("stroke") or {}
    return ready_for(plan, st.get("peak_hand_force_N") or mech["hand_force_N"])


def robot_reach(plan: dict):
    """``reach`` for ``run``: re-solve the robot's pose for the hand at a stroke step, by
    Levenberg–Marquardt from the previous step's pose over the base position, the lean and
    every joint. The arm's brakes are released to follow the stroke: a braked arm keeps the
    push's line of force through its wrist only while the body does not turn, and the body
    must turn (waist, lean) to follow the hand down. Conditions: hand on the point, balanced,
    every joint within its range and its nominal torque. The pose found is then re-checked
    in numpy (forward kinematics, a central-difference Jacobian); CasADi only searches for it.
    Returns the hand's position error (m, or the balance error as a centre-of-mass offset),
    the largest |torque| / nominal, and the configuration."""
    if not plan.get("robot") or not plan["robot"].get("base"):
        return None
    robot, chain, base0, lean0, q0 = robot_config(plan)
    balancing = chain.base.kind == "balancing"
    M, g = chain.mass_kg, plan["scene"]["gravity"]
    yaw = base0[2]
    left = np.array([-np.sin(yaw), np.cos(yaw), 0.0])
    f_ik = _ik_function(chain, balancing, float(yaw), float(g))
    state = {"z": np.array([base0[0], base0[1]] + ([lean0] if balancing else []) + list(q0),
                           float)}
    nb = 2 + balancing
    braked = np.array([False] * nb + [j.braked for j in chain.joints])
    z0_posture = state["z"].copy()

    def config(z):
        return (z[0], z[1], yaw), (z[2] if balancing else 0.0), np.asarray(z[nb:], float)

    def reach(H, u, F):
        par = np.concatenate([H, [F], u])
        def rj(z):
            r, J = f_ik(z, par)
            return np.asarray(r).ravel(), np.asarray(J)
        z = levenberg_marquardt(rj, state["z"], max_evals=400)
        if np.sum(rj(z)[0] ** 2) > IK_RETRY_COST:
            # Continued from the step before, the free arm can wander into a local minimum
            # (the lean at its limit, the hand short by millimetres): try again with the arm
            # back in its braked push posture, from which the planner's own end-of-stroke
            # pose was found, and keep the better.
            z1 = levenberg_marquardt(rj, np.where(braked, z0_posture, z), max_evals=400)
            if np.sum(rj(z1)[0] ** 2) < np.sum(rj(z)[0] ** 2):
                z = z1
        state["z"] = np.round(z / IK_GRID) * IK_GRID
        b, lean, q = config(state["z"])
        p = hand_point(chain, b, lean, q)
        err = float(np.linalg.norm(p - H))
        f = -F * np.asarray(u)
        if balancing:
            axis = np.array([b[0], b[1], chain.base.axis_height_m])
            com = centre_of_mass(chain, b, lean, q)
            mom = (np.cross(com - axis, [0, 0, -M * g]) + np.cross(p - axis, f)) @ left
            err = max(err, abs(float(mom)) / (M * g))
            err = max(err, abs(lean) - chain.base.max_lean_rad)
        err = max([err] + [max(j.lower - v, v - j.upper) for j, v in zip(chain.joints, q)])
        tau = hand_jacobian(chain, b, lean, q).T @ f
        ratio = max(abs(float(t)) / j.torque_Nm for t, j in zip(tau, chain.joints))
        return err, ratio, (b, lean, q)
    return reach


_IK_CACHE: dict = {}


def _ik_function(chain, balancing: bool, yaw: float, g: float):
    """CasADi r(z; H, F, u) and its Jacobian for ``robot_reach`` (cached per chain and yaw)."""
    key = (id(chain), balancing, round(yaw, 12), g)
    if key in _IK_CACHE:
        return _IK_CACHE[key][1]
    nj = len(chain.joints)
    z = ca.SX.sym("z", 2 + balancing + nj)
    par = ca.SX.sym("p", 7)
    H, F, u = par[0:3], par[3], par[4:7]
    lean = z[2] if balancing else 0.0
    q = [z[2 + balancing + i] for i in range(nj)]
    base = (z[0], z[1], ca.SX(yaw))
    p = hand_point(chain, base, lean, q)
    f = -F * u
    res = [(p - H) / 1e-3]
    if balancing:
        axis = ca.vertcat(z[0], z[1], chain.base.axis_height_m)
        com = centre_of_mass(chain, base, lean, q)
        left = ca.DM([-np.sin(yaw), np.cos(yaw), 0.0])
        M = chain.mass_kg
        mom = ca.dot(ca.cross(com - axis, ca.vertcat(0, 0, -M * g)) + ca.cross(p - axis, f),
                     left)
        res.append(mom / (1e-3 * M * g))
        ml = chain.base.max_lean_rad
        res += [ca.fmax(0, lean - ml) / 1e-3, ca.fmax(0, -ml - lean) / 1e-3]
    tau = ca.jacobian(p, ca.vertcat(*q)).T @ f
    for i, j in enumerate(chain.joints):
        res += [ca.fmax(0, j.lower - q[i]) / 1e-3, ca.fmax(0, q[i] - j.upper) / 1e-3,
                ca.fmax(0, ca.fabs(tau[i]) / j.torque_Nm - TORQUE_AIM) / 1e-3]
    r = ca.vertcat(*res)
    fn = ca.Function("ik", [z, par], [r, ca.jacobian(r, z)])
    _IK_CACHE[key] = (chain, fn)                 # holding the chain keeps its id unique
    return fn


def end_state(s: Setup) -> dict:
    """The design-level end of the stroke (``constraints.lever.LeverStroke``) recomputed in
    numpy: the lever turned until it touches the load at tip-over — its top face on the lift
    point (bare face) or its tip corner on the slot's ceiling (slot) — about the fulcrum
    edge, or about the far edge of the fulcrum's face if it comes down on it on the way."""
    q = s.q
    theta = tip_over_angle(q.P, q.e_P, q.c_M)
    e_C = q.e_C / np.linalg.norm(q.e_C)
    s = Setup(**{**s.__dict__, "q": LeverInput(**{**q.__dict__, "e_C": e_C})})
    A1 = q.P + rot(q.e_P, theta) @ (q.A - q.P)
    up = rot(q.e_P, theta) @ s.load_R[:, 2]

    def turn(s):
        q = s.q
        if s.slot is None:
            top = q.A if s.top_W is None else s.top_W
            return solve_turn(q.e_C, q.n, A1 - q.C, q.n @ (top - q.C), 0.0)
        return solve_turn(q.e_C, s.tip_top_W[0] - q.C, up, up @ (A1 - q.C), 0.0)
    phi = turn(s)
    moved = _next_pivot(s, 0.0, phi)
    if moved is not None:
        s = moved[0]
        phi = turn(s)
    if phi is None:
        return {"reaches": False, "lowest_m": -np.inf, "inside_m": -np.inf, "hand_z_m": -np.inf}
    q = s.q
    R = rot(q.e_C, phi)
    corners = q.C + (s.corners_W - q.C) @ R.T
    if s.slot is None:
        tip_c = q.C + R @ (s.tip_c - q.C)
        inside = float(-(R @ s.tip_n) @ (A1 - tip_c))
    else:
        d = float(_depth(s, theta, q.C + R @ (s.tip_top_W[0] - q.C)))
        inside = min(d, s.slot.depth_m - d)
    return {"reaches": True, "lowest_m": float(corners[:, 2].min()), "inside_m": inside,
            "hand_z_m": float((q.C + R @ (q.H - q.C))[2])}


def lever_turns(s: Setup, thetas) -> list[dict | None]:
    """The lever's pose along a stroke, for drawing it (``planner.viewer``): at each load
    tilt of ``thetas`` (ascending from 0, as ``run`` steps them; a plan's
    ``mechanics.stroke.samples``), the lever as ``run`` follows it (``_follow``). Per tilt
    ``{"M", "t", "turn_rad", "contact_W", "kind"}`` — the lever's motion from rest
    X -> M X + t, its total turn, the contact and its kind (``edge`` or ``ceiling``) — or
    None where the lever does not touch the load."""
    e_C = s.q.e_C * np.sign(np.cross(s.q.e_C, s.q.A - s.q.C)[2])
    s = Setup(**{**s.__dict__, "q": LeverInput(**{**s.q.__dict__, "e_C": e_C})})
    out = []
    for _, _, c, motion, total in _follow(s, thetas):
        out.append(None if c is None else {"M": motion[0], "t": motion[1], "turn_rad": total,
                                           "contact_W": c[1], "kind": c[3]})
    return out + [None] * (len(thetas) - len(out))
