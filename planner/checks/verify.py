"""The independent re-check of a finished design from its numbers alone (poses, features,
masses in the plan JSON), used after every solve and by ``smplan check``.

Nothing here reads the solver's variables or CasADi expressions: bodies are rebuilt with
trimesh from the plan's scene, features are posed with numpy, interpenetration comes from FCL,
and the lever statics are recomputed (``mechanics.lever_statics`` on numpy inputs) and compared
with the forces the plan states.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..inputs.tolerance import Tolerance
from ..physics.collision import collision_object, signed_distance
from ..physics.mechanics import LeverInput, lever_statics, support_reaction
from ..physics.shared_geometry import tip_top_corners
from ..physics.stroke import Setup, end_state, robot_reach, run, samples
from .scene import Check, Scene, edge_on_face, min_distance
from .tolerance import Perturbation, applied, friction_corners, pose_corners
from .verify_robot import verify_reachable
from .verify_structure import VERIFIERS as STRUCTURE_VERIFIERS
from .verify_structure import top_face


def _point(sc: Scene, ref: dict) -> np.ndarray:
    if ref["kind"] == "hand":
        return np.array(sc.plan["mechanics"]["hand_point"])
    lift = sc.plan["scene"]["objects"][ref["object"]]["lift"]
    return sc.W1(ref["object"], lift)


# --- one verifier per constraint template -------------------------------------------------

def _com_over_face(sc, a, label):
    o, f = a["face"]
    face = sc.bodies[o].faces[f]
    n = sc.dirW(o, face.normal_O)
    com = sc.W1(o, sc.bodies[o].com_O)
    c = sc.W1(o, face.center_O)
    foot = com + ((c - com) @ n / n[2]) * np.array([0, 0, 1.0])
    return [Check(f"{label}: support face horizontal (|n_z|)", abs(float(n[2])), ">=", 1.0,
                  sc.tol.angle_rad),
            Check(f"{label}: COM inside support face (m)", sc.inside(a["face"], foot), ">=",
                  float(a.get("margin", 0.0)), sc.tol.check_slack)]


def _point_on_face(sc, a, label):
    p = _point(sc, a["point"])
    t = sc.tol
    out = [Check(f"{label}: point on face plane (m)", abs(sc.plane_dist(a["face"], p)), "<=",
                 0.0, t.contact_m),
           Check(f"{label}: point inside face (m)", sc.inside(a["face"], p), ">=", 0.0,
                 t.contact_m)]
    if a.get("near"):
        out.append(Check(f"{label}: point near face {a['near'][1]} (m)",
                         -sc.plane_dist(a["near"], p), "<=", float(a["within"]), t.contact_m))
    return out


def _face_on_face(sc, a, label):
    fa, fb = sc.face(a["a"]), sc.face(a["b"])
    na, nb = sc.dirW(a["a"][0], fa.normal_O), sc.dirW(a["b"][0], fb.normal_O)
    out = [Check(f"{label}: normals opposite (1 + n_a.n_b)", float(1 + na @ nb), "<=", 0.0,
                 sc.tol.angle_rad)]
    for i, v in enumerate(sc.W(a["a"][0], fa.vertices_O)):
        out.append(Check(f"{label}: corner {i} on plane (m)", abs(sc.plane_dist(a["b"], v)),
                         "<=", 0.0, sc.tol.contact_m))
    out.append(Check(f"{label}: centre inside (m)", sc.inside(a["b"], sc.W1(a["a"][0],
                     fa.center_O)), ">=", 0.0, sc.tol.contact_m))
    return out


def _square_to_face(sc, a, label):
    body = sc.bodies[a["object"]]
    d = sc.dirW(a["object"], np.eye(3)[body.long_axis])
    n = sc.dirW(a["face"][0], sc.face(a["face"]).normal_O)
    return [Check(f"{label}: long axis in the face's normal plane (|sin|)",
                  abs(float(d[0] * n[1] - d[1] * n[0])), "<=", 0.0, sc.tol.angle_rad)]


def _in_slot(sc, a, label, design: bool = True):
    """The tip in the slot. ``design`` False (a tolerance corner): without the bite's upper
    bound, a design rule (the lift point no further from the tip than the slot is deep); a
    lever slid until its tip meets the back wall, inclined, may bite a little more, and the
    deepest corner's check is what holds it in the load."""
    lever, plane = a["lever"], a["plane"]
    slot = sc.slots.get(plane[0])
    depth = slot.depth_m if slot is not None else 0.0
    t = sc.tol
    V = sc.W(lever, sc.bodies[lever].mesh.convex_hull.vertices)
    A = _point(sc, a["lift"])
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


