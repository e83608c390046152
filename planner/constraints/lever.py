"""``lever_moment``: the lever's statics at lift-off (DESIGN §5) as design constraints.

The hand pushes on the lever's top face at ``hand_offset`` (a variable, at least
``min_hand_offset`` from the effort end) along ``push``. Conditions: the push can tip the load,
the hand force is within the limit, the fulcrum contact force lies in its friction cone (the
lever must not slide), and the fulcrum stays put (its centre of pressure inside its base face,
no sliding on the ground).
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from ..geometry import norm
from ..mechanics import LeverInput, face_inward_distances, lever_statics, support_reaction
from ..model import Residual, length_residual
from ..tolerances import TOL
from .clearance import tip_top_corners
from . import Template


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


def lever_geometry(model, bottom, edge_f, lift):
    """What lever_moment and lever_stroke both read off a design: the lever's top face and
    its world normal, the lift point A (the load is fixed) with the load's pivot (P, e_P),
    and the lever's contact line on the fulcrum edge (C, e_C)."""
    prob = model.problem
    lever, fulc = prob.object(bottom.obj), prob.object(edge_f.obj)
    load = prob.object(lift.obj)
    Lb = lever.body
    top = Lb.faces[Lb.opposite_face(bottom.name)]
    R_L, _ = model.pose(lever.name)
    n = R_L @ ca.DM(top.normal_O)
    A = load.R_WO @ np.asarray(lift.p_O, float) + load.p_WO
    P, e_P = load_pivot(load, A)
    edge = fulc.body.edges[edge_f.name]
    E0 = model.point_W(fulc.name, edge.p0_O)
    e_C = (model.point_W(fulc.name, edge.p1_O) - E0) / edge.length_m
    c0 = model.point_W(lever.name, Lb.faces[bottom.name].center_O)
    C = E0 + ca.dot(c0 - E0, e_C) * e_C
    return top, n, A, P, e_P, C, e_C


def contact_friction(problem, a: str, b: str, default: float) -> float:
    """Coulomb coefficient of a contact: the smaller of the two objects' own, else the world's."""
    own = [problem.object(n).friction for n in (a, b) if problem.object(n).friction is not None]
    return min(own) if own else default


