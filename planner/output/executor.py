"""The executor list: a design turned into ordered robot steps, each with the force it needs
and the robot limit it is checked against (DESIGN §3 ``executor``, §5; seeds 000 and 001).

Steps, per placed object in the order the design placed them: ``reorient`` (overturning about
a bottom edge, seed 001 eq. 1–3) when the face it lies on now is not one equivalent to its
base face; ``lift`` (two-hand grip N = m g / (2 μ), seed 001 eq. 5); ``carry`` (two arms at
hold points that put the centre of mass midway, seed 000 eq. 2–3, with the Lock-Move-Release
parameters); ``place`` (target pose and approach); and finally ``push``. Everything is
computed from the plan's numbers, so ``smplan check`` rebuilds the list and compares.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..checks.scene import Check, Scene
from ..checks.verify import stroke_of, verify_plan
from ..core.geometry import R_align, R_to_quat, quat_to_R
from ..physics.stroke import ready_for
from ..robots import load_robot
from .lmr import LMRParams

# Where a push to overturn a box is applied: 3/4 of its height (seed 001 §3.1: above the COM).
PUSH_HEIGHT_FRACTION = 0.75
TILT_SAMPLES = 25


def overturn_force_curve(m_kg: float, g: float, com_h: float, com_v: float, push_h: float,
                         push_v: float, n: int = TILT_SAMPLES):
    """Seed 001 eq. 3 with α ≈ 0: the horizontal force F(θ) = m g d cos(θ+φ) / (l sin(θ+β))
    to hold a box tilted by θ about its pivot edge, from θ = 0 to the tip-over angle
    θ* = π/2 − φ where the COM passes over the edge. ``com_h, com_v``: the COM's horizontal
    and vertical offset from the pivot; ``push_h, push_v``: the push point's."""
    d, phi = np.hypot(com_h, com_v), np.arctan2(com_v, com_h)
    l, beta = np.hypot(push_h, push_v), np.arctan2(push_v, push_h)
    theta_star = np.pi / 2 - phi
    th = np.linspace(0.0, theta_star, n)
    F = m_kg * g * d * np.cos(th + phi) / (l * np.sin(th + beta))
    return th, np.maximum(F, 0.0), float(theta_star)


def _down_face(body, R) -> str:
    return min(body.faces.values(), key=lambda f: float((R @ f.normal_O)[2])).name


def build_executor(plan: dict) -> list[dict]:
    sc = Scene(plan)
    rb = plan.get("robot") or {}
    robot = load_robot(Path(rb["file"])) if rb.get("file") else None
    manip = robot.manipulation if robot else None
    if manip is None:
        return []
    g = sc.g
    steps: list[dict] = []
    design = plan["design"]
    # Objects in the order the design's actions first name them: the order they are placed
    # (a stack bottom-up, the stairs' columns wall first).
    order = [a["args"][k] for a in design["actions"] for k in a["args"]
             if a["args"][k] in design["objects"]]
    seen = []
    for name in order:
        if name in seen:
            continue
        seen.append(name)
        spec = plan["scene"]["objects"][name]
        body = sc.bodies[name]
        target = design["objects"][name]
        R_d, p_d = quat_to_R(target["quaternion_wxyz"]), np.array(target["position"])
        init = spec.get("initial")
        R_0 = quat_to_R(init["quaternion_wxyz"]) if init else R_d
        p_0 = np.array(init["position"]) if init else p_d
        m = spec["mass_kg"]
        if target.get("placement") in ("on_ground", "on"):
            R_d, p_d, faces = _equivalent_target(body, R_d, p_d, target["base_face"], R_0)
            steps += _reorient_steps(name, body, m, g, R_0, faces, manip)
        role = target.get("role")
        if role == "lever" and manip.arms >= 2:
            steps += _carry_long(name, body, m, g, R_0, p_0, manip)
        else:
            steps += _lift_and_carry(name, body, m, g, manip)
        steps.append(_place(name, body, R_d, p_d, role, plan))
    m = plan.get("mechanics")
    if m:
        steps.append(_push(sc, plan, m))
    for i, s in enumerate(steps, 1):
        s["step"] = i
    return [{"step": s.pop("step"), **s} for s in steps]


def _equivalent_target(body, R_d, p_d, base: str, R_0):
    """Among the faces equivalent to ``base`` under the body's symmetries, the one fewest
    overturns from the face it lies on now; the target pose turned to match (same space)."""
    now = _down_face(body, R_0)
    options = [(np.eye(3), base)] + [(s.R, s.faces[base]) for s in body.symmetries]
    best = None
    for S, face in options:
        path = _overturn_path(body, now, face)
        if best is None or len(path) < len(best[2]):
            best = (S, face, path)
    S, face, path = best
    R = R_d @ S.T
    p = p_d + R_d @ body.com_O - R @ body.com_O
    return R, p, path


