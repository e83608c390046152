"""The scene description of a plan: everything the viewer draws, computed from the plan's
numbers as ``smplan check`` rebuilds them (``scene.Scene``), never by re-planning.

``describe(plan)`` returns a JSON-ready dict (format ``smplan/view@1``):

- ``objects``: every object of the plan's scene that has a pose, ``{name, role, state,
  color, opacity, vertices (n, 3) in its own frame O, faces (m, 3), pose}``; ``state`` is
  ``fixed``, ``placed`` (the design uses it) or ``unused`` (left where it lies); a load with
  a slot is the box minus its notch. A pose is ``[x, y, z, qw, qx, qy, qz]`` (``poses``).
  ``not_drawn``: the unused objects the problem gave no pose (nowhere to draw them).
- ``marks``: the design's ``contacts`` (points), ``edges`` it rests on (the fulcrum edge),
  and ``points``: the load's centre of mass and pivot (lever designs).
- ``push``: the hand point, direction and force at lift-off, and the force limit.
- ``robot``: its links as the capsules the planner used, in the push pose.
- ``overlays``: treads, lane, sill or ledges, and test vehicles (``structure``).
- ``stroke``: the lever's stroke frames (``stroke_frames``); ``steps``: the executor's
  frames (``steps``); ``bounds``: the world box everything fits in.

World frame, z up, metres, as in the plan.
"""
from __future__ import annotations

import numpy as np
import trimesh

from ..checks.scene import Scene
from ..output.render import ROLE_COLORS
from .poses import from_pose7, plan_pose, pose7, rounded
from .robot import push_pose
from .steps import step_frames
from .stroke_frames import stroke_frames
from .structure import overlays

FORMAT = "smplan/view@1"
COLORS = {**ROLE_COLORS, "plank": "#d9a441", "placed": "#6f94c8", "fixed": "#a9a9a9",
          "unused": "#cfcfcf"}
UNUSED_OPACITY = 0.45
CONTACT_COLOR = "#222222"
EDGE_COLOR = "#111111"
PUSH_COLOR = "#dc143c"


def _kind(plan: dict) -> str:
    st = plan.get("structure") or {}
    if st.get("kind"):
        return st["kind"]
    return "lever" if plan.get("mechanics") else "design"


def _mesh(sc, name: str) -> trimesh.Trimesh:
    """The object's shape in its own frame: its body, or for a slotted load the box minus
    the notch (the slot's solid parts)."""
    slot = sc.slots.get(name)
    if slot is None:
        return sc.bodies[name].mesh
    return trimesh.util.concatenate([
        trimesh.creation.box(extents=size, transform=trimesh.transformations.translation_matrix(c))
        for c, size in slot.parts])


def _role(plan: dict, name: str) -> tuple[str | None, str]:
    """(role, state) of an object: its design role, and fixed / placed / unused."""
    spec = plan["scene"]["objects"][name]
    design = plan["design"]["objects"].get(name)
    roles = {v: k for k, v in plan["design"]["roles"].items()}
    if spec.get("fixed"):
        return roles.get(name), "fixed"
    if design is None:
        return None, "unused"
    return design.get("role") or roles.get(name), "placed"


def _color(role: str | None, state: str, shape_long: bool) -> str:
    if role in ROLE_COLORS:
        return COLORS[role]
    if state == "placed":
        return COLORS["plank"] if shape_long else COLORS["placed"]
    return COLORS[state]


def _objects(plan: dict, sc) -> list[dict]:
    out = []
    for name, spec in plan["scene"]["objects"].items():
        if name in sc.poses:
            R, p = sc.poses[name]
        elif spec.get("initial"):
            R, p = plan_pose(spec["initial"])
        else:                        # a spare object with no pose given: nowhere to draw it
            continue
        role, state = _role(plan, name)
        mesh = _mesh(sc, name)
        ext = np.sort(mesh.extents)
        out.append({"name": name, "role": role, "state": state,
                    "color": _color(role, state, ext[2] > 4 * ext[1]),
                    "opacity": UNUSED_OPACITY if state == "unused" else 1.0,
                    "vertices": rounded(mesh.vertices), "faces": np.asarray(mesh.faces).tolist(),
                    "pose": pose7(R, p)})
    return out


