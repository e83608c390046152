"""A lever design under placement error and unknown friction: the re-check at the corners of
the problem's ``tolerance`` box (issue 17).

A robot places the fulcrum and the lever to within a few centimetres and radians (seed 002:
perception noise, guarded and conformant moves, the lever let slide along the fulcrum into
the load), and friction is known to one digit. The box: the fulcrum moved up to ``position``
along the lever's heading and across it and turned up to ``yaw`` about the vertical through its
centre; the lever slid up to ``position`` along its length and turned up to ``yaw`` about the
vertical through the lift point; and each of the four friction coefficients of the lever
(tip on the load, lever on the fulcrum, fulcrum on the ground, load on the ground) anywhere in
``friction``.

At each corner the lever is laid down again (``reseat``): turned and slid as the corner says,
then tilted and lifted until its bottom face lies on the moved fulcrum's edge and its top face
touches the lift point again — the rest pose a lever finds when let go there. The robot's hand
keeps its place on the lever and its push direction. The whole stroke is then followed
(``stroke.run``, the robot re-solved along it) and every stroke condition of the re-check is
asked of it, with the conditions of the rest pose itself: the lever's centre line over the
edge, the tip in the slot (a lever slid past the slot's back wall stops at it), nothing through
the ground or another body (``verify_tolerance``).

Numpy and scipy only, from the plan's numbers, like the rest of the re-check.
"""
from __future__ import annotations

import copy
import itertools
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import least_squares

from ..core.geometry import R_to_quat, Rz
from ..inputs.tolerance import Tolerance
from ..physics.stroke import rot
from .scene import Scene

# The rest pose's solve must meet its contacts to this (m); past it the corner has no rest
# pose (the lever does not reach both the edge and the lift point).
RESEAT_TOL_M = 1e-9


@dataclass(frozen=True)
class Perturbation:
    """One corner of the box. Signs: the fulcrum moved towards the load (``along``) and to
    the heading's left (``across``), turned counter-clockwise seen from above; the lever slid
    towards its tip (deeper into the slot) and turned counter-clockwise about the lift point.
    ``friction``: (tip on load, lever on fulcrum, fulcrum on ground, load on ground), None:
    as planned."""
    fulcrum_along_m: float = 0.0
    fulcrum_across_m: float = 0.0
    fulcrum_yaw_rad: float = 0.0
    lever_slide_m: float = 0.0
    lever_yaw_rad: float = 0.0
    friction: tuple[float, float, float, float] | None = None
    to_wall: bool = False        # the slide stopped where the tip met the slot's back wall

    def json(self) -> dict:
        out = {"fulcrum_along_m": self.fulcrum_along_m,
               "fulcrum_across_m": self.fulcrum_across_m,
               "fulcrum_yaw_rad": self.fulcrum_yaw_rad, "lever_slide_m": self.lever_slide_m,
               "lever_yaw_rad": self.lever_yaw_rad}
        if self.friction is not None:
            out["friction"] = {"tip": self.friction[0], "fulcrum": self.friction[1],
                               "ground": self.friction[2], "load_ground": self.friction[3]}
        if self.to_wall:
            out["to_wall"] = True
        return out

    def describe(self) -> str:
        parts = []
        for v, what in ((self.fulcrum_along_m, "fulcrum {:+.3g} m towards the load"),
                        (self.fulcrum_across_m, "fulcrum {:+.3g} m across"),
                        (self.fulcrum_yaw_rad, "fulcrum turned {:+.3g} rad"),
                        (self.lever_slide_m, "lever slid {:+.3g} m into the slot"
                         + (" (to its back wall)" if self.to_wall else "")),
                        (self.lever_yaw_rad, "lever turned {:+.3g} rad")):
            if v:
                parts.append(what.format(v))
        if self.friction is not None:
            parts.append("friction tip {:g}, fulcrum {:g}, ground {:g}, load on ground {:g}"
                         .format(*self.friction))
        return ", ".join(parts) or "as planned"


