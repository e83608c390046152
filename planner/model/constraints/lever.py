"""``lever_moment``: the lever's statics at lift-off (DESIGN §5) as design constraints.

The hand pushes on the lever's top face at ``hand_offset`` (a variable, at least
``min_hand_offset`` from the effort end) along ``push``. Conditions: the push can tip the load,
the hand force is within the limit, the fulcrum contact force lies in its friction cone (the
lever must not slide), and the fulcrum stays put (its centre of pressure inside its base face,
no sliding on the ground).
"""
from __future__ import annotations

import dataclasses
from collections import OrderedDict
from types import SimpleNamespace

import casadi as ca
import numpy as np

from ...core.geometry import norm
from ...core.tolerances import TOL
from ...physics.mechanics import LeverInput, contact_friction, face_inward_distances, \
    ground_friction, lever_statics, load_pivot, support_reaction
from ...physics.shared_geometry import tip_over_angle, tip_top_corners
from ...physics.stroke import STEPS, rot
from ..continuous import Residual, length_residual
from ..lever_bound import refutation, refutation_stroke
from .base import Template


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
    def refutation(cls, model, args):
        return refutation(model, args)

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
        # Sampled over the whole effort half, which the constraint allows: near the end a push
        # has the most leverage, nearer the fulcrum the hand travels less and stays higher
        # (where the robot can still follow it at the end of the stroke).
        s_h = model.new_var(f"{lever.name}.hand_offset", offset_min, length / 2)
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
                       eps=TOL.norm_eps, mu_pivot=ground_friction(load, mu))
        s = lever_statics(q)
        model.quantities[("hand_force", lever.name)] = s["hand_force"]
        model.quantities[("push", lever.name)] = u
        model.quantities[("axis", lever.name)] = d
        model.points[("fulcrum", lever.name)] = C
        model.points[("lift", lever.name)] = A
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
        mu_g = ground_friction(fulc, mu)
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
            "hand_offset_m": s_h, "tip_friction_ratio": s["tip_friction"],
        }
        model.reports["lever_const"] = {"load_weight_N": load.mass_kg * g,
                                        "max_hand_force_N": fmax, "pivot_point": P,
                                        "pivot_axis": e_P}


def _turn_roots(e, v, m, target):
    """CasADi: the two angles φ (unwrapped) with m · Rot(e, φ) v = target, and how far the
    equation is from having a solution (<= 0 when it has one): m · Rot v = a cos φ + b sin φ
    + (e·v)(e·m)."""
    a = ca.dot(m, v) - ca.dot(e, v) * ca.dot(e, m)
    b = ca.dot(m, ca.cross(e, v))
    c = target - ca.dot(e, v) * ca.dot(e, m)
    r = ca.sqrt(a ** 2 + b ** 2 + TOL.norm_eps ** 2)
    base = ca.atan2(b, a)
    half = ca.acos(ca.fmin(ca.fmax(c / r, -1.0), 1.0))
    return base + half, base - half, ca.fabs(c) - r


def _turn_to(e, v, m, target):
    """CasADi: the angle φ nearest 0 with m · Rot(e, φ) v = target (``stroke.solve_turn``),
    and how far the equation is from having a solution (<= 0 when it has one)."""
    r1, r2, miss = _turn_roots(e, v, m, target)
    wrap = lambda x: ca.atan2(ca.sin(x), ca.cos(x))              # noqa: E731
    r1, r2 = wrap(r1), wrap(r2)
    return ca.if_else(ca.fabs(r1) < ca.fabs(r2), r1, r2), miss


def _rot_sx(e, phi):
    K = ca.vertcat(ca.horzcat(0, -e[2], e[1]), ca.horzcat(e[2], 0, -e[0]),
                   ca.horzcat(-e[1], e[0], 0))
    return ca.DM.eye(3) + ca.sin(phi) * K + (1 - ca.cos(phi)) * (K @ K)


def _first_turn(e, v, m, target):
    """CasADi: the least positive angle φ with m · Rot(e, φ) v = target, or _NO_TURN."""
    r1, r2, miss = _turn_roots(e, v, m, target)
    up = lambda x: ca.fmod(ca.fmod(x, 2 * np.pi) + 2 * np.pi, 2 * np.pi)  # noqa: E731
    r1, r2 = up(r1), up(r2)
    r1 = ca.if_else(r1 > 1e-12, r1, _NO_TURN)
    r2 = ca.if_else(r2 > 1e-12, r2, _NO_TURN)
    return ca.if_else(miss <= 0, ca.fmin(r1, r2), _NO_TURN)