def _clear_of(sc, a, label):
    d = signed_distance(collision_object(sc.bodies[a["a"]], *sc.poses[a["a"]]),
                        collision_object(sc.bodies[a["b"]], *sc.poses[a["b"]]))
    return [Check(f"{label}: signed distance (m)", d, ">=", float(a["min"]),
                  sc.tol.penetration_m)]


def _above_ground(sc, a, label):
    z = float(sc.W(a["object"], sc.bodies[a["object"]].vertices_O)[:, 2].min())
    return [Check(f"{label}: lowest point (m)", z, ">=", 0.0, sc.tol.penetration_m)]


def _reach_band(sc, a, label):
    z = float(_point(sc, a["point"])[2])
    lo, hi = a["band"]
    return [Check(f"{label}: hand height above band floor (m)", z, ">=", lo, sc.tol.check_slack),
            Check(f"{label}: hand height below band top (m)", z, "<=", hi, sc.tol.check_slack)]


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
    A = _point(sc, a["lift"])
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
                   g=sc.g, eps=t.norm_eps)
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


def _stroke_checks(sc, a, label, st: dict, setup, nominal: bool = True) -> list:
    """The stroke's conditions. ``nominal`` False (a perturbed corner, ``_within_tolerance``):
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


def _lever_moment(sc, a, label):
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
    out += _stroke_checks(sc, a, label, st, setup)
    tol = Tolerance.from_json(sc.plan["scene"].get("tolerance"))
    if tol.active and "tolerance" not in sc.cache and not (
            sc.first_failure and not all(c.ok for c in out)):
        out += _within_tolerance(sc, a, label, tol)
    return out


def _within_tolerance(sc, a, label, tol: Tolerance) -> list:
    """The design at every corner of the tolerance box (``tolerance``): the lever laid down
    again where the corner puts it and the fulcrum, its rest pose's conditions (on the edge
    over its whole width, in the slot, above the ground, through no other body) and the whole
    stroke's, the robot re-solved along it. One check per condition, its worst over the
    corners, naming the corner; the corners' figures go to ``sc.cache["tolerance"]``."""
    lever = a["lever_face"][0]
    slot_use = next((u for u in sc.plan["design"]["constraints"]
                     if u["template"] == "in_slot" and u["args"]["lever"] == lever), None)
    worst: dict[str, tuple[Check, Perturbation]] = {}
    unseated, runs, peak = [], 0, None
    for pose in pose_corners(tol):
        p2, pose = applied(sc.plan, a, pose)
        if p2 is None:
            unseated.append(pose)
            continue
        s2 = Scene(p2)
        rest = _rest_checks(s2, a, slot_use, label)
        setup = lever_setup(s2, a)[0]
        q = setup.q
        for mu in friction_corners(tol, q.mu_tip, q.mu_fulcrum, setup.mu_ground):
            corner = replace(pose, friction=None if tol.friction is None else mu)
            s_mu = replace(setup, q=replace(q, mu_tip=mu[0], mu_fulcrum=mu[1]),
                           mu_ground=mu[2])
            st = run(s_mu, robot_reach(p2))
            runs += 1
            if st["peak_hand_force_N"] is not None and (
                    peak is None or st["peak_hand_force_N"] > peak[0]):
                peak = (st["peak_hand_force_N"], corner)
            for c in rest + _stroke_checks(s2, a, label, st, s_mu, nominal=False):
                key = c.name.split(" (", 1)[0] if "tilt reached" in c.name else c.name
                if key not in worst or _slack(c) < _slack(worst[key][0]):
                    worst[key] = (c, corner)
            if sc.first_failure and any(not c.ok for c, _ in worst.values()):
                break
        if sc.first_failure and (unseated or any(not c.ok for c, _ in worst.values())):
            break
    n = len(pose_corners(tol))
    out = [Check(f"{label}: tolerance: corners where the lever cannot rest on the moved "
                 f"fulcrum and the lift point (of {n})", float(len(unseated)), "==", 0.0, 0.0)]
    for c, corner in worst.values():
        name = c.name.replace(f"{label}: ", f"{label}: tolerance: ", 1)
        out.append(Check(f"{name} [worst: {corner.describe()}]", c.value, c.op, c.limit,
                         c.tol))
    failing = [(c, corner) for c, corner in worst.values() if not c.ok]
    sc.cache["tolerance"] = {
        "box": tol.json(), "pose_corners": n, "stroke_runs": runs,
        "ok": bool(not unseated and not failing),
        "worst_peak_hand_force_N": None if peak is None else peak[0],
        "worst_peak_at": None if peak is None else peak[1].json(),
        "unseated": [p.json() for p in unseated],
        "failures": [{"check": c.name, "value": float(c.value), "op": c.op,
                      "limit": float(c.limit), "at": corner.json(),
                      "at_text": corner.describe()} for c, corner in failing]}
    return out


