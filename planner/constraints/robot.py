"""``reachable``: the robot's push pose as variables of the push action (DESIGN §6).

Variables: the base on the ground (x, y relative to the hand point, yaw), the lean about the
wheel axis (balancing bases), and every joint that is not braked. Conditions: the hand at the
design's hand point; joints within limits; balance — the moment of gravity on every link about
the wheel axis cancels the push reaction's, with the lean within its limit; joint torques
τ = Jᵀ f for the reaction f within their nominal limits; every link sphere clear of every
object and of the ground. Solving the pose with the design (rather than after it) lets the
search reject a design the robot cannot work, and lets the explanation say so.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from ..model import Residual, length_residual
from ..robots.kinematics import centre_of_mass, frames, hand_point, spheres
from ..tolerances import TOL
from . import Template

def _home_offset(chain) -> np.ndarray:
    """Where the hand is, in the base frame, at the home stance (numpy forward kinematics)."""
    q = [j.lower if j.braked else chain.home.get(j.name, (j.lower + j.upper) / 2)
         for j in chain.joints]
    return hand_point(chain, (0.0, 0.0, 0.0), 0.0, q)


def polytope_distance(model, obj: str, p_W):
    """A lower bound of the signed distance from p_W to a posed convex object: the largest
    distance beyond any of its hull's face planes (exact inside, never above the truth)."""
    body = model.problem.object(obj).body
    R, p = model.pose(obj)
    p_O = R.T @ (p_W - p)
    hull = body.mesh.convex_hull
    n = hull.facets_normal if len(hull.facets) else hull.face_normals
    o = hull.facets_origin if len(hull.facets) else hull.triangles_center
    # Faces that are not part of a coplanar facet (single triangles) count too.
    planes = {tuple(np.round(np.r_[ni, ni @ oi], 9)) for ni, oi in zip(n, o)}
    planes |= {tuple(np.round(np.r_[ni, ni @ ci], 9))
               for ni, ci in zip(hull.face_normals, hull.triangles_center)}
    d = None
    for pl in sorted(planes):
        v = ca.dot(ca.DM(pl[:3]), p_O) - pl[3]
        d = v if d is None else ca.fmax(d, v)
    return d


_FK_CACHE: dict[int, ca.Function] = {}


def _hand_and_jacobian(chain) -> ca.Function:
    """(base, lean, q) -> (hand point, ∂hand/∂q), built once per chain: braked joints enter as
    values, so the Jacobian is taken on symbols and then evaluated at them."""
    key = id(chain)
    if key not in _FK_CACHE:
        b, lean, q = ca.SX.sym("b", 3), ca.SX.sym("lean"), ca.SX.sym("q", len(chain.joints))
        p = hand_point(chain, (b[0], b[1], b[2]), lean, [q[i] for i in range(q.numel())])
        _FK_CACHE[key] = (ca.Function("hand", [b, lean, q], [p, ca.jacobian(p, q)]), chain)
    return _FK_CACHE[key][0]