class LeverMoment(Template):
    NAME = "lever_moment"
    ARGS = {"lever_face": "face", "tip": "face", "edge": "edge", "load": "object",
            "lift": "point", "max_force": "number", "friction": "number", "push": "vector",
            "min_hand_offset": "number"}
    OPTIONAL = {"push": (0.0, 0.0, -1.0), "min_hand_offset": 0.05}

    @classmethod
    def label(cls, args):
        return f"lever_moment[{args['lever_face'].obj}]"

    @classmethod
    def build(cls, model, args, label):
        prob = model.problem
        bottom, tip, edge_f = args["lever_face"], args["tip"], args["edge"]
        lever = prob.object(bottom.obj)
        fulc = prob.object(edge_f.obj)
        load = prob.object(args["load"])
        Lb = lever.body
        top, n, A_num, P, e_P, C, e_C = lever_geometry(model, bottom, edge_f, args["lift"])
        A = ca.DM(A_num)
        R_L, _ = model.pose(lever.name)
        d = -(R_L @ ca.DM(Lb.faces[tip.name].normal_O))            # tip -> effort end
        length = float(Lb.extents_m[Lb.long_axis])
        offset_min = float(args.get("min_hand_offset", 0.05))
        # Sampled near the effort end, where a push has the most leverage; the constraint allows
        # anywhere on the effort half.
        s_h = model.new_var(f"{lever.name}.hand_offset", offset_min, offset_min + 0.05 * length)
        H = model.point_W(lever.name, top.center_O) + d * (length / 2 - s_h)
        model.points[("hand", lever.name)] = H
        u = ca.DM(np.asarray(args.get("push", (0.0, 0.0, -1.0)), float))
        u = u / float(np.linalg.norm(np.array(u).ravel()))
        g = prob.world.gravity_mps2
        mu = float(args["friction"])
        q = LeverInput(A=A, n=n, P=P, e_P=e_P, c_M=load.R_WO @ load.body.com_O + load.p_WO,
                       m_M=load.mass_kg, C=C, e_C=e_C,
                       G_L=model.point_W(lever.name, Lb.com_O), m_L=lever.mass_kg, H=H, u=u,
                       mu_tip=contact_friction(prob, lever.name, load.name, mu),
                       mu_fulcrum=contact_friction(prob, lever.name, fulc.name, mu), g=g,
                       eps=TOL.norm_eps)
        s = lever_statics(q)
        model.quantities[("hand_force", lever.name)] = s["hand_force"]
        model.quantities[("push", lever.name)] = u
        model.quantities[("axis", lever.name)] = d
        fmax = float(args["max_force"])
        force = lambda what, v, op, lim, polish=False: Residual(  # noqa: E731
            label, what, v, op, lim, "N", TOL.force_scale * fmax, TOL.margin_force_rel * fmax,
            polish)
        add = model.add
        add(length_residual(label, "offset of the hand from the effort end", s_h, ">=",
                            offset_min))
        add(length_residual(label, "offset of the hand from the effort end", s_h, "<=",
                            length / 2))
        add(length_residual(label, "lever arm of the tip force about the load's pivot",
                            s["tau_push"], ">=", 0.01, TOL.margin_m))
        add(length_residual(label, "lever arm of the push about the fulcrum",
                            s["tau_hand"], ">=", 0.01, TOL.margin_m))
        add(force("hand force", s["hand_force"], "<=", fmax, polish=True))
        add(force("hand force", s["hand_force"], ">=", 0.0))
        add(force("fulcrum normal force on the lever", s["R_n"], ">=", 0.0))
        mu_f = q.mu_fulcrum
        add(force(f"fulcrum friction needed beyond mu={mu_f:g} (lever slides)",
                  s["R_t"] - mu_f * s["R_n"], "<=", 0.0))
        # The fulcrum under the contact force: centre of pressure inside its base, no sliding.
        base = model.placements[fulc.name].face
        F, cop_x, cop_y, horiz = support_reaction(s["R"], C, model.point_W(fulc.name,
                                                  fulc.body.com_O), fulc.mass_kg, g)
        R_f, p_f = model.pose(fulc.name)
        cop_O = R_f.T @ (ca.vertcat(cop_x, cop_y, 0) - p_f)
        for i, dist in enumerate(face_inward_distances(fulc.body.faces[base], cop_O)):
            add(length_residual(label, f"fulcrum centre of pressure inside its base, edge {i}",
                                dist, ">=", 0.0, TOL.margin_m))
        mu_g = fulc.friction if fulc.friction is not None else mu
        add(force(f"fulcrum ground friction needed beyond mu={mu_g:g} (fulcrum slides)",
                  horiz + mu_g * F[2], "<=", 0.0))
        angle = ca.atan2(d[2], ca.sqrt(d[0] ** 2 + d[1] ** 2))
        load_arm = ca.fabs(ca.dot(A - C, d))
        effort_arm = ca.fabs(ca.dot(H - C, d))
        model.reports["lever"] = {
            "hand_force_N": s["hand_force"], "tip_force_N": s["tip_force"],
            "tip_normal_force_N": s["N_tip"], "hand_point": H, "push_direction": u,
            "angle_rad": angle, "load_arm_m": load_arm, "effort_arm_m": effort_arm,
            "fulcrum_force_N": norm(s["R"]), "fulcrum_friction_ratio": s["R_t"] / s["R_n"],
            "hand_offset_m": s_h,
        }
        model.reports["lever_const"] = {"load_weight_N": load.mass_kg * g,
                                        "max_hand_force_N": fmax, "pivot_point": P,
                                        "pivot_axis": e_P}


def _turn_to(e, v, m, target):
    """CasADi: the angle φ nearest 0 with m · Rot(e, φ) v = target (``stroke.solve_turn``),
    and how far the equation is from having a solution (<= 0 when it has one)."""
    a = ca.dot(m, v) - ca.dot(e, v) * ca.dot(e, m)
    b = ca.dot(m, ca.cross(e, v))
    c = target - ca.dot(e, v) * ca.dot(e, m)
    r = ca.sqrt(a ** 2 + b ** 2 + TOL.norm_eps ** 2)
    base = ca.atan2(b, a)
    half = ca.acos(ca.fmin(ca.fmax(c / r, -1.0), 1.0))
    wrap = lambda x: ca.atan2(ca.sin(x), ca.cos(x))              # noqa: E731
    r1, r2 = wrap(base + half), wrap(base - half)
    return ca.if_else(ca.fabs(r1) < ca.fabs(r2), r1, r2), ca.fabs(c) - r