def _slack(c: Check) -> float:
    """How far a check is from failing (negative: failing by that much)."""
    if c.op == "<=":
        return c.limit + c.tol - c.value
    if c.op == ">=":
        return c.value - c.limit + c.tol
    return c.tol - abs(c.value - c.limit)


def _rest_checks(sc, a, slot_use, label) -> list:
    """The rest pose's conditions at a corner: the lever's centre line crossing the fulcrum's
    edge between its ends (the lever's weight, on that line, then falls between the edge and
    the lift point: it does not roll off the edge's end), the tip in the slot (``_in_slot``),
    the lever and the fulcrum above the ground and through no other body."""
    lever, bottom = a["lever_face"]
    fulc, edge_name = a["edge"]
    Lb = sc.bodies[lever]
    edge = sc.bodies[fulc].edges[edge_name]
    e0 = sc.to_O(lever, sc.W1(fulc, edge.p0_O))
    e1 = sc.to_O(lever, sc.W1(fulc, edge.p1_O))
    face = Lb.faces[bottom]
    long_ax = Lb.long_axis
    w_ax = next(i for i in range(3) if i != long_ax and abs(face.normal_O[i]) < 0.5)
    d = e1 - e0
    over = -np.inf
    if abs(d[w_ax]) > 1e-12:
        u = (Lb.com_O[w_ax] - e0[w_ax]) / d[w_ax]     # where the centre line crosses it
        length = float(np.linalg.norm(d))
        at = e0[long_ax] + u * d[long_ax]
        over = min(u * length, (1 - u) * length,
                   Lb.extents_m[long_ax] / 2 - abs(at - Lb.com_O[long_ax]))
    t = sc.tol
    out = [Check(f"{label}: lever's centre line over the fulcrum's edge (m)",
                 float(over), ">=", 0.0, t.contact_m)]
    if slot_use is not None:
        out += _in_slot(sc, slot_use["args"], label, design=False)
    for name in (lever, fulc):
        z = float(sc.W(name, sc.bodies[name].vertices_O)[:, 2].min())
        out.append(Check(f"{label}: {name}'s lowest point (m)", z, ">=", 0.0,
                         t.penetration_m))
        mine = collision_object(sc.bodies[name], *sc.poses[name], sc.slots.get(name))
        for other in sorted(sc.poses):
            if other in (lever, fulc) and (other == name or name == fulc):
                continue
            dist = signed_distance(mine, collision_object(sc.bodies[other], *sc.poses[other],
                                                          sc.slots.get(other)))
            out.append(Check(f"{label}: {name} through {other} (signed distance, m)", dist,
                             ">=", 0.0, t.penetration_m))
    return out


def _lever_stroke(sc, a, label):
    setup, _, _ = lever_setup(sc, a)
    e = end_state(setup)
    t = sc.tol
    return [Check(f"{label}: lever reaches the lift point at tip-over", float(e["reaches"]),
                  "==", 1.0, 0.0),
            Check(f"{label}: lowest lever corner at tip-over (m)", e["lowest_m"], ">=",
                  float(a["clearance"]), t.penetration_m),
            Check(f"{label}: lever still bearing on the load at tip-over (m inside)",
                  e["inside_m"], ">=", 0.0, t.contact_m)]


def _stroke_statics(sc, a, label):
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


