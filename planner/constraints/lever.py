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
        top = Lb.faces[Lb.opposite_face(bottom.name)]
        R_L, p_L = model.pose(lever.name)
        n = R_L @ ca.DM(top.normal_O)
        d = -(R_L @ ca.DM(Lb.faces[tip.name].normal_O))            # tip -> effort end
        length = float(Lb.extents_m[Lb.long_axis])
        lift = args["lift"]
        A_num = load.R_WO @ np.asarray(lift.p_O, float) + load.p_WO     # the load is fixed
        A = ca.DM(A_num)
        P, e_P = load_pivot(load, A_num)
        edge = fulc.body.edges[edge_f.name]
        E0 = model.point_W(fulc.name, edge.p0_O)
        e_C = (model.point_W(fulc.name, edge.p1_O) - E0) / edge.length_m
        c0 = model.point_W(lever.name, Lb.faces[bottom.name].center_O)
        C = E0 + ca.dot(c0 - E0, e_C) * e_C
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