class Reachable(Template):
    NAME = "reachable"
    ROBOT_POSE = True
    ARGS = {"lever": "object", "clearance": "number"}
    OPTIONAL = {"clearance": 0.02}

    @classmethod
    def label(cls, args):
        return f"reachable[{args['lever']}]"

    @classmethod
    def build(cls, model, args, label):
        prob = model.problem
        robot = prob.robot
        chain = robot.chain
        lever = args["lever"]
        H = model.points[("hand", lever)]
        F = model.quantities[("hand_force", lever)]
        u = model.quantities[("push", lever)]
        name = robot.name
        d = model.quantities[("axis", lever)]
        # The stance is parametrized relative to the push: the yaw as a turn away from facing
        # along the lever towards its tip, the base as the hand's offset in the robot's own
        # frame. Restarts then sample near the home stance instead of anywhere in the room;
        # every stance is still reachable by the variables.
        home = _home_offset(chain)
        turn = model.new_var(f"{name}.turn", -0.6, 0.6)
        a = model.new_var(f"{name}.hand_ahead", home[0] - 0.3, home[0] + 0.3)
        b = model.new_var(f"{name}.hand_left", home[1] - 0.3, home[1] + 0.3)
        yaw = ca.atan2(-d[1], -d[0]) + turn
        base = (H[0] - ca.cos(yaw) * a + ca.sin(yaw) * b,
                H[1] - ca.sin(yaw) * a - ca.cos(yaw) * b, yaw)
        lean = 0.0
        add = model.add
        if chain.base.kind == "balancing":
            ml = chain.base.max_lean_rad
            lean = model.new_var(f"{name}.lean", -0.2, 0.2)
            add(Residual(label, "lean", lean, ">=", -ml, "rad", 0.1, TOL.margin_ratio))
            add(Residual(label, "lean", lean, "<=", ml, "rad", 0.1, TOL.margin_ratio))
        q = []
        for j in chain.joints:
            if j.braked:
                q.append(ca.SX(j.lower))
                continue
            c = chain.home.get(j.name, (j.lower + j.upper) / 2)
            v = model.new_var(f"{name}.{j.name}", max(j.lower, c - 0.3), min(j.upper, c + 0.3))
            q.append(v)
            add(Residual(label, f"joint {j.name}", v, ">=", j.lower, "rad", 0.1, hard=True))
            add(Residual(label, f"joint {j.name}", v, "<=", j.upper, "rad", 0.1, hard=True))
        p_hand, J = _hand_and_jacobian(chain)(ca.vertcat(*base), lean, ca.vertcat(*q))
        for i, axis in enumerate("xyz"):
            add(length_residual(label, f"hand off the push point ({axis})", p_hand[i] - H[i],
                                "==", 0.0))
        f = -F * u                                   # the lever pushes back on the hand
        if chain.base.kind == "balancing":
            axis_pt = ca.vertcat(base[0], base[1], chain.base.axis_height_m)
            left = ca.vertcat(-ca.sin(yaw), ca.cos(yaw), 0)     # the wheel axis
            com = centre_of_mass(chain, base, lean, q)
            g = prob.world.gravity_mps2
            M = chain.mass_kg
            # Moment about the wheel axis of gravity on the whole body and of the push
            # reaction at the hand; zero when balanced (a push down ahead of the axis needs
            # the centre of mass ahead of it too).
            moment = ca.dot(ca.cross(com - axis_pt, ca.vertcat(0, 0, -M * g)), left) + \
                ca.dot(ca.cross(p_hand - axis_pt, f), left)
            add(Residual(label, "balance: moment about the wheel axis", moment, "==", 0.0,
                         "N·m", 0.01 * M * g))
        torques = {}
        for i, j in enumerate(chain.joints):
            tau = ca.dot(J[:, i], f)
            torques[j.name] = tau
            add(Residual(label, f"torque {j.name}", tau, "<=", j.torque_Nm, "N·m",
                         0.1 * j.torque_Nm, TOL.margin_force_rel * j.torque_Nm,
                         capacity=True))
            add(Residual(label, f"torque {j.name}", tau, ">=", -j.torque_Nm, "N·m",
                         0.1 * j.torque_Nm, TOL.margin_force_rel * j.torque_Nm,
                         capacity=True))
        clear = float(args.get("clearance", 0.02))
        objects = sorted(set(model.poses) | {o.name for o in prob.objects if o.fixed})
        for k, (link, c, r) in enumerate(spheres(chain, base, lean, q)):
            if not link.touches_ground:
                add(length_residual(label, f"{link.name} above the ground", c[2], ">=", r))
            for obj in objects:
                if link.touches_tool and obj == lever:
                    continue
                add(length_residual(label, f"{link.name} clear of {obj}",
                                    polytope_distance(model, obj, c), ">=", r + clear))
        links, fixed = frames(chain, base, lean, q)
        model.reports["robot"] = {
            "base": ca.vertcat(*base), "lean": lean if isinstance(lean, ca.SX) else ca.SX(lean),
            "joints": ca.vertcat(*q), "torques": ca.vertcat(*[torques[j.name]
                                                               for j in chain.joints]),
            "hand": p_hand}
