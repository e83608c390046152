"""The re-check's lever verifiers (``verify.VERIFIERS``): the tip in its slot, the statics at
lift-off, the stroke's end and samples, and the whole stroke as the robot follows it, from a
plan's numbers (``stroke``, ``mechanics`` on numpy inputs)."""
from __future__ import annotations

import numpy as np

from ..physics.mechanics import LeverInput, lever_statics, support_reaction
from ..physics.shared_geometry import tip_top_corners
from ..physics.stroke import Setup, end_state, robot_reach, run, samples
from .scene import Check, point_of


def in_slot(sc, a, label, design: bool = True):
    """The tip in the slot. ``design`` False (a tolerance corner): without the bite's upper
    bound, a design rule (the lift point no further from the tip than the slot is deep); a
    lever slid until its tip meets the back wall, inclined, may bite a little more, and the
    deepest corner's check is what holds it in the load."""
    lever, plane = a["lever"], a["plane"]
    slot = sc.slots.get(plane[0])
    depth = slot.depth_m if slot is not None else 0.0
    t = sc.tol
    V = sc.W(lever, sc.bodies[lever].mesh.convex_hull.vertices)
    A = point_of(sc, a["lift"])
    bite = -sc.plane_dist(a["tip"], A)
    out = [Check(f"{label}: deepest lever corner inside the lift face (m)",
                 -min(sc.plane_dist(plane, v) for v in V), "<=", depth, t.penetration_m),
           Check(f"{label}: bite of the lift point on the lever (m)", bite, ">=", 0.0,
                 t.contact_m)]
    if design:
        out.append(Check(f"{label}: bite within the slot (m)", bite, "<=",
                         depth if depth > 0 else float(a["bare_bite"]), t.contact_m))
    if depth > 0:
        z = sc.W(lever, np.array(tip_top_corners(sc.bodies[lever], a["tip"][1],
                                                 a["top"][1])))[:, 2]
        out.append(Check(f"{label}: tip under the slot's ceiling (m)", float(z.max() - A[2]),
                         "<=", 0.0, t.contact_m))
    return out


def lever_setup(sc, a):
    """The lever design of a ``lever_moment`` use, at lift-off: the statics inputs and what
    the stroke needs (``stroke.Setup``)."""
    t = sc.tol
    mech = sc.plan["mechanics"]
    lever, bottom = a["lever_face"]
    _, tip = a["tip"]
    fulc, edge_name = a["edge"]
    load = a["load"]
    Lb, Fb, Mb = sc.bodies[lever], sc.bodies[fulc], sc.bodies[load]
    top = Lb.faces[Lb.opposite_face(bottom)]
    n = sc.dirW(lever, top.normal_O)
    A = point_of(sc, a["lift"])
    P, e_P = np.array(mech["pivot_point"]), np.array(mech["pivot_axis"])
    edge = Fb.edges[edge_name]
    E0, E1 = sc.W1(fulc, edge.p0_O), sc.W1(fulc, edge.p1_O)
    e_C = (E1 - E0) / np.linalg.norm(E1 - E0)
    c0 = sc.W1(lever, Lb.faces[bottom].center_O)
    C = E0 + ((c0 - E0) @ e_C) * e_C
    H = np.array(mech["hand_point"])
    u = np.array(mech["push_direction"])
    spec = sc.plan["scene"]["objects"]
    mu = float(a.get("friction", sc.friction))
    q = LeverInput(A=A, n=n, P=P, e_P=e_P, c_M=sc.W1(load, Mb.com_O), m_M=spec[load]["mass_kg"],
                   C=C, e_C=e_C, G_L=sc.W1(lever, Lb.com_O), m_L=spec[lever]["mass_kg"], H=H,
                   u=u, mu_tip=_mu(sc, lever, load, mu), mu_fulcrum=_mu(sc, lever, fulc, mu),
                   g=sc.g, eps=t.norm_eps, mu_pivot=spec[load].get("friction", mu),
                   axis=sc.dirW(lever, np.eye(3)[Lb.long_axis]))
    base = sc.plan["design"]["objects"][fulc]["base_face"]
    tipf = Lb.faces[tip]
    setup = Setup(q=q, corners_W=sc.W(lever, Lb.mesh.convex_hull.vertices),
                  tip_top_W=sc.W(lever, np.array(tip_top_corners(Lb, tip, top.name))),
                  tip_n=sc.dirW(lever, tipf.normal_O), tip_c=sc.W1(lever, tipf.center_O),
                  load_R=sc.poses[load][0],
                  load_p=sc.poses[load][1], load_half=np.asarray(Mb.extents_m) / 2,
                  slot=sc.slots.get(load), fulcrum_base=Fb.faces[base],
                  fulcrum_R=sc.poses[fulc][0], fulcrum_p=sc.poses[fulc][1],
                  m_f=spec[fulc]["mass_kg"], G_f=sc.W1(fulc, Fb.com_O),
                  mu_ground=spec[fulc].get("friction", mu),
                  fulcrum_W=sc.W(fulc, Fb.mesh.convex_hull.vertices),
                  bottom_n=sc.dirW(lever, Lb.faces[bottom].normal_O))
    return setup, top, tip


