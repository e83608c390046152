"""The executor's steps as frames to scrub through: each object moving from where it lies
(the problem's pose, ``scene.objects[name].initial``) to its place.

Per step a few frames interpolate the moved object's pose: ``reorient`` turns it about its
pivot edge on the ground onto the next face (seed 001's overturn); ``lift`` raises it by
``LIFT_M``; ``carry`` takes it, still raised, over its place while it turns to the placed
orientation; ``place`` lowers it there (the step's own pose); ``push`` points at the stroke's
frames (``stroke`` index). A plan without executor steps (no robot) gets the same motion per
placed object in the order the design placed them, marked ``source: "design order"``.
"""
from __future__ import annotations

import numpy as np

from .poses import plan_pose, pose7, slerp, turned

# How high a lifted object is carried above where it started and above where it goes (m).
LIFT_M = 0.15
# Frames per step: enough for a smooth scrub, few enough to keep the page small.
FRAMES_PER_STEP = 6
# Stroke frames shown during the push step: every PUSH_EVERY-th, and the last.
PUSH_EVERY = 4


def _order(plan: dict) -> list[str]:
    """The placed objects in the order the design's actions first name them."""
    design = plan["design"]
    out = []
    for a in design["actions"]:
        for v in a["args"].values():
            if v in design["objects"] and v not in out:
                out.append(v)
    return out


def _start_poses(plan: dict) -> dict:
    """Where every movable object lies before the first step: its problem pose, else (no pose
    given) where the design puts it."""
    out = {}
    for name, s in plan["scene"]["objects"].items():
        if s.get("fixed"):
            continue
        if s.get("initial"):
            out[name] = plan_pose(s["initial"])
        elif name in plan["design"]["objects"]:
            out[name] = plan_pose(plan["design"]["objects"][name])
    return out


def _reorient(sc, name: str, step: dict, R, p):
    """The pose turned about the step's pivot edge, as a function of the fraction done."""
    body = sc.bodies[name]
    edge = body.edges[step["pivot_edge"]]
    a, b = R @ edge.p0_O + p, R @ edge.p1_O + p
    n = R @ body.faces[step["to_base_face"]].normal_O
    axis = np.cross(n, [0.0, 0.0, -1.0])
    angle = float(np.arctan2(np.linalg.norm(axis), -n[2]))
    if np.linalg.norm(axis) < 1e-9:
        return lambda t: (R, p)
    axis = axis / np.linalg.norm(axis)
    centre = (a + b) / 2
    return lambda t: turned(R, p, axis, centre, t * angle)


def _linear(R0, p0, R1, p1):
    """Straight from (R0, p0) to (R1, p1), turning on the shortest arc, over t in [0, 1]."""
    return lambda t: (slerp(R0, R1, t), p0 + t * (p1 - p0))


def _motion(sc, plan: dict, s: dict, name: str, R, p):
    kind = s["primitive"]
    if kind == "reorient":
        return _reorient(sc, name, s, R, p)
    if kind == "lift":
        return _linear(R, p, R, p + [0.0, 0.0, LIFT_M])
    R1, p1 = _place_pose(plan, name)
    if kind == "carry":
        return _linear(R, p, R1, np.array([p1[0], p1[1], max(p[2], p1[2] + LIFT_M)]))
    return _linear(R, p, R1, p1)                       # place


def _moves(sc, plan: dict, steps: list[dict], poses: dict):
    """(step, (name, motion) or None) per step, motion(t) -> (R, p) for t in (0, 1],
    advancing ``poses`` (name -> (R, p)) as the steps go; None for a push (or a step on an
    object that never lay anywhere)."""
    for s in steps:
        name = s.get("object")
        if s["primitive"] == "push" or name not in poses:
            yield s, None
            continue
        f = _motion(sc, plan, s, name, *poses[name])
        poses[name] = f(1.0)
        yield s, (name, f)


def _place_pose(plan: dict, name: str):
    """The pose the object's ``place`` step gives (the executor may pick a face equivalent to
    the design's by symmetry), else the design's."""
    for s in plan.get("executor") or []:
        if s["primitive"] == "place" and s.get("object") == name and "pose" in s:
            return plan_pose(s["pose"])
    return plan_pose(plan["design"]["objects"][name])


def _design_order_steps(plan: dict) -> list[dict]:
    out = []
    for name in _order(plan):
        out += [{"primitive": "lift", "object": name}, {"primitive": "carry", "object": name},
                {"primitive": "place", "object": name}]
    return [{"step": k, **s} for k, s in enumerate(out, 1)]


def step_frames(plan: dict, sc, stroke: dict | None) -> dict | None:
    """``{"source": "executor" | "design order", "steps": n, "frames": [...]}``: each frame
    has the ``step`` number, a ``label``, the ``poses`` of every movable object and, during
    a push, the ``stroke`` frame index; the first frame is before any step. None when
    nothing moves."""
    steps = plan.get("executor") or []
    source = "executor"
    if not steps:
        steps, source = _design_order_steps(plan), "design order"
    if not steps:
        return None
    poses = _start_poses(plan)
    frames = [{"step": 0, "label": "before the first step: every object where it lies",
               "poses": {n: pose7(*x) for n, x in poses.items()}, "stroke": None}]
    for s, move in _moves(sc, plan, steps, dict(poses)):
        label = _label(s)
        if move is None:
            ks = [None]
            if stroke and s["primitive"] == "push":
                last = len(stroke["frames"]) - 1
                ks = sorted(set(range(0, last + 1, PUSH_EVERY)) | {last})
            for k in ks:
                frames.append({"step": s["step"], "label": label,
                               "poses": frames[-1]["poses"], "stroke": k})
            continue
        name, f = move
        for i in range(1, FRAMES_PER_STEP + 1):
            frames.append({"step": s["step"], "label": label,
                           "poses": {**frames[-1]["poses"],
                                     name: pose7(*f(i / FRAMES_PER_STEP))},
                           "stroke": None})
    return {"source": source, "steps": len(steps), "frames": frames}


def _label(s: dict) -> str:
    kind, name = s["primitive"], s.get("object", "")
    if kind == "reorient":
        return (f"reorient {name}: overturn from face {s['from_base_face']} onto "
                f"{s['to_base_face']} (peak push {s['peak_force_N']:.0f} N)")
    if kind == "lift":
        grip = f" (grip {s['grip_force_N']:.0f} N)" if "grip_force_N" in s else ""
        return f"lift {name}{grip}"
    if kind == "carry":
        load = f" ({s['arm_load_N']:.0f} N per arm)" if "arm_load_N" in s else ""
        return f"carry {name}{load}"
    if kind == "place":
        return f"place {name}"
    if kind == "push":
        return f"push {name}: {s['force_N']:.0f} N peak over a {s['stroke_m']:.2f} m stroke"
    return f"{kind} {name}"
