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

from ...core.tolerances import TOL
from ...robots.kinematics import centre_of_mass, hand_point, spheres
from ...robots.reach import hand_height_range, highest_hand
from ..continuous import Residual, length_residual
from .base import Template

def _home_offset(chain) -> np.ndarray:
    """Where the hand is, in the base frame, at the home stance (numpy forward kinematics)."""
    q = [j.lower if j.braked else chain.home.get(j.name, (j.lower + j.upper) / 2)
         for j in chain.joints]
    return hand_point(chain, (0.0, 0.0, 0.0), 0.0, q)


def polytope_distance(model, obj: str, p_W):
    """A lower bound of the signed distance from p_W to a posed convex object: the largest
    distance beyond any of its hull's face planes (exact inside, never above the truth)."""
    N, o = model.problem.object(obj).body.hull_planes
    R, p = model.pose(obj)
    return ca.mmax(ca.mtimes(ca.DM(N), R.T @ (p_W - p)) - ca.DM(o))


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
        lever = args["lever"]
        pose_for_push(model, args, label, model.points[("hand", lever)],
                      model.quantities[("hand_force", lever)], model.problem.robot.name,
                      "robot")


class ReachableAlongStroke(Template):
    """The robot's poses where its part of the stroke ends (``stroke_statics`` gives the hand
    point there: where the load first needs no more push, or the tip-over), where the lever
    comes down on the fulcrum's face and the push jumps and, for a load with a slot, where
    the slot's ceiling takes over from its front edge and the push jumps again
    (``stroke_statics``), each with the push it makes there. A search device: the re-check
    follows the whole stroke with the robot itself (``stroke.robot_reach``); this makes the
    search find designs the robot can follow, instead of designs it loses in the last
    centimetres or at the jump (measured: the re-check's most common refusals once the
    stroke's statics were constraints: the hand short at the end, a torso at its limit
    under the jump). Not written into the plan."""
    NAME = "reachable_along_stroke"
    ROBOT_POSE = True
    SEARCH_ONLY = True
    ARGS = {"lever": "object", "clearance": "number"}
    OPTIONAL = {"clearance": 0.02}

    @classmethod
    def label(cls, args):
        return f"reachable_along_stroke[{args['lever']}]"

    @classmethod
    def build(cls, model, args, label):
        lever = args["lever"]
        name = model.problem.robot.name
        for where in ("end", "switch", "pivot"):
            if ("hand_" + where, lever) not in model.points:
                continue
            pose_for_push(model, args, label, model.points[("hand_" + where, lever)],
                          model.quantities[("hand_force_" + where, lever)], f"{name}.{where}",
                          "robot_" + where, clear_of_lever=False)


class HandInReach(Template):
    """The hand point where the robot's part of the stroke ends (``stroke_statics``) no lower
    than the robot can bring its hand, and at lift-off no higher, balanced, with no push
    (``robots.reach``). A search device, in the design stage before the robot's pose is
    solved: designs whose hand is out of the robot's reach are skipped there instead of
    failing the pose."""
    NAME = "hand_in_reach"
    SEARCH_ONLY = True
    ARGS = {"lever": "object"}

    @classmethod
    def label(cls, args):
        return f"hand_in_reach[{args['lever']}]"

    @classmethod
    def build(cls, model, args, label):
        chain = model.problem.robot.chain if model.problem.robot else None
        if chain is None:
            return
        lever = args["lever"]
        H = model.points[("hand_end", lever)]
        F = model.quantities[("hand_force_end", lever)]
        z = ca.if_else(F <= 0, H[2], H[2] + 1.0)    # a stroke pushed to the end: no bound
        low, _ = hand_height_range(chain)
        spare = _placement_spare(model, lever)
        tight = model.problem.tolerance.position_m > 0
        model.add(length_residual(label, "hand height where the push ends", z - spare, ">=",
                                  low, TOL.margin_m, device=tight))
        forces, heights = highest_hand(chain)
        if np.all(np.isfinite(heights)):
            # Piecewise linear in the lift-off push, as tabulated.
            F0 = ca.fmin(ca.fmax(model.quantities[("hand_force", lever)], forces[0]),
                         forces[-1])
            top = ca.SX(heights[0])
            for (fa, ha), (fb, hb) in zip(zip(forces, heights), zip(forces[1:], heights[1:])):
                top = ca.if_else(F0 > fa, ha + (hb - ha) * (F0 - fa) / (fb - fa), top)
            model.add(length_residual(label, "hand height at lift-off below the highest "
                                      "reach", model.points[("hand", lever)][2] + spare - top,
                                      "<=", 0.0, TOL.margin_m, device=tight))