def _rot_sx(e, phi):
    K = ca.vertcat(ca.horzcat(0, -e[2], e[1]), ca.horzcat(e[2], 0, -e[0]),
                   ca.horzcat(-e[1], e[0], 0))
    return ca.DM.eye(3) + ca.sin(phi) * K + (1 - ca.cos(phi)) * (K @ K)


class LeverStroke(Template):
    """The end of the stroke as design constraints: with the load turned to its tip-over angle
    (its centre of mass over the pivot), the lever — turned about the fulcrum edge until it
    touches the load again — still bears on it (on a bare face: the lift point still on its
    top face; in a slot: its tip corner still inside the slot, under the tilted ceiling) and
    has no corner below the ground. Necessary conditions for the whole stroke,
    smooth in the design, so the search finds designs that can finish it; ``stroke.run``
    re-checks every step of it (and the robot following it) in verification."""
    NAME = "lever_stroke"
    LATE = True
    ARGS = {"lever_face": "face", "tip": "face", "edge": "edge", "load": "object",
            "lift": "point", "clearance": "number"}
    # The lever's clearance above the ground at tip-over: a stroke that ends with the lever
    # grazing the ground stalls in simulation (measured: a design at 0.2 mm tipped at one
    # push force and stopped short at a force 0.005 N off it).
    OPTIONAL = {"clearance": 0.02}

    @classmethod
    def label(cls, args):
        return f"lever_stroke[{args['lever_face'].obj}]"

    @classmethod
    def build(cls, model, args, label):
        from ..stroke import rot, tip_over_angle
        prob = model.problem
        bottom, tip, edge_f = args["lever_face"], args["tip"], args["edge"]
        lever, load = prob.object(bottom.obj), prob.object(args["load"])
        Lb = lever.body
        top, n, A0, P, e_P, C, e_C = lever_geometry(model, bottom, edge_f, args["lift"])
        R_L, _ = model.pose(lever.name)
        c_M = load.R_WO @ load.body.com_O + load.p_WO
        theta = tip_over_angle(P, e_P, c_M)
        A1 = ca.DM(P + rot(e_P, theta) @ (A0 - P))                 # the lift point at tip-over
        add = model.add
        tipf = Lb.faces[tip.name]
        if load.slot is None:
            # A bare lift face: the lever's top face must still be under the lift point.
            phi, no_root = _turn_to(e_C, n, A1 - C, ca.dot(n, ca.DM(A0) - C))
            R = _rot_sx(e_C, phi)
            tip_n = R @ (R_L @ ca.DM(tipf.normal_O))
            tip_c = C + R @ (model.point_W(lever.name, tipf.center_O) - C)
            add(length_residual(label, "lift point's bite on the lever at tip-over",
                                -ca.dot(tip_n, A1 - tip_c), ">=", 0.0, TOL.margin_m))
        else:
            # A slot: by tip-over the load has tilted past the lever, so its ceiling bears on
            # the lever's tip corner, which must still be inside the slot.
            slot = load.slot
            R1 = rot(e_P, theta) @ load.R_WO
            up = ca.DM(R1[:, 2])
            X = model.point_W(lever.name, tip_top_corners(Lb, tip.name, top.name)[0])
            phi, no_root = _turn_to(e_C, X - C, up, ca.dot(up, A1 - C))
            R = _rot_sx(e_C, phi)
            Y = C + R @ (X - C)
            p1 = P + rot(e_P, theta) @ (load.p_WO - P)
            Y_O = ca.DM(R1.T) @ (Y - ca.DM(p1))
            half = load.body.extents_m / 2
            depth = half[slot.axis] - slot.sign * Y_O[slot.axis]
            add(length_residual(label, "tip corner inside the slot at tip-over", depth, ">=",
                                0.0, TOL.margin_m))
            add(length_residual(label, "tip corner inside the slot at tip-over", depth, "<=",
                                slot.depth_m, TOL.margin_m))
        add(length_residual(label, "lever cannot reach the load at tip-over", no_root, "<=",
                            0.0))
        moved = lambda X: C + R @ (X - C)                           # noqa: E731
        for i, v in enumerate(Lb.mesh.convex_hull.vertices):
            add(length_residual(label, f"lever corner {i} height at tip-over", moved(
                model.point_W(lever.name, v))[2], ">=", float(args.get("clearance", 0.02)),
                TOL.margin_m))
        model.reports["stroke_design"] = {"lever_turn_rad": phi}