def _switch(e_C, C, n_b, V):
    """CasADi: where a lever on the edge (C, e_C; a positive turn lifts its tip) with its
    bottom face's outward normal ``n_b`` comes down on the fulcrum's face: the least positive
    turn at which that face's plane reaches one of the corners V (world), and the new pivot
    point, that corner's line parallel to the edge at the lever's centre line (``_NO_TURN``
    and C when none is reached)."""
    phi_s, C2 = ca.SX(_NO_TURN), C
    for X in V:
        # (a corner already on the lever's side at rest — a lever through the fulcrum —
        # is none the lever comes down on)
        r = ca.if_else(ca.dot(X - C, n_b) > 0, _first_turn(e_C, n_b, X - C, 0.0), _NO_TURN)
        first = r < phi_s
        phi_s = ca.if_else(first, r, phi_s)
        C2 = ca.if_else(first, X + ca.dot(C - X, e_C) * e_C, C2)
    return phi_s, C2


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
    def refutation(cls, model, args):
        return refutation_stroke(model, args)

    @classmethod
    def build(cls, model, args, label):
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
        e_C = e_C * ca.sign(ca.dot(ca.cross(e_C, ca.DM(A0) - C), ca.DM([0.0, 0.0, 1.0])))
        fulc = prob.object(edge_f.obj)
        # The lever at rest: its top plane (through A0), tip face, tip corner, bottom normal.
        rest = {"C": C, "n": n, "A0": ca.DM(A0), "tip_n": R_L @ ca.DM(tipf.normal_O),
                "tip_c": model.point_W(lever.name, tipf.center_O),
                "X": model.point_W(lever.name, tip_top_corners(Lb, tip.name, top.name)[0])}
        if load.slot is None:
            # A bare lift face: the lever's top face must still be under the lift point.
            turn = lambda g: _turn_to(e_C, g["n"], A1 - g["C"],        # noqa: E731
                                      ca.dot(g["n"], g["A0"] - g["C"]))
        else:
            # A slot: by tip-over the load has tilted past the lever, so its ceiling bears on
            # the lever's tip corner, which must still be inside the slot.
            slot = load.slot
            R1 = rot(e_P, theta) @ load.R_WO
            up = ca.DM(R1[:, 2])
            turn = lambda g: _turn_to(e_C, g["X"] - g["C"], up,        # noqa: E731
                                      ca.dot(up, A1 - g["C"]))
        phi1, miss1 = turn(rest)
        # Past where the lever comes down on the fulcrum's face: about that face's far edge.
        V = [model.point_W(fulc.name, v) for v in fulc.body.beside_edge(edge_f.name)]
        n_b = R_L @ ca.DM(Lb.faces[bottom.name].normal_O)
        phi_s, C2 = _switch(e_C, C, n_b, V)
        R_s = _rot_sx(e_C, phi_s)
        on = lambda X: C + R_s @ (X - C)                            # noqa: E731
        lying = {"C": C2, "n": R_s @ n, "A0": on(rest["A0"]), "tip_n": R_s @ rest["tip_n"],
                 "tip_c": on(rest["tip_c"]), "X": on(rest["X"])}
        phi2, miss2 = turn(lying)
        sw = ca.logic_and(ca.logic_or(phi1 > phi_s, miss1 > 0), phi_s < _NO_TURN)
        R2 = _rot_sx(e_C, phi2)
        R = ca.if_else(sw, R2 @ R_s, _rot_sx(e_C, phi1))
        t = ca.if_else(sw, C2 + R2 @ (C - R_s @ C - C2), C - _rot_sx(e_C, phi1) @ C)
        moved = lambda X: R @ X + t                                 # noqa: E731
        no_root = ca.if_else(sw, miss2, miss1)
        if load.slot is None:
            tip_n = R @ rest["tip_n"]
            tip_c = moved(rest["tip_c"])
            add(length_residual(label, "lift point's bite on the lever at tip-over",
                                -ca.dot(tip_n, A1 - tip_c), ">=", 0.0, TOL.margin_m))
        else:
            Y = moved(rest["X"])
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
        for i, v in enumerate(Lb.mesh.convex_hull.vertices):
            add(length_residual(label, f"lever corner {i} height at tip-over", moved(
                model.point_W(lever.name, v))[2], ">=", float(args.get("clearance", 0.02)),
                TOL.margin_m))
        phi = ca.if_else(sw, phi_s + phi2, phi1)
        model.reports["stroke_design"] = {"lever_turn_rad": phi}



# The load tilts at which ``stroke_statics`` holds the stroke's conditions: every
# (stroke.STEPS // STROKE_SAMPLES)-th step of the re-check's stroke, the tip-over included, so
# that each sample is a step the re-check computes too.
STROKE_SAMPLES = 8
# How far inside the fulcrum's base the samples aim its centre of pressure: between two
# samples it moves by up to a few millimetres (measured: a design 0.2 mm inside at every
# sample was 0.3 mm outside at a re-check step between them).
COP_MARGIN_M = 3e-3
# A candidate contact whose condition fails gets this turn (rad): never the smallest.
_NO_TURN = 10.0