def stroke_of(sc, a, setup=None) -> dict:
    """The whole stroke of a ``lever_moment`` use, the robot following it if the plan has
    one (``stroke.run``)."""
    setup = setup or lever_setup(sc, a)[0]
    return run(setup, robot_reach(sc.plan))


def stroke_checks(sc, a, label, st: dict, setup, nominal: bool = True) -> list:
    """The stroke's conditions. ``nominal`` False (a perturbed corner, ``verify_tolerance``):
    without the two that hold the plan's own figures — the peak force as stated, and a push
    needed to the end (a model condition: where the quasi-static push would go below zero,
    the load runs ahead of the hand and tips sooner, which the plan's forces do not state)."""
    t = sc.tol
    fmax = float(a["max_force"])
    slack = t.check_slack * fmax
    why = f" ({st['failure']})" if st["failure"] else ""
    out = [Check(f"{label}: stroke: tilt reached (rad){why}", st["tilt_reached_rad"], ">=",
                 st["tilt_needed_rad"], 1e-6)]
    if st["peak_hand_force_N"] is None:
        return out
    stated = (sc.plan["mechanics"] or {}).get("stroke")
    if stated is not None and nominal:
        out.append(Check(f"{label}: stroke: peak hand force as the plan states (N)",
                         st["peak_hand_force_N"], "==", float(stated["peak_hand_force_N"]),
                         max(t.force_agreement_rel * fmax, 1e-6)))
    out.append(Check(f"{label}: stroke: peak hand force (N)", st["peak_hand_force_N"], "<=",
                     fmax, slack))
    if nominal:
        out.append(Check(f"{label}: stroke: push needed until the load goes on by itself "
                         f"(N, least)", st["min_hand_force_N"], ">=", 0.0, slack))
    out += [
        Check(f"{label}: stroke: lever above the ground (m)", st["min_lever_height_m"], ">=",
              0.0, t.penetration_m),
        Check(f"{label}: stroke: fulcrum friction needed / available (worst)",
              st["max_fulcrum_friction_ratio"], "<=", setup.q.mu_fulcrum, t.check_slack),
        Check(f"{label}: stroke: fulcrum centre of pressure inside its base (m, worst)",
              st["min_fulcrum_cop_inside_m"], ">=", 0.0, t.check_slack),
        Check(f"{label}: stroke: fulcrum ground friction needed / available (worst)",
              st["max_fulcrum_ground_friction_ratio"], "<=", setup.mu_ground,
              t.check_slack)]
    if st["max_reach_error_m"] is not None:
        out += [Check(f"{label}: stroke: robot follows the hand point (m)",
                      st["max_reach_error_m"], "<=", 0.0, t.contact_m),
                Check(f"{label}: stroke: joint torque / nominal (worst)",
                      st["max_torque_ratio"], "<=", 1.0, 1e-3)]
    return out


def lever_moment(sc, a, label):
    t = sc.tol
    mech = sc.plan["mechanics"]
    lever, bottom = a["lever_face"]
    fulc = a["edge"][0]
    load = a["load"]
    setup, top, tip = lever_setup(sc, a)
    q = setup.q
    A, P, e_P, C, H = q.A, q.P, q.e_P, q.C, q.H
    Lb, Fb = sc.bodies[lever], sc.bodies[fulc]
    d = -sc.dirW(lever, Lb.faces[tip].normal_O)
    spec = sc.plan["scene"]["objects"]
    mu = float(a["friction"])
    s = lever_statics(q)
    fmax = float(a["max_force"])
    slack = t.check_slack * fmax
    length = float(Lb.extents_m[Lb.long_axis])
    effort_end = sc.W1(lever, top.center_O) + d * length / 2
    out = [
        Check(f"{label}: hand on the lever's top face (m)", abs(sc.plane_dist(
            [lever, top.name], H)), "<=", 0.0, t.contact_m),
        Check(f"{label}: hand inside the top face (m)", sc.inside([lever, top.name], H), ">=",
              0.0, t.contact_m),
        Check(f"{label}: hand offset from the effort end (m)", float((effort_end - H) @ d),
              ">=", float(a["min_hand_offset"]), t.contact_m),
        Check(f"{label}: pivot is the load's far bottom edge (m)", _pivot_error(sc, load, A, P,
              e_P), "<=", 0.0, t.contact_m),
        Check(f"{label}: tip force's arm about the pivot (m)", s["tau_push"], ">=", 0.01,
              t.check_slack),
        Check(f"{label}: push's arm about the fulcrum (m)", s["tau_hand"], ">=", 0.01,
              t.check_slack),
        Check(f"{label}: hand force (N)", s["hand_force"], "<=", fmax, slack),
        Check(f"{label}: hand force not negative (N)", s["hand_force"], ">=", 0.0, slack),
        Check(f"{label}: hand force as the plan states (N)", s["hand_force"], "==",
              float(mech["hand_force_N"]), max(t.force_agreement_rel * fmax, 1e-6)),
        Check(f"{label}: fulcrum normal force (N)", s["R_n"], ">=", 0.0, slack),
        Check(f"{label}: fulcrum friction needed / available", s["R_t"] / max(s["R_n"], 1e-12),
              "<=", q.mu_fulcrum, t.check_slack),
    ]
    base = sc.plan["design"]["objects"][fulc]["base_face"]
    G_f = sc.W1(fulc, Fb.com_O)
    F, cx, cy, horiz = support_reaction(s["R"], C, G_f, spec[fulc]["mass_kg"], sc.g)
    cop = np.array([cx, cy, 0.0])
    out.append(Check(f"{label}: fulcrum centre of pressure inside its base (m)",
                     sc.inside([fulc, base], cop), ">=", 0.0, t.check_slack))
    mu_g = spec[fulc].get("friction", mu)
    out.append(Check(f"{label}: fulcrum ground friction needed / available",
                     horiz / max(-F[2], 1e-12), "<=", mu_g, t.check_slack))
    st = stroke_of(sc, a, setup)
    sc.cache.setdefault("stroke", st)            # the design's lever: its first lever_moment
    return out + stroke_checks(sc, a, label, st, setup)