VERIFIERS = {"com_over_face": _com_over_face, "edge_on_face": edge_on_face,
             "point_on_face": _point_on_face, "face_on_face": _face_on_face,
             "min_distance": min_distance, "above_ground": _above_ground,
             "reach_band": _reach_band, "lever_moment": _lever_moment,
             "square_to_face": _square_to_face, "clear_of": _clear_of, "in_slot": _in_slot,
             "lever_stroke": _lever_stroke, "stroke_statics": _stroke_statics,
             "reachable": verify_reachable, **STRUCTURE_VERIFIERS}


def _global_checks(sc: Scene) -> tuple[list[Check], list[dict], float]:
    t = sc.tol
    design = sc.plan["design"]
    checks = []
    for name, o in design["objects"].items():
        if o.get("placement") == "on_ground":
            z = sc.W(name, sc.bodies[name].faces[o["base_face"]].vertices_O)[:, 2]
            checks.append(Check(f"on_ground[{name} {o['base_face']}]: base face on the ground (m)",
                                float(np.abs(z).max()), "<=", 0.0, t.contact_m))
        elif o.get("placement") == "on":
            s = o["support"]
            f, T = top_face(sc, s)
            z = sc.W(name, sc.bodies[name].faces[o["base_face"]].vertices_O)[:, 2]
            checks += [Check(f"on[{name} {o['base_face']}, {s}]: support's top horizontal (n_z)",
                             float(sc.dirW(s, f.normal_O)[2]), ">=", 1.0, t.angle_rad),
                       Check(f"on[{name} {o['base_face']}, {s}]: base face on {s}'s top (m)",
                             float(np.abs(z - T[:, 2].max()).max()), "<=", 0.0, t.contact_m)]
        zmin = float(sc.W(name, sc.bodies[name].vertices_O)[:, 2].min())
        checks.append(Check(f"ground[{name}]: lowest point (m)", zmin, ">=", 0.0,
                            t.penetration_m))
    touching = {frozenset((c["a"], c["b"])) for c in design["contacts"]}
    names = sorted(sc.poses)
    objs = {n: collision_object(sc.bodies[n], *sc.poses[n], sc.slots.get(n)) for n in names}
    collisions, clearance = [], np.inf
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            d = signed_distance(objs[a], objs[b])
            if frozenset((a, b)) in touching:
                checks.append(Check(f"contact[{a}, {b}]: gap (m)", d, "<=", 0.0, t.contact_m))
            else:
                clearance = min(clearance, d)
            checks.append(Check(f"collision[{a}, {b}]: signed distance (m)", d, ">=", 0.0,
                                t.penetration_m))
            if d < -t.penetration_m:
                collisions.append({"a": a, "b": b, "depth_m": -d})
    return checks, collisions, clearance


@dataclass(frozen=True)
class Analysis:
    """One design as the re-check saw it, handed on whole so that nothing after the search
    analyses it again: the plan it was read from (scene, design, mechanics, the robot's push
    pose; no stroke stated), its ``verification`` block, and the whole stroke of its lever as
    the robot follows it (``stroke.run``: forces, reach error and torques along it; None
    without a lever), which the written plan states and the executor's push reads."""
    plan: dict
    verification: dict
    stroke: dict | None


def analyse(plan: dict, first_failure: bool = False) -> Analysis:
    """Re-check every constraint of a plan's design, keeping what the checks computed.
    ``first_failure``: a refusal is all the caller needs (the search's), so the tolerance
    box's corners stop at the first that fails (its report then covers the corners run)."""
    sc = Scene(plan)
    sc.first_failure = first_failure
    checks, collisions, clearance = _global_checks(sc)
    for use in plan["design"]["constraints"]:
        checks.extend(VERIFIERS[use["template"]](sc, use["args"], use["label"]))
    stable = all(c.ok for c in checks if c.name.startswith(("com_over_face", "lever_moment")))
    verification = {"ok": bool(all(c.ok for c in checks)), "stable": bool(stable),
                    "min_clearance_m": None if not np.isfinite(clearance) else clearance,
                    "collisions": collisions, "checks": [c.json() for c in checks]}
    if "tolerance" in sc.cache:
        verification["tolerance"] = sc.cache["tolerance"]
    return Analysis(plan, verification, sc.cache.get("stroke"))


def verify_plan(plan: dict) -> dict:
    """Re-check every constraint of a plan's design; returns the ``verification`` block."""
    return analyse(plan).verification


def mesh_files_exist(plan: dict) -> list[str]:
    return [s["file"] for s in plan["scene"]["objects"].values()
            if s["shape"] == "mesh" and not Path(s["file"]).is_file()]