def _overturn_path(body, start: str, goal: str) -> list[str]:
    """Faces down in turn, from ``start`` to ``goal``, each overturn about a shared edge."""
    if start == goal:
        return [start]
    adj = {f: set() for f in body.faces}
    for e in body.edges.values():
        a, b = e.faces
        adj[a].add(b)
        adj[b].add(a)
    frontier, prev = [start], {start: None}
    while frontier:
        nxt = []
        for f in frontier:
            for h in sorted(adj[f]):
                if h not in prev:
                    prev[h] = f
                    nxt.append(h)
        frontier = nxt
    if goal not in prev:
        return [start]
    path, f = [], goal
    while f is not None:
        path.append(f)
        f = prev[f]
    return path[::-1]


def _reorient_steps(name, body, m, g, R_0, faces, manip) -> list[dict]:
    out = []
    R = R_0
    for a, b in zip(faces, faces[1:]):
        edge = next(e for e in body.edges.values() if set(e.faces) == {a, b})
        n_b = R @ body.faces[b].normal_O
        toward = np.array([n_b[0], n_b[1], 0.0])
        toward /= np.linalg.norm(toward)
        V = body.vertices_O @ R.T
        pivot = (R @ edge.p0_O + R @ edge.p1_O) / 2
        com = R @ body.com_O
        depth = float(np.max((pivot - V) @ toward))
        height = float(np.ptp(V[:, 2]))
        com_h = float((pivot - com) @ toward)
        com_v = float(com[2] - V[:, 2].min())
        th, F, th_star = overturn_force_curve(m, g, com_h, com_v, depth,
                                              PUSH_HEIGHT_FRACTION * height)
        peak = float(F.max())
        out.append({"primitive": "reorient", "object": name, "from_base_face": a,
                    "to_base_face": b, "method": "overturn", "pivot_edge": edge.name,
                    "push_direction": toward.tolist(),
                    "push_point_height_m": PUSH_HEIGHT_FRACTION * height,
                    "tilt_to_tip_over_rad": th_star, "peak_force_N": peak,
                    "force_curve": {"tilt_rad": th.tolist(), "force_N": F.tolist()},
                    "limit_N": manip.max_push_force_N, "ok": bool(peak <= manip.max_push_force_N),
                    "alternative": "spinning on the floor (seed 001 eq. 6-10) turns a block "
                                   "about the vertical only; it cannot change its base face"})
        # The next overturn starts from the pose this one leaves: rotate about the edge.
        R = _rotate_onto(R, body, b)
    return out


def _rotate_onto(R, body, face) -> np.ndarray:
    n = R @ body.faces[face].normal_O
    return R_align(n, np.array([0, 0, -1.0])) @ R


def _lift_and_carry(name, body, m, g, manip) -> list[dict]:
    N = m * g / (2 * manip.grip_friction)
    per_arm = m * g / max(1, min(2, manip.arms))
    return [
        {"primitive": "lift", "object": name, "hands": min(2, manip.arms),
         "grip_force_N": N, "grip_friction": manip.grip_friction,
         "hold": f"opposite side faces at {PUSH_HEIGHT_FRACTION:g} of its height, centred",
         "limit_N": manip.max_grip_force_N, "ok": bool(N <= manip.max_grip_force_N)},
        {"primitive": "carry", "object": name, "arms": "both" if manip.arms >= 2 else "one",
         "arm_load_N": per_arm, "limit_N": manip.max_arm_load_N,
         "ok": bool(per_arm <= manip.max_arm_load_N)},
    ]


def _carry_long(name, body, m, g, R_0, p_0, manip) -> list[dict]:
    """A plank carried across both arms: hold points either side of the centre of mass, half
    the arm spacing each way, so the loads start equal (seed 000 eq. 2 with x = y); the
    Lock-Move-Release controller corrects what the estimate got wrong."""
    axis = R_0 @ np.eye(3)[body.long_axis]
    com = R_0 @ body.com_O + p_0
    half = manip.arm_spacing_m / 2
    holds = [(com - half * axis).tolist(), (com + half * axis).tolist()]
    per_arm = m * g / 2
    # Each gripper carries half the weight between two pads: m g / 2 = 2 μ N.
    N = per_arm / (2 * manip.grip_friction)
    return [{"primitive": "lift", "object": name, "hands": 2, "grip_force_N": N,
             "grip_friction": manip.grip_friction, "hold_points": holds,
             "hold": "both grippers across the plank, either side of its centre of mass",
             "limit_N": manip.max_grip_force_N, "ok": bool(N <= manip.max_grip_force_N)},
            {"primitive": "carry", "object": name, "arms": "both", "hold_points": holds,
             "arm_load_N": per_arm, "limit_N": manip.max_arm_load_N,
             "ok": bool(per_arm <= manip.max_arm_load_N),
             "equalize": {"controller": "lock-move-release", **LMRParams().json(),
                          "expected_loads_N": [per_arm, per_arm]}}]


