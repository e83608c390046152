"""The independent re-check of a finished design from its numbers alone (poses, features,
masses in the plan JSON), used after every solve and by ``smplan check``.

Nothing here reads the solver's variables or CasADi expressions: bodies are rebuilt with
trimesh from the plan's scene, features are posed with numpy, interpenetration comes from FCL,
and the lever statics are recomputed (``mechanics.lever_statics`` on numpy inputs) and compared
with the forces the plan states.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..inputs.tolerance import Tolerance
from ..physics.collision import collision_object, signed_distance
from .scene import Check, Scene, edge_on_face, min_distance, point_of
from .verify_lever import in_slot, lever_moment, lever_stroke, stroke_statics
from .verify_lever import lever_setup, stroke_of  # noqa: F401  (their readers import them here)
from .verify_robot import verify_reachable
from .verify_tolerance import within_tolerance
from .verify_structure import VERIFIERS as STRUCTURE_VERIFIERS
from .verify_structure import top_face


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
    p = point_of(sc, a["point"])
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


def _clear_of(sc, a, label):
    d = signed_distance(collision_object(sc.bodies[a["a"]], *sc.poses[a["a"]]),
                        collision_object(sc.bodies[a["b"]], *sc.poses[a["b"]]))
    return [Check(f"{label}: signed distance (m)", d, ">=", float(a["min"]),
                  sc.tol.penetration_m)]


def _above_ground(sc, a, label):
    z = float(sc.W(a["object"], sc.bodies[a["object"]].vertices_O)[:, 2].min())
    return [Check(f"{label}: lowest point (m)", z, ">=", 0.0, sc.tol.penetration_m)]


def _reach_band(sc, a, label):
    z = float(point_of(sc, a["point"])[2])
    lo, hi = a["band"]
    return [Check(f"{label}: hand height above band floor (m)", z, ">=", lo, sc.tol.check_slack),
            Check(f"{label}: hand height below band top (m)", z, "<=", hi, sc.tol.check_slack)]


VERIFIERS = {"com_over_face": _com_over_face, "edge_on_face": edge_on_face,
             "point_on_face": _point_on_face, "face_on_face": _face_on_face,
             "min_distance": min_distance, "above_ground": _above_ground,
             "reach_band": _reach_band, "lever_moment": lever_moment,
             "square_to_face": _square_to_face, "clear_of": _clear_of, "in_slot": in_slot,
             "lever_stroke": lever_stroke, "stroke_statics": stroke_statics,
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
    checks, collisions, clearance = _global_checks(sc)
    for use in plan["design"]["constraints"]:
        checks.extend(VERIFIERS[use["template"]](sc, use["args"], use["label"]))
    stable = all(c.ok for c in checks if c.name.startswith(("com_over_face", "lever_moment")))
    tol = Tolerance.from_json(plan["scene"].get("tolerance"))
    lever = next((u for u in plan["design"]["constraints"] if u["template"] == "lever_moment"),
                 None)
    if tol.active and lever is not None and not (first_failure and
                                                 not all(c.ok for c in checks)):
        # After every nominal check: a design refused at its own pose is refused already.
        checks.extend(within_tolerance(sc, lever["args"], lever["label"], tol, first_failure))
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