def lever_stroke(sc, a, label):
    setup, _, _ = lever_setup(sc, a)
    e = end_state(setup)
    t = sc.tol
    return [Check(f"{label}: lever reaches the lift point at tip-over", float(e["reaches"]),
                  "==", 1.0, 0.0),
            Check(f"{label}: lowest lever corner at tip-over (m)", e["lowest_m"], ">=",
                  float(a["clearance"]), t.penetration_m),
            Check(f"{label}: lever still bearing on the load at tip-over (m inside)",
                  e["inside_m"], ">=", 0.0, t.contact_m)]


def stroke_statics(sc, a, label):
    setup, _, _ = lever_setup(sc, a)
    t = sc.tol
    fmax = float(a["max_force"])
    slack = t.check_slack * fmax
    st = samples(setup, int(a["samples"]))
    out = [Check(f"{label}: lever reaches the load at every sample", float(all(
        x["reaches"] for x in st)), "==", 1.0, 0.0)]
    st = [x for x in st if x["reaches"]]
    if not st:
        return out
    pushed = [x for x in st if x["hand_force_N"] > 0]
    worst = lambda key, f=max, xs=st: f(x[key] for x in xs) if xs else None  # noqa: E731
    out += [Check(f"{label}: lowest lever corner at the samples (m)", worst("lowest_m", min),
                  ">=", 0.0, t.penetration_m),
            Check(f"{label}: tip force's arm about the pivot at the samples (m, least)",
                  worst("tau_push", min), ">=", 0.0, t.check_slack),
            Check(f"{label}: push's arm about the fulcrum at the samples (m, least)",
                  worst("tau_hand", min), ">=", 0.0, t.check_slack),
            Check(f"{label}: hand force at the samples (N, peak)", worst("hand_force_N"), "<=",
                  fmax, slack)]
    if setup.slot is not None:
        out.append(Check(f"{label}: deepest lever corner in the slot at the samples (m)",
                         worst("deepest_m"), "<=", setup.slot.depth_m, t.penetration_m))
    if pushed:
        out += [Check(f"{label}: fulcrum friction beyond what it has, while pushing (N)",
                      worst("fulcrum_friction_excess_N", xs=pushed), "<=", 0.0, slack),
                Check(f"{label}: fulcrum centre of pressure inside its base, while pushing "
                      f"(m)", worst("fulcrum_cop_inside_m", min, pushed), ">=", 0.0,
                      t.check_slack),
                Check(f"{label}: fulcrum ground friction beyond what it has, while pushing "
                      f"(N)", worst("ground_friction_excess_N", xs=pushed), "<=", 0.0, slack)]
    return out


def _mu(sc, a, b, default):
    own = [sc.plan["scene"]["objects"][n].get("friction") for n in (a, b)]
    own = [m for m in own if m is not None]
    return min(own) if own else default


def _pivot_error(sc, load: str, A, P, e_P) -> float:
    """How far the plan's pivot is from the load's ground edge farthest from the lift point."""
    body = sc.bodies[load]
    down = min(body.faces.values(), key=lambda f: float(sc.dirW(load, f.normal_O)[2]))
    V = sc.W(load, down.vertices_O)
    far = max(zip(V, np.roll(V, -1, axis=0)), key=lambda ab: _line_dist_xy(A, *ab))
    return float(max(_line_dist_xy(P, *far), _line_dist_xy(P + e_P, *far)))


def _line_dist_xy(p, a, b) -> float:
    e = (b - a) / np.linalg.norm(b - a)
    off = (p - a) - ((p - a) @ e) * e
    return float(np.linalg.norm(off[:2])) + abs(float(off[2]))