def _place(name, body, R, p, role, plan) -> dict:
    if role == "lever":
        m = plan["mechanics"]
        tip_to_effort = np.array(m["hand_point"]) - np.array(m["pivot_point"])
        tip_to_effort[2] = 0
        approach = (-tip_to_effort / np.linalg.norm(tip_to_effort)).tolist()
        how = "lowered onto the fulcrum edge, then slid tip first along its axis to the lift point"
    else:
        approach = [0.0, 0.0, -1.0]
        how = "lowered from above onto its base face"
    return {"primitive": "place", "object": name,
            "pose": {"position": p.tolist(), "quaternion_wxyz": R_to_quat(R).tolist()},
            "approach_direction": approach, "approach": how, "ok": True}


def _push(sc, plan, m) -> dict:
    """The push: where, which way, and from the whole-stroke model (``stroke.run``) how hard
    (the peak over the stroke, which the robot must be ready to give; under a tolerance box
    the worst corner's, if larger; ``nominal_force_N``: the planned pose's), how far the hand goes
    and the force over the load's tilt (for ``smplan show --forces``)."""
    st = m.get("stroke")
    if st is None:                       # a plan being re-checked before its stroke is stated
        use = next(u for u in plan["design"]["constraints"] if u["template"] == "lever_moment")
        st = stroke_of(sc, use["args"])
    F = st["peak_hand_force_N"] if st["peak_hand_force_N"] is not None else m["hand_force_N"]
    nominal, F = F, ready_for(plan, F)
    return {"primitive": "push", "object": plan["design"]["roles"]["lever"],
            "point": m["hand_point"], "direction": m["push_direction"], "force_N": F,
            "nominal_force_N": nominal,
            "initial_force_N": m["hand_force_N"], "tilt_needed_rad": st["tilt_needed_rad"],
            "stroke_m": st["stroke_m"], "stroke_model": "quasi-static, whole stroke",
            "force_curve": {"tilt_rad": [x[0] for x in st["samples"]],
                            "force_N": [x[1] for x in st["samples"]]},
            "limit_N": m["max_hand_force_N"], "ok": bool(F <= m["max_hand_force_N"] * (1 + 1e-9)),
            "stroke_ok": bool(st["complete"])}


def check_executor(plan: dict) -> list[tuple[str, bool, str]]:
    """(name, ok, detail) per step: within the robot's limits, and as rebuilt from the plan."""
    stated = plan.get("executor") or []
    rebuilt = build_executor({k: v for k, v in plan.items() if k != "executor"})
    out = [("executor: as rebuilt from the plan's numbers", len(stated) == len(rebuilt),
            f"{len(stated)} steps stated, {len(rebuilt)} rebuilt")]
    for s, r in zip(stated, rebuilt):
        same = s["primitive"] == r["primitive"] and s.get("object") == r.get("object")
        for k in ("peak_force_N", "grip_force_N", "arm_load_N", "force_N", "stroke_m"):
            if k in r:
                same = same and k in s and abs(s[k] - r[k]) <= 1e-6 * max(1.0, abs(r[k]))
        out.append((f"executor step {s['step']} {s['primitive']} {s.get('object')}: as rebuilt",
                    bool(same), ""))
        out.append((f"executor step {s['step']} {s['primitive']} {s.get('object')}: within "
                    "the robot's limits", bool(r["ok"]),
                    f"{r.get('peak_force_N', r.get('grip_force_N', r.get('arm_load_N', r.get('force_N', 0)))):.1f} N "
                    f"of {r.get('limit_N', float('nan')):.0f} N" if "limit_N" in r else ""))
    return out


def check_plan(plan: dict) -> dict:
    """The re-check of a written plan (``smplan check``), as its ``verification`` block: the
    design's (``verify.verify_plan``) and, where the plan lists executor steps, each step as
    rebuilt from the plan's numbers and within the robot's limits (``check_executor``).
    The two are composed here, above the re-check: the executor reads the re-check's scene,
    so the re-check cannot call the executor (and here ``smplan check`` needs neither the
    search nor the plan's builder, which ``planner.api`` imports)."""
    v = verify_plan(plan)
    if plan.get("executor"):
        steps = [Check(name, 1.0 if ok else 0.0, "==", 1.0, 0.0).json()
                 for name, ok, _ in check_executor(plan)]
        v["checks"] += steps
        v["ok"] = v["ok"] and all(c["ok"] for c in steps)
    return v