def _marks(plan: dict, sc) -> dict:
    role_of = {v: k for k, v in plan["design"]["roles"].items()}
    contacts, edges, points = [], [], []
    for c in plan["design"]["contacts"]:
        contacts.append({"label": f"{c['a']} {c['a_feature']} / {c['b']} {c['b_feature']}",
                         "p": rounded(c["point"])})
        for obj, feat in ((c["a"], c["a_feature"]), (c["b"], c["b_feature"])):
            if feat.startswith("edge ") and obj in sc.poses:      # an edge something rests on
                e = sc.bodies[obj].edges[feat[len("edge "):]]
                who = "fulcrum" if role_of.get(obj) == "fulcrum" else obj
                edges.append({"label": f"{who} edge {e.name}", "a": rounded(sc.W1(obj, e.p0_O)),
                              "b": rounded(sc.W1(obj, e.p1_O)), "color": EDGE_COLOR})
    mech = plan.get("mechanics")
    load = plan["design"]["roles"].get("load")
    if mech and load in sc.poses:
        P, e = np.asarray(mech["pivot_point"]), np.asarray(mech["pivot_axis"])
        half = float(np.abs(sc.poses[load][0].T @ e) @ sc.bodies[load].extents_m) / 2
        points += [{"kind": "com", "label": f"{load} centre of mass",
                    "p": rounded(sc.W1(load, sc.bodies[load].com_O))},
                   {"kind": "pivot", "label": f"{load} pivot", "p": rounded(P)}]
        edges.append({"label": "pivot edge", "a": rounded(P - half * e),
                      "b": rounded(P + half * e), "color": ROLE_COLORS["load"]})
    return {"contacts": contacts, "edges": edges, "points": points}


def _push(plan: dict) -> dict | None:
    m = plan.get("mechanics")
    if not m:
        return None
    return {"point": rounded(m["hand_point"]), "direction": rounded(m["push_direction"]),
            "force_N": float(m["hand_force_N"]), "max_force_N": float(m["max_hand_force_N"]),
            "peak_force_N": (m.get("stroke") or {}).get("peak_hand_force_N")}


def _not_drawn(plan: dict, objects: list[dict]) -> list[str]:
    drawn = {o["name"] for o in objects}
    return [n for n in plan["scene"]["objects"] if n not in drawn]


def _caption(plan: dict, kind: str, not_drawn: list[str]) -> list[str]:
    roles = ", ".join(f"{k}: {v}" for k, v in plan["design"]["roles"].items())
    lines = [f"{plan['problem']['name']} ({kind}) - {plan['status']}" + (f" - {roles}" if roles
                                                                        else "")]
    m = plan.get("mechanics")
    if m:
        peak = (m.get("stroke") or {}).get("peak_hand_force_N")
        lines.append(f"hand force {m['hand_force_N']:.0f} N at lift-off"
                     + (f", {peak:.0f} N peak over the stroke" if peak is not None else "")
                     + f", limit {m['max_hand_force_N']:.0f} N; lever IMA "
                     f"{m['lever']['ideal_mechanical_advantage']:.2f}")
    st = plan.get("structure") or {}
    if st.get("kind") == "stairs":
        lines.append(f"{len(st['steps'])} steps, tops "
                     + ", ".join(f"{s['height_m']:.2f}" for s in st["steps"][::-1])
                     + f" m; lane {st['lane_width_m']:.2f} m")
    elif st.get("kind") == "ramp":
        lines.append(f"slope {st['slope_rad']:.3f} rad, {st['overlap_m']:.2f} m past the edge")
    elif st.get("kind") == "bridge":
        lines.append(f"gap {st['gap_m']:.2f} m, overlaps {st['overlap_from_m']:.2f} / "
                     f"{st['overlap_to_m']:.2f} m")
    rb = plan.get("robot") or {}
    if rb.get("joints"):
        lines.append(f"robot {rb['name']} in its push pose (links as the planner's capsules)")
    if not_drawn:
        lines.append("not drawn (unused, no pose given): " + ", ".join(not_drawn))
    return lines


def _bounds(objects: list[dict], robot: dict | None, extra: list) -> list[list[float]]:
    pts = []
    for o in objects:
        R, p = from_pose7(o["pose"])
        pts.append(np.asarray(o["vertices"]) @ R.T + p)
    for link in (robot or {}).get("links", []):
        r = link["radius"]
        pts.append(np.array([link["a"], link["b"]]) + [[r, r, r]])
        pts.append(np.array([link["a"], link["b"]]) - [[r, r, r]])
    pts += [np.atleast_2d(x) for x in extra]
    P = np.vstack(pts + [np.zeros((1, 3))])
    return rounded([P.min(axis=0), P.max(axis=0)])


def describe(plan: dict) -> dict:
    """The scene description of a solved plan (see the module's docstring)."""
    sc = Scene(plan)
    kind = _kind(plan)
    objects = _objects(plan, sc)
    robot = push_pose(plan)
    stroke = stroke_frames(plan, sc)
    push = _push(plan)
    extra = [push["point"]] if push else []
    not_drawn = _not_drawn(plan, objects)
    return {"format": FORMAT, "name": plan["problem"]["name"], "kind": kind,
            "caption": _caption(plan, kind, not_drawn), "roles": plan["design"]["roles"],
            "objects": objects, "not_drawn": not_drawn, "marks": _marks(plan, sc),
            "push": push, "robot": robot,
            "overlays": overlays(plan, sc), "stroke": stroke,
            "steps": step_frames(plan, sc, stroke),
            "bounds": _bounds(objects, robot, extra)}