def stroke_contact(g: dict, theta_in: dict, slot, half, force_ceiling=0.0, force_pivot=0.0):
    """CasADi: ``_touch`` about the fulcrum edge, or, where the lever would come down on the
    fulcrum's face before it touches the load (``_switch``, with the face's corners
    ``g["V"]`` and the lever's bottom normal ``g["n_b"]``), about that face's far edge from
    the pose in which it lies on the face (``stroke.samples``; with ``force_pivot`` 1
    wherever the face is reached at all, with -1 never: about the edge). Returns the lever's
    motion from rest (M, t: X -> M X + t), the pivot point it turns about, the contact point
    and normal, how far from any contact (<= 0 when there is one), 1 where the contact is on
    the ceiling, the ceiling's turn less the front edge's (``_touch``), the turn at which the
    lever comes down on the face less the turn about the edge to the contact (it changes sign
    there; -1 where there is no contact about the edge), and 1 where that difference is known
    (there is a contact about the edge)."""
    C, e_C = g["C"], g["e_C"]
    R1, point, normal, reach, ceiling, gap, phi1 = _touch(g, theta_in, slot, half,
                                                         force_ceiling)
    if not g.get("V"):
        return R1, C - R1 @ C, C, point, normal, reach, ceiling, gap, ca.SX(_NO_TURN), \
            ca.SX(1.0)
    phi_s, C2 = _switch(e_C, C, g["n_b"], g["V"])
    R_s = _rot_sx(e_C, phi_s)
    on = lambda X: C + R_s @ (X - C)                                # noqa: E731
    lying = dict(g, C=C2, n=R_s @ g["n"], A0=on(g["A0"]), tip_n=R_s @ g["tip_n"],
                 tip_c=on(g["tip_c"]), tip_top=[on(X) for X in g["tip_top"]])
    R2, point2, normal2, reach2, ceiling2, gap2, _ = _touch(lying, theta_in, slot, half,
                                                             force_ceiling)
    # The lever lies on the face first where its contact about the edge is farther than
    # the face, or where it has none (it turns on until it lies there).
    sw = ca.logic_and(ca.logic_and(ca.logic_or(ca.logic_or(phi1 > phi_s, reach > 0),
                                               force_pivot > 0), phi_s < _NO_TURN),
                      ca.logic_not(force_pivot < 0))
    pick = lambda a, b: ca.if_else(sw, a, b)                        # noqa: E731
    return (pick(R2 @ R_s, R1), pick(C2 + R2 @ (C - R_s @ C - C2), C - R1 @ C), pick(C2, C),
            pick(point2, point), pick(normal2, normal), pick(reach2, reach),
            pick(ceiling2, ceiling), pick(gap2, gap),
            # (no contact about the edge: the lever lies on the face, past the change)
            ca.if_else(reach <= 0, phi_s - phi1, -1.0), reach <= 0)


def _touch(g: dict, theta_in: dict, slot, half, force_ceiling=0.0):
    """CasADi: where the lever touches the load at one load tilt (``stroke._contact``, each
    turn the root nearest 0): the lever turned about the fulcrum edge by the smallest angle
    at which it meets the load again, with its top face on the lift point or, in a slot, a
    tip corner on the tilted ceiling. ``g`` holds the design's geometry (world frame: the
    contact line C, e_C oriented so that a positive turn lifts the tip, the top normal n, the
    lift point A0, the tip face's normal and centre, its top corners), ``theta_in`` the
    load's state at the tilt (the lift point A, the ceiling's normal ``up``, the load's pose
    R1, p1). With ``force_ceiling`` 1 the contact is the ceiling's, whichever is smaller;
    with -1 the front edge's (the state just before the ceiling takes over).
    Returns (rotation, contact point, contact normal, how far from any contact: <= 0 when
    there is one, 1 where the contact is on the ceiling, the ceiling's turn less the front
    edge's: it changes sign where the ceiling takes over, and the turn)."""
    C, e_C, n = g["C"], g["e_C"], g["n"]
    A = theta_in["A"]
    # Top face on the lift point, valid while the point is on the lever (not past its tip).
    phi_e, miss_e = _turn_to(e_C, n, A - C, ca.dot(n, g["A0"] - C))
    R_e = _rot_sx(e_C, phi_e)
    bite = ca.dot(R_e @ g["tip_n"], A - (C + R_e @ (g["tip_c"] - C)))
    ok_e = ca.logic_and(ca.logic_and(miss_e <= 0, bite <= 1e-9), ca.logic_not(force_ceiling > 0))
    cands = [(ca.if_else(ok_e, phi_e, _NO_TURN), A, R_e @ n, miss_e)]
    phi_c_least = ca.SX(_NO_TURN)
    if slot is not None:
        up, R1, p1 = theta_in["up"], theta_in["R1"], theta_in["p1"]
        for X in g["tip_top"]:
            phi_c, miss_c = _turn_to(e_C, X - C, up, ca.dot(up, A - C))
            Y = C + _rot_sx(e_C, phi_c) @ (X - C)
            depth = half[slot.axis] - slot.sign * (R1.T @ (Y - p1))[slot.axis]
            # Forced to the ceiling at an interpolated switch, the corner's depth is the one
            # just at the switch, not yet a condition.
            inside = ca.logic_and(depth >= 0, depth <= slot.depth_m)
            ok_c = ca.logic_and(ca.logic_and(miss_c <= 0, ca.logic_or(inside, force_ceiling > 0)),
                                ca.logic_not(force_ceiling < 0))
            cands.append((ca.if_else(ok_c, phi_c, _NO_TURN), Y, up, miss_c))
            phi_c_least = ca.fmin(phi_c_least, ca.if_else(miss_c <= 0, phi_c, _NO_TURN))
    phi, point, normal, miss = cands[0]
    ceiling = ca.SX(0.0)
    for c in cands[1:]:
        first = c[0] < phi
        phi = ca.if_else(first, c[0], phi)
        point = ca.if_else(first, c[1], point)
        normal = ca.if_else(first, c[2], normal)
        miss = ca.if_else(first, c[3], miss)
        ceiling = ca.if_else(first, 1.0, ceiling)
    # No valid candidate at all: the lever cannot reach the load (how far: the best miss,
    # and at least a millimetre, so the condition reads as failed).
    none = phi >= _NO_TURN
    least = cands[0][3]
    for c in cands[1:]:
        least = ca.fmin(least, c[3])
    reach = ca.if_else(none, ca.fmax(least, 1e-3), miss)
    phi = ca.if_else(none, 0.0, phi)
    return (_rot_sx(e_C, phi), point, normal, reach, ca.if_else(none, 0.0, ceiling),
            phi_c_least - ca.if_else(miss_e <= 0, phi_e, -_NO_TURN), phi)