def _placement_spare(model, lever: str):
    """How far the hand's height is kept from the robot's reach limits under the problem's
    tolerance (0 without one): position·|d_z|·(1 + |H - C| / |A - C|_xy), d the lever's axis,
    C the fulcrum's contact, A the lift point — the lever slid by ``position`` moves the hand
    by position·|d_z|, and the fulcrum moved by ``position`` turns the lever about A, which
    the hand beyond C feels magnified. A search device, deliberately short of the worst: on
    the 50 kg design at 2 cm / 0.05 rad this gives 2.3 cm where the corners move the hand up
    to 3.0 cm, and a spare that covered it (the hand's first-order shift about A, 2.7 cm) left
    the search without a design on seeds 0-4 where this one finds one on 0-2 (measured with
    ``smplan solve`` and ``tolerance: {}``). The re-check at the box's corners judges."""
    tol = model.problem.tolerance
    if tol.position_m <= 0:
        return 0.0
    H = model.points[("hand", lever)]
    C = model.points[("fulcrum", lever)]
    A = model.points[("lift", lever)]
    d = model.quantities[("axis", lever)]
    reach = ca.sqrt((A[0] - C[0]) ** 2 + (A[1] - C[1]) ** 2 + 1e-6)
    return tol.position_m * ca.fabs(d[2]) * (1 + ca.norm_2(H - C) / ca.fmax(reach, 0.05))


def pose_for_push(model, args, label, H, F, name: str, report: str,
                  clear_of_lever: bool = True) -> None:
    """The robot's push pose for the hand at H pushing with F along the lever's push: its
    variables (named ``name.*``), conditions and report (``model.reports[report]``). Without
    ``clear_of_lever`` its links are not kept clear of the lever (which has turned away from
    the pose the model holds, at the end of the stroke)."""
    prob = model.problem
    robot = prob.robot
    chain = robot.chain
    lever = args["lever"]
    u = model.quantities[("push", lever)]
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
        # Aimed inside by a margin, as every inequality: the re-check allows no more than
        # round-off past a joint's range (a waist 5e-5 rad under its limit was refused).
        add(Residual(label, f"joint {j.name}", v, ">=", j.lower, "rad", 0.1, TOL.margin_ratio,
                     hard=True))
        add(Residual(label, f"joint {j.name}", v, "<=", j.upper, "rad", 0.1, TOL.margin_ratio,
                     hard=True))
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
    objects = prob.in_order(set(model.poses) | {o.name for o in prob.objects if o.fixed})
    for k, (link, c, r) in enumerate(spheres(chain, base, lean, q)):
        if not link.touches_ground:
            add(length_residual(label, f"{link.name} above the ground", c[2], ">=", r))
        for obj in objects:
            if obj == lever and (link.touches_tool or not clear_of_lever):
                continue
            add(length_residual(label, f"{link.name} clear of {obj}",
                                polytope_distance(model, obj, c), ">=", r + clear))
    model.reports[report] = {
        "base": ca.vertcat(*base), "lean": lean if isinstance(lean, ca.SX) else ca.SX(lean),
        "joints": ca.vertcat(*q), "torques": ca.vertcat(*[torques[j.name]
                                                           for j in chain.joints]),
        "hand": p_hand}