def pose_corners(tol: Tolerance) -> list[Perturbation]:
    """The placement's corners, in a fixed order: 2^5, a dimension of zero width once."""
    p, y = tol.position_m, tol.yaw_rad
    span = lambda w: (-w, w) if w > 0 else (0.0,)                      # noqa: E731
    return [Perturbation(a, b, c, d, e)
            for a, b, c, d, e in itertools.product(span(p), span(p), span(y), span(p), span(y))]


def friction_corners(tol: Tolerance, mu_tip: float, mu_fulcrum: float, mu_ground: float,
                     mu_pivot: float) -> list[tuple[float, float, float, float]]:
    """The friction corners that decide the checks: (tip, fulcrum, ground, load on ground).
    The hand force and every contact force depend on the tip's friction alone
    (``mechanics.lever_statics``: the fulcrum's and the ground's reactions are what
    equilibrium needs, whatever their coefficients), which the checks then compare with what
    those two contacts have. The tip's friction is the tip's coefficient, or less where the
    load's ground cannot hold the pivot against it, down to the tip's coefficient held back
    (``mechanics.tip_friction``): it grows with the load's ground's coefficient, and is cut
    at plus or minus the tip's, so its least and largest are at the four corners of those
    two. The fulcrum's and its ground's coefficients take their low end only: their other
    corners can only pass where these do. Without a range: the plan's own coefficients."""
    if tol.friction is None:
        return [(mu_tip, mu_fulcrum, mu_ground, mu_pivot)]
    lo, hi = tol.friction
    if hi <= lo:
        return [(lo, lo, lo, lo)]
    return [(lo, lo, lo, lo), (hi, lo, lo, hi), (hi, lo, lo, lo), (lo, lo, lo, hi)]


def _heading(sc: Scene, a: dict) -> np.ndarray:
    """The lever's horizontal heading, from its effort end towards its tip."""
    lever, tip = a["tip"]
    d = sc.dirW(lever, sc.bodies[lever].faces[tip].normal_O).copy()
    d[2] = 0.0
    return d / np.linalg.norm(d)


def _rotvec(w: np.ndarray) -> np.ndarray:
    a = float(np.linalg.norm(w))
    return np.eye(3) if a == 0.0 else rot(w / a, a)


def reseat(sc: Scene, a: dict, pert: Perturbation):
    """The fulcrum's and the lever's poses at a corner, the lever at rest on the moved
    fulcrum's edge and against the lift point: ({name: (R, p)}, the lever's motion from its
    planned pose (M, t): X -> M X + t, the slide it made), or None if it cannot touch both.
    A lever slid into the load stops where its tip meets the slot's back wall (the bare face,
    without a slot): the robot lets it slide into the load (seed 002), and it goes no further,
    so a slide past that is the slide to the wall."""
    lever, bottom = a["lever_face"]
    fulc, edge_name = a["edge"]
    Lb, Fb = sc.bodies[lever], sc.bodies[fulc]
    A = _lift_point(sc, a)
    h = _heading(sc, a)
    left = np.array([-h[1], h[0], 0.0])
    R_F, p_F = sc.poses[fulc]
    R_F2 = Rz(pert.fulcrum_yaw_rad) @ R_F
    p_F2 = p_F + pert.fulcrum_along_m * h + pert.fulcrum_across_m * left
    edge = Fb.edges[edge_name]
    E = np.array([p_F2 + R_F2 @ edge.p0_O, p_F2 + R_F2 @ edge.p1_O])
    R_L, p_L = sc.poses[lever]
    Ry_ = Rz(pert.lever_yaw_rad)
    R1, p1_turned = Ry_ @ R_L, A + Ry_ @ (p_L - A)
    tip_dir = R1 @ Lb.faces[a["tip"][1]].normal_O
    top = Lb.faces[Lb.opposite_face(bottom)]
    bot = Lb.faces[bottom]
    keep = [i for i in range(3) if abs(top.normal_O[i]) < 0.5]

    def seat(slide: float):
        p1 = p1_turned + slide * tip_dir
        A_L = R1.T @ (A - p1)              # where the lift point must stay on the lever

        def pose(z):
            return _rotvec(np.array([z[0], z[1], 0.0])) @ R1, p1 + z[2:5]

        def res(z):
            R, p = pose(z)
            a_L = R.T @ (A - p)
            out = [(a_L - top.center_O) @ top.normal_O]
            out += [(R.T @ (X - p) - bot.center_O) @ bot.normal_O for X in E]
            out += [a_L[i] - A_L[i] for i in keep]
            return np.array(out)
        sol = least_squares(res, np.zeros(5), method="lm", xtol=1e-15, ftol=1e-15,
                            gtol=1e-15)
        if float(np.abs(res(sol.x)).max()) > RESEAT_TOL_M:
            return None
        return pose(sol.x)

    slide = pert.lever_slide_m
    seated = seat(slide)
    wall = _back_wall(sc, a)
    if seated is not None and slide > 0 and wall is not None:
        d1 = wall(*seated)
        if d1 > 0:
            # Past the wall: the slide to it, by the secant on depth against slide (nearly
            # linear: the lever's tip moves along its length).
            s0, d0 = 0.0, wall(*(seat(0.0) or seated))
            s1 = 0.0 if d0 >= 0 else slide       # against the wall already as planned
            for _ in range(6 if d0 < 0 else 0):
                s_new = s0 - d0 * (s1 - s0) / (d1 - d0)
                nxt = seat(s_new)
                if nxt is None:
                    break
                s0, d0, s1, d1 = s1, d1, s_new, wall(*nxt)
                if abs(d1) < 1e-9 or abs(d1 - d0) < 1e-15:
                    break
            slide = max(0.0, min(slide, s1))
            seated = seat(slide)
    if seated is None:
        return None
    R, p = seated
    M = R @ R_L.T
    return {fulc: (R_F2, p_F2), lever: (R, p)}, (M, p - M @ p_L), slide