# The per-sample conditions of ``stroke_statics``, in order (names for the residuals).
_SAMPLE_ROWS = ("reach", "corners", "walls", "tau_push", "tau_hand", "hand_force",
                "friction", "cop", "ground", "hand_point", "ceiling", "switch_gap",
                "pivot_gap", "pivot_gap_known", "slide")


def _sample_function(load, lever, fulc, mu_tip, mu_f, mu_g, mu_p, g_acc, fmax, n_edges,
                     n_switch):
    """The stroke's conditions at one tilt as a CasADi Function of the design's geometry and
    the load's state, built once per (load, lever, fulcrum) and called for every sample of
    every node that uses them: written out symbolically per node, the 8 samples cost ~80 ms
    of Python each (most of a lever node's model-building time, measured); called, they
    are expanded by CasADi in microseconds. Inputs: the design's geometry (see
    ``stroke_contact``, plus the lever's pose R_L, p_L, the hand point H, the push u, the
    fulcrum's pose R_f, p_f and its base face as inward-normal rows N, offsets o, the corners
    V (3 x n_switch) of its faces at the edge and the lever's bottom normal n_b), and the
    load's state at the tilt (A, up, R1, p1, RP, the load's centre of mass c_M there)."""
    sx = ca.SX.sym
    Lb, slot = lever.body, load.slot
    ins = {"C": sx("C", 3), "e_C": sx("e_C", 3), "n": sx("n", 3), "A0": sx("A0", 3),
           "tip_n": sx("tip_n", 3), "tip_c": sx("tip_c", 3), "X1": sx("X1", 3),
           "X2": sx("X2", 3), "R_L": sx("R_L", 3, 3), "p_L": sx("p_L", 3), "H": sx("H", 3),
           "u": sx("u", 3), "R_f": sx("R_f", 3, 3), "p_f": sx("p_f", 3),
           "N": sx("N", n_edges, 3), "o": sx("o", n_edges), "A": sx("A", 3),
           "up": sx("up", 3), "R1": sx("R1", 3, 3), "p1": sx("p1", 3), "c_M": sx("c_M", 3),
           "P": sx("P", 3), "e_P": sx("e_P", 3), "force_ceiling": sx("force_ceiling"),
           "V": sx("V", 3, n_switch), "n_b": sx("n_b", 3), "force_pivot": sx("force_pivot"),
           "force_slide": sx("force_slide")}
    g = dict(ins, tip_top=[ins["X1"], ins["X2"]],
             V=[ins["V"][:, j] for j in range(n_switch)])
    half = load.body.extents_m / 2
    R, t, C, A, n_c, reach, ceiling, gap, pivot_gap, gap_known = stroke_contact(
        g, ins, slot, half, ins["force_ceiling"], ins["force_pivot"])
    moved = lambda X: R @ X + t                                 # noqa: E731
    corners = [moved(ins["R_L"] @ ca.DM(v) + ins["p_L"]) for v in Lb.mesh.convex_hull.vertices]
    heights = ca.vertcat(*[Y[2] for Y in corners])
    if slot is not None:
        walls = ca.vertcat(*[half[slot.axis] - slot.sign * (ins["R1"].T @ (Y - ins["p1"]))[
            slot.axis] for Y in corners])
    else:
        walls = ca.SX(0, 1)
    G_L = ins["R_L"] @ ca.DM(Lb.com_O) + ins["p_L"]
    H_k = moved(ins["H"])
    q = LeverInput(A=A, n=n_c, P=ins["P"], e_P=ins["e_P"], c_M=ins["c_M"], m_M=load.mass_kg,
                   C=C, e_C=ins["e_C"], G_L=moved(G_L), m_L=lever.mass_kg, H=H_k, u=ins["u"],
                   mu_tip=mu_tip, mu_fulcrum=mu_f, g=g_acc, eps=TOL.norm_eps,
                   n_L=R @ ins["n"], mu_pivot=mu_p,
                   axis=R @ ins["R_L"] @ ca.DM(np.eye(3)[Lb.long_axis]),
                   slide_sign=ins["force_slide"])
    s = lever_statics(q)
    F = s["hand_force"]
    pushing = F > 0
    # Where the robot no longer pushes the condition is off: a value well inside it.
    when = lambda v, idle: ca.if_else(pushing, v, idle)         # noqa: E731
    G_f = ins["R_f"] @ ca.DM(fulc.body.com_O) + ins["p_f"]
    Fg, cop_x, cop_y, horiz = support_reaction(s["R"], C, G_f, fulc.mass_kg, g_acc)
    cop_O = ins["R_f"].T @ (ca.vertcat(cop_x, cop_y, 0) - ins["p_f"])
    cop = ca.mtimes(ins["N"], cop_O) - ins["o"]
    outs = [reach, heights, walls, s["tau_push"], s["tau_hand"], F,
            when(s["R_t"] - mu_f * s["R_n"], -fmax),
            ca.vertcat(*[when(cop[i], 1.0) for i in range(n_edges)]),
            when(horiz + mu_g * Fg[2], -fmax), H_k, ceiling, gap, pivot_gap, gap_known,
            s["slide"]]
    names = list(ins)
    return ca.Function("stroke_sample", [ins[k] for k in names], outs, names,
                       list(_SAMPLE_ROWS)), names


