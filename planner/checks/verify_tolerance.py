"""The lever design at every corner of the problem's tolerance box, as re-check conditions
(``analyse`` adds them to the lever's): the box's corners and the lever laid down again there
are ``tolerance``'s; here, what is asked at each and how the worst is reported."""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..inputs.tolerance import Tolerance
from ..physics.collision import collision_object, signed_distance
from ..physics.stroke import robot_reach, run
from .scene import Check, Scene
from .tolerance import Perturbation, applied, friction_corners, pose_corners
from .verify_lever import in_slot, lever_setup, stroke_checks


def within_tolerance(sc, a, label, tol: Tolerance, first_failure: bool = False) -> list:
    """The design at every corner of the tolerance box (``tolerance``): the lever laid down
    again where the corner puts it and the fulcrum, its rest pose's conditions
    (``_rest_checks``) and the whole stroke's, the robot re-solved along it. One check per
    condition, its worst over the corners, naming the corner; the corners' figures go to
    ``sc.cache["tolerance"]``. ``first_failure``: stop at the first corner that fails."""
    lever = a["lever_face"][0]
    slot_use = next((u for u in sc.plan["design"]["constraints"]
                     if u["template"] == "in_slot" and u["args"]["lever"] == lever), None)
    worst: dict[str, tuple[Check, Perturbation]] = {}
    unseated, runs, peak = [], 0, None
    poses = pose_corners(tol)
    for pose in poses:
        p2, pose = applied(sc, a, pose)
        if p2 is None:
            unseated.append(pose)
            continue
        s2 = Scene(p2)
        rest = _rest_checks(s2, a, slot_use, label)
        setup = lever_setup(s2, a)[0]
        q = setup.q
        for mu in friction_corners(tol, q.mu_tip, q.mu_fulcrum, setup.mu_ground, q.mu_pivot):
            corner = replace(pose, friction=None if tol.friction is None else mu)
            s_mu = replace(setup, q=replace(q, mu_tip=mu[0], mu_fulcrum=mu[1], mu_pivot=mu[3]),
                           mu_ground=mu[2])
            st = run(s_mu, robot_reach(p2))
            runs += 1
            if st["peak_hand_force_N"] is not None and (
                    peak is None or st["peak_hand_force_N"] > peak[0]):
                peak = (st["peak_hand_force_N"], corner)
            for c in rest + stroke_checks(s2, a, label, st, s_mu, nominal=False):
                key = c.name.split(" (", 1)[0] if "tilt reached" in c.name else c.name
                if key not in worst or _slack(c) < _slack(worst[key][0]):
                    worst[key] = (c, corner)
            if first_failure and any(not c.ok for c, _ in worst.values()):
                break
        if first_failure and (unseated or any(not c.ok for c, _ in worst.values())):
            break
    n = len(poses)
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
    the lift point: it does not roll off the edge's end), the tip in the slot (``in_slot``),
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
    over = -1.0                  # an edge along the lever: it lies on it, not across (m, JSON)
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
        out += in_slot(sc, slot_use["args"], label, design=False)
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