def _back_wall(sc: Scene, a: dict):
    """f(R, p) for the lever at pose (R, p): how far its deepest hull corner lies past the
    slot's back wall (past the lift face itself, without a slot), positive past it; None if
    the design has no ``in_slot`` use for the lever."""
    lever = a["lever_face"][0]
    use = next((u["args"] for u in sc.plan["design"]["constraints"]
                if u["template"] == "in_slot" and u["args"]["lever"] == lever), None)
    if use is None:
        return None
    load, face = use["plane"]
    slot = sc.slots.get(load)
    depth = slot.depth_m if slot is not None else 0.0
    V = sc.bodies[lever].mesh.convex_hull.vertices
    f = sc.bodies[load].faces[face]
    R_M, p_M = sc.poses[load]

    def past(R, p):
        X_M = (V @ R.T + p - p_M) @ R_M               # corners in the load's frame
        return float(-((X_M - f.center_O) @ f.normal_O).min() - depth)
    return past


def _lift_point(sc: Scene, a: dict) -> np.ndarray:
    lift = sc.plan["scene"]["objects"][a["load"]]["lift"]
    return sc.W1(a["load"], lift)


def perturbed_plan(plan: dict, a: dict, pert: Perturbation) -> dict | None:
    """The plan with the fulcrum and the lever where a corner puts them (``reseat``) and the
    robot's hand at the same place on the lever; None if the lever cannot rest there."""
    return applied(Scene(plan), a, pert)[0]


def _with_poses(plan: dict, a: dict, seated) -> dict:
    poses, (M, t), _ = seated
    out = copy.deepcopy(plan)
    for name, (R, p) in poses.items():
        o = out["design"]["objects"][name]
        o["position"] = [float(v) for v in p]
        o["quaternion_wxyz"] = [float(v) for v in R_to_quat(R)]
    mech = out["mechanics"]
    mech["hand_point"] = [float(v) for v in M @ np.asarray(mech["hand_point"]) + t]
    mech.pop("stroke", None)                 # the planned stroke's figures are not this one's
    return out


def applied(sc: Scene, a: dict, pert: Perturbation) -> tuple[dict | None, Perturbation]:
    """``perturbed_plan`` of the plan's scene ``sc`` and the perturbation as made: its slide
    the one to the slot's back wall where the corner's would go through it (``reseat``)."""
    seated = reseat(sc, a, pert)
    if seated is None:
        return None, pert
    slide = seated[2]
    made = pert if slide == pert.lever_slide_m else replace(pert, lever_slide_m=slide,
                                                           to_wall=True)
    return _with_poses(sc.plan, a, seated), made