# The stroke's CasADi Functions, built once per load, lever and fulcrum (and their
# frictions, limits and sizes) and kept for the process's next nodes and problems: per key,
# the sample Function and its input names, the three objects (held, so that their ids, part
# of the key, are not reused by others while the entry lives) and the recorded conditions of
# each stroke written on them (``_Recorded``, by sample count, edge and rest). The least
# recently used go past SAMPLE_CACHE keys: a bench worker solves problem after problem, and
# the examples use 1-4 keys each (the prism's 4). Not ``functools.lru_cache``: it keys on
# the builder's arguments, and those (objects, CasADi expressions) are not what keys it.
SAMPLE_CACHE = 32
_SAMPLE_FUNCTIONS: OrderedDict[tuple, SimpleNamespace] = OrderedDict()


def _sample_entry(fkey: tuple, build) -> SimpleNamespace:
    """The entry of ``fkey``, built if absent, made the most recent. Each step is one dict
    operation, so solves in threads of one process cannot make it raise (a ``move_to_end``
    after another thread dropped the key would)."""
    entry = _SAMPLE_FUNCTIONS.pop(fkey, None)
    if entry is None:
        entry = build()
    _SAMPLE_FUNCTIONS[fkey] = entry
    while len(_SAMPLE_FUNCTIONS) > SAMPLE_CACHE:
        try:
            _SAMPLE_FUNCTIONS.popitem(last=False)
        except KeyError:
            break
    return entry


class _Recorded:
    """A template's conditions written once, on stand-in symbols for a node's ``design`` (a
    dict of SX or DM), as one Function of them whose common subexpressions are merged
    (``ca.cse``), then called for every node that shares them. Written per node, each of the
    stroke's samples recomputed what depends on the design alone (the lever at rest, the turn
    at which it comes down on the fulcrum's face): the 100 kg push node's design-stage
    residuals took 19 264 instructions, 13 156 so. ``write(design, rec)`` appends Residuals (their
    constraint label left empty) to ``rec.residuals`` and named expressions to
    ``rec.extras``."""

    def __init__(self, design: dict, write):
        self.names = sorted(design)
        stand = {k: ca.SX.sym(k, *design[k].shape) for k in self.names}
        rec = SimpleNamespace(residuals=[], extras={})
        write(stand, rec)
        self.residuals, self.extra_names = rec.residuals, list(rec.extras)
        outs = [ca.vertcat(*[ca.SX(r.value) for r in rec.residuals])] + \
            [ca.SX(rec.extras[k]) for k in self.extra_names]
        cuts = np.cumsum([0] + [o.numel() for o in outs]).tolist()
        merged = ca.vertsplit(ca.cse(ca.vertcat(*[ca.vec(o) for o in outs])), cuts)
        self.f = ca.Function("recorded", [stand[k] for k in self.names],
                             [ca.reshape(m, o.shape) for m, o in zip(merged, outs)])

    def replay(self, model, design: dict, label: str) -> dict:
        """Add the conditions, as expressions of this node's ``design``, to ``model``
        under ``label``; returns the named expressions."""
        out = self.f(*[design[k] for k in self.names])
        for r, v in zip(self.residuals, ca.vertsplit(out[0])):
            model.add(dataclasses.replace(r, constraint=label, value=v))
        return dict(zip(self.extra_names, out[1:]))


class StrokeStatics(Template):
    """The lever's statics at STROKE_SAMPLES tilts of the load up to its tip-over, as design
    constraints: at each, the lever turned about the fulcrum edge until it meets the load
    (``stroke_contact``) still reaches it, stays out of the ground and out of the slot's back
    wall, the push still turns the load, the hand force stays within the limit, and, where
    the robot still pushes (hand force > 0), the lever does not slide on the fulcrum and the
    fulcrum neither tips nor slides. ``stroke.run`` re-checks every step of the stroke; these
    are the conditions at a subset of its steps, so that the search finds designs that pass
    it instead of meeting the lift-off conditions and failing the re-check (measured: most
    refusals of the lever examples' designs were mid-stroke)."""
    NAME = "stroke_statics"
    LATE = True
    ARGS = dict(LeverMoment.ARGS, samples="number")
    OPTIONAL = dict(LeverMoment.OPTIONAL, samples=STROKE_SAMPLES)

    @classmethod
    def label(cls, args):
        return f"stroke_statics[{args['lever_face'].obj}]"

    @classmethod
    def build(cls, model, args, label):
        prob = model.problem
        bottom, tip, edge_f = args["lever_face"], args["tip"], args["edge"]
        lever, fulc = prob.object(bottom.obj), prob.object(edge_f.obj)
        load = prob.object(args["load"])
        Lb = lever.body
        top, n, A0, P, e_P, C, e_C = lever_geometry(model, bottom, edge_f, args["lift"])
        e_C = e_C * ca.sign(ca.dot(ca.cross(e_C, ca.DM(A0) - C), ca.DM([0.0, 0.0, 1.0])))
        c_M = load.R_WO @ load.body.com_O + load.p_WO
        theta_star = tip_over_angle(P, e_P, c_M)
        g = prob.world.gravity_mps2
        mu = float(args["friction"])
        mu_tip = contact_friction(prob, lever.name, load.name, mu)
        mu_f = contact_friction(prob, lever.name, fulc.name, mu)
        mu_g = ground_friction(fulc, mu)
        mu_p = ground_friction(load, mu)
        fmax = float(args["max_force"])
        k = int(args.get("samples", STROKE_SAMPLES))
        every = max(1, STEPS // k)
        n_edges = max(len(f.vertices_O) for f in fulc.body.faces.values())
        corners = fulc.body.beside_edge(edge_f.name)
        fkey = (id(load), id(lever.body), id(fulc.body), lever.mass_kg, fulc.mass_kg,
                mu_tip, mu_f, mu_g, mu_p, g, fmax, n_edges, len(corners))
        entry = _sample_entry(fkey, lambda: SimpleNamespace(
            function=_sample_function(load, lever, fulc, mu_tip, mu_f, mu_g, mu_p, g, fmax,
                                      n_edges, len(corners)),
            objects=(load, lever, fulc), recorded={}))
        fn, names = entry.function
        R_L, p_L = model.pose(lever.name)
        R_f, p_f = model.pose(fulc.name)
        tipf = Lb.faces[tip.name]
        X1, X2 = tip_top_corners(Lb, tip.name, top.name)[:2]
        base = fulc.body.faces[model.placements[fulc.name].face]
        Vb = base.vertices_O
        E = np.roll(Vb, -1, axis=0) - Vb
        Nb = np.cross(base.normal_O, E) / np.linalg.norm(E, axis=1)[:, None]
        ob = np.einsum("ij,ij->i", Nb, Vb)
        pad = n_edges - len(ob)               # a base with fewer edges repeats its last one
        Nb, ob = np.vstack([Nb] + [Nb[-1:]] * pad), np.concatenate([ob] + [ob[-1:]] * pad)
        design = {"C": C, "e_C": e_C, "n": n, "A0": ca.DM(A0),
                  "tip_n": R_L @ ca.DM(tipf.normal_O), "tip_c": R_L @ ca.DM(tipf.center_O) + p_L,
                  "X1": R_L @ ca.DM(X1) + p_L, "X2": R_L @ ca.DM(X2) + p_L, "R_L": R_L,
                  "p_L": p_L, "H": model.points[("hand", lever.name)],
                  "u": model.quantities[("push", lever.name)], "R_f": R_f, "p_f": p_f,
                  "N": ca.DM(Nb), "o": ca.DM(ob), "P": ca.DM(P), "e_P": ca.DM(e_P),
                  "V": ca.horzcat(*[model.point_W(fulc.name, v) for v in corners]),
                  "n_b": R_L @ ca.DM(Lb.faces[bottom.name].normal_O)}
        # Within a tolerance box the lever may lie ``position`` deeper in the slot, or
        # against its back wall, from where the stroke would push it through (a search
        # device: the re-check's corners judge).
        spare = model.problem.tolerance.position_m
        slot = load.slot

        def conditions_of(design, rec):
            force = lambda what, v, op, lim, polish=False: Residual(  # noqa: E731
                "", what, v, op, lim, "N", TOL.force_scale * fmax, TOL.margin_force_rel * fmax,
                polish)
            length = lambda what, v, op, lim, margin=TOL.margin_m, device=False: (  # noqa: E731
                length_residual("", what, v, op, lim, margin, device))
            add = rec.residuals.append
            def state_at(theta):
                """The load turned about its pivot by ``theta`` (a number or an SX)."""
                if isinstance(theta, ca.SX):
                    RP, Pd = _rot_sx(ca.DM(e_P), theta), ca.DM(P)
                else:
                    RP, Pd = ca.DM(rot(e_P, theta)), ca.DM(P)
                R1 = RP @ ca.DM(load.R_WO)
                return {"A": Pd + RP @ ca.DM(A0 - P), "up": R1[:, 2], "R1": R1,
                        "p1": Pd + RP @ ca.DM(load.p_WO - P), "c_M": Pd + RP @ ca.DM(c_M - P)}

            def sample(state, force_ceiling=0.0, force_pivot=0.0, force_slide=0.0):
                state = dict(state, force_ceiling=force_ceiling, force_pivot=force_pivot,
                             force_slide=force_slide)
                return dict(zip(_SAMPLE_ROWS, fn(*[design[k] if k in design else state[k]
                                                   for k in names])))


            def conditions(o, at):
                add(length(f"lever reaches the load {at}", o["reach"], "<=", 0.0, 0.0))
                for i in range(o["corners"].numel()):
                    add(length(f"lever corner {i} height {at}", o["corners"][i], ">=", 0.0))
                    if slot is not None:
                        add(length(f"lever corner {i} short of the slot's back wall {at}",
                                   o["walls"][i], "<=", slot.depth_m - spare, device=spare > 0))
                add(length(f"lever arm of the tip force about the pivot {at}", o["tau_push"], ">=",
                           0.0))
                add(length(f"lever arm of the push about the fulcrum {at}", o["tau_hand"], ">=",
                           0.0))
                add(force(f"hand force {at}", o["hand_force"], "<=", fmax, polish=True))
                add(force(f"fulcrum friction needed beyond mu={mu_f:g} {at} (lever slides)",
                          o["friction"], "<=", 0.0))
                for i in range(len(base.vertices_O)):
                    add(length(f"fulcrum centre of pressure inside its base, edge {i} {at}",
                               o["cop"][i], ">=", 0.0, COP_MARGIN_M))
                add(force(f"fulcrum ground friction needed beyond mu={mu_g:g} {at} (fulcrum "
                          f"slides)", o["ground"], "<=", 0.0))

            # Where the robot's part ends: where the hand force, interpolated between the
            # samples, first reaches zero (the re-check's robot pushes only while it is
            # positive), or at the tip-over if it never does.
            H_end, F_end, done, prev = None, None, None, None
            o = sample(state_at(0.0))
            thetas, gaps, pivot_gaps = [0.0], [o["switch_gap"]], [o["pivot_gap"]]
            known, slides = [o["pivot_gap_known"]], [o["slide"]]
            for step in range(every, STEPS + 1, every):
                theta = theta_star * step / STEPS
                o = sample(state_at(theta))
                thetas.append(theta)
                gaps.append(o["switch_gap"])
                pivot_gaps.append(o["pivot_gap"])
                known.append(o["pivot_gap_known"])
                slides.append(o["slide"])
                conditions(o, f"at {np.degrees(theta):.1f}° of tilt")
                F = o["hand_force"]
                H_k = o["hand_point"]
                if prev is None:
                    H_end, F_end, done = H_k, ca.fmax(F, 0.0), F <= 0
                else:
                    H_p, F_p = prev
                    t = F_p / ca.fmax(F_p - F, 1e-9)
                    cross = ca.logic_and(ca.logic_not(done), F <= 0)
                    H_end = ca.if_else(cross, H_p + t * (H_k - H_p), ca.if_else(done, H_end, H_k))
                    F_end = ca.if_else(ca.logic_or(done, cross), F_end * ca.logic_not(cross),
                                       ca.fmax(F, 0.0))
                    done = ca.logic_or(done, F <= 0)
                prev = (H_k, F)

            def crossing(gaps, known=None):
                """The tilt where ``gaps`` first turns from positive to not (interpolated
                between the samples that bracket it), whether it does, and whether that tilt is
                located: where the gap after it is ``known`` (a number, not a mark), or else
                where the gap's fall over the two samples before it, carried on, reaches zero
                before the next sample (the lever comes down on the fulcrum's face, and loses
                the load about the edge, between two samples: measured, the 100 kg example's
                design from its scan refused 3 times for a push below zero just before it,
                which no condition saw). Not otherwise: past a tip-over where the lever loses
                the load about the edge, an interpolated tilt is no switch's."""
                at, found, located = ca.SX(theta_star), ca.SX(0.0), ca.SX(0.0)
                for a in range(len(gaps) - 1):
                    g0, g1 = gaps[a], gaps[a + 1]
                    hit = ca.logic_and(ca.logic_and(g0 > 0, g1 <= 0), ca.logic_not(found))
                    t = g0 / ca.fmax(g0 - g1, 1e-12)
                    where, ok = t, (1.0 if known is None else known[a + 1])
                    if known is not None and a > 0:
                        fall = gaps[a - 1] - g0             # per sample, before the switch
                        t_on = g0 / ca.fmax(fall, 1e-12)
                        on = ca.logic_and(ca.logic_and(known[a], known[a - 1]),
                                          ca.logic_and(fall > 0, t_on <= 1.0))
                        use = ca.logic_and(ca.logic_not(known[a + 1]), on)
                        where = ca.if_else(use, t_on, t)
                        ok = ca.logic_or(known[a + 1], on)
                    at = ca.if_else(hit, thetas[a] + where * (thetas[a + 1] - thetas[a]), at)
                    found = ca.logic_or(found, hit)
                    located = ca.if_else(hit, ok, located)
                return at, found, located

            def pushed_up_to(found, before, after, where):
                """Along one contact the hand force falls, and jumps where the next takes over:
                just before a jump it is at its least. A push needed after the jump is needed up
                to it (else the load runs ahead of the hand and stops where it is needed again,
                which the re-check refuses: "push needed until the load goes on by itself").
                Measured on the pedestal example: 8 designs in a row refused so, their force a
                few newtons below zero only just before a jump; samples at fixed tilts miss
                that. Only where the jump's tilt is ``found`` between two samples where it is
                known (past a tip-over where the lever loses the load about the edge, the
                interpolated tilt is no switch's: measured, a condition there cost the 100 kg
                example 3 seeds of 18)."""
                add(force(f"push needed just before {where}, where it is needed after",
                          ca.if_else(found, ca.fmax(before["hand_force"], -after["hand_force"]),
                                     fmax), ">=", 0.0))

            # Where the lever comes down on the fulcrum's face its pivot moves to the face's far
            # edge, nearer the hand: the hand force jumps (measured: 60 -> 265 N between two
            # re-check steps of a 60 kg load on a cinder block lying flat), and falls after. The
            # conditions hold right after it too, as at the ceiling's switch below.
            theta_p, found_p, located_p = crossing(pivot_gaps, known)
            at_p = state_at(theta_p)
            o_p = sample(at_p, force_pivot=found_p)
            conditions(o_p, "where the lever comes down on the fulcrum's face")
            pushed_up_to(located_p, sample(at_p, force_pivot=-found_p), o_p,
                         "the lever comes down on the fulcrum's face")
            switches = [(found_p, o_p)]
            if slot is not None:
                # Where the slot's ceiling takes over from its front edge the contact jumps, and
                # with it the forces (measured: a hand force 95 -> 183 N and a fulcrum's centre of
                # pressure 5 mm out of its base between two samples). The conditions hold right
                # after the switch too: at the tilt where the ceiling's turn and the front edge's
                # cross (interpolated between the samples that bracket it), on the ceiling. That
                # tilt moves smoothly with the design, and no step of the re-check after it has
                # the ceiling's contact with larger forces (they fall after the jump).
                theta_s, found, _ = crossing(gaps)
                rec.extras.update({"switch_tilt_rad": theta_s, "switch_found": found,
                                   "switch_gaps": ca.vertcat(*gaps)})
                at_s = state_at(theta_s)
                o = sample(at_s, force_ceiling=found)
                conditions(o, "where the slot's ceiling takes over")
                pushed_up_to(found, sample(at_s, force_ceiling=-found), o,
                             "the slot's ceiling takes over")
                switches.append((found, o))
            # Where the lever's slide along the load turns, the tip's friction turns with it and
            # the forces jump (measured: the short plank example's fulcrum friction from 0.02 to
            # 0.61 of its normal force between two re-check steps, the most just after the turn,
            # falling after it). The conditions hold just after it too: at the tilt where the
            # slide is none (interpolated between the samples that bracket it), with the
            # friction of the slide after it; and, as at a switch, a push needed after the
            # turn is needed up to it (measured: the 100 kg example's design from its scan
            # refused 3 times for a push that fell below zero just before the turn).
            for after, seq, where in ((-1.0, slides, "turns"),
                                      (1.0, [-v for v in slides], "turns back")):
                theta_t, found_t, _ = crossing(seq)
                at_t = state_at(theta_t)
                o_t = sample(at_t, force_slide=after * found_t)
                where = f"the tip's slide on the load {where}"
                conditions(o_t, f"where {where}")
                pushed_up_to(found_t, sample(at_t, force_slide=-after * found_t), o_t, where)
            # The robot must push through the jumps too (``reachable_along_stroke``; where the
            # lever does not come down on the fulcrum's face, the pose where its push ends again).
            for where, (found, o) in zip(("pivot", "switch"), switches):
                rec.extras["hand_" + where] = ca.if_else(found, o["hand_point"], H_end)
                rec.extras["hand_force_" + where] = ca.if_else(found, ca.fmax(o["hand_force"], 0.0),
                                                             F_end)
            rec.extras["hand_end"] = H_end
            rec.extras["hand_force_end"] = F_end

        # The conditions depend on the node only through ``design``: they are written once
        # per key on stand-ins for it, into one Function whose common subexpressions are
        # merged, which every node that shares the key calls (``_Recorded``).
        skey = (k, spare, len(base.vertices_O)) + tuple(
            np.asarray(a, float).tobytes() for a in (A0, P, e_P))
        if skey not in entry.recorded:
            entry.recorded[skey] = _Recorded(design, conditions_of)
        ex = entry.recorded[skey].replay(model, design, label)
        if "switch_tilt_rad" in ex:
            model.reports["stroke_switch"] = {"tilt_rad": ex["switch_tilt_rad"],
                                              "found": ex["switch_found"],
                                              "gaps": ex["switch_gaps"]}
        for where in ("pivot", "switch", "end"):      # (no ceiling's switch without a slot)
            if "hand_" + where in ex:
                model.points[("hand_" + where, lever.name)] = ex["hand_" + where]
                model.quantities[("hand_force_" + where, lever.name)] = \
                    ex["hand_force_" + where]
