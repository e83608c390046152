"""What a stairs, ramp or bridge design is checked against, drawn over it: the treads and the
lane (stairs), the sill or the target edge (stairs, ramp), the ledges (bridge), and the test
vehicles ``smplan simulate`` stands on it (``simulate.vehicles``). All of it comes from the
plan's ``structure`` block and the goal arguments its constraints carry; a stairs' or ramp's
figures are along its climb and across it (``climb_frame``), mapped back to the world here."""
from __future__ import annotations

import numpy as np

from ..checks.verify_structure import facing_edge
from ..core.geometry import climb_frame
from ..physics.simulate import vehicles
from .poses import rounded

TREAD_COLOR = "#2e9e5b"
TARGET_COLOR = "#c0392b"
VEHICLE_COLOR = "#e74c3c"
# How far the lane is drawn in front of the lowest step (m): the approach.
APPROACH_M = 0.5
# Half the length of a target line where nothing gives its width (m).
TARGET_HALF_M = 0.4


def _reach(plan: dict) -> dict | None:
    """The goal's ``reach`` ({height, at: {x, y}, facing}) as the design's constraints carry
    it."""
    for use in plan["design"].get("constraints", []):
        reach = use["args"].get("reach") if isinstance(use.get("args"), dict) else None
        if isinstance(reach, dict) and "height" in reach:
            return reach
    return None


def _line(label: str, a, b, color: str = TARGET_COLOR) -> dict:
    return {"label": label, "points": [rounded(a), rounded(b)], "color": color}


def _world(reach: dict | None):
    """(along, across, z) in the climb's frame -> a world point (a list)."""
    n, w, _ = climb_frame(reach) if reach else (np.eye(3)[0], np.eye(3)[1], 0.0)
    return lambda x, y, z: [float(n[0] * x + w[0] * y), float(n[1] * x + w[1] * y), z]


def _stairs(st: dict, reach: dict | None) -> dict:
    lo, hi = st["lane_m"]
    W = _world(reach)
    quads = []
    for s in st["steps"]:
        x0, x1, z = s["front_x_m"], s["front_x_m"] + s["tread_m"], s["height_m"] + 1e-3
        quads.append({"label": f"tread {s['tread_m']:.2f} m on {s['top']}",
                      "corners": rounded([W(x0, lo, z), W(x1, lo, z), W(x1, hi, z),
                                          W(x0, hi, z)]),
                      "color": TREAD_COLOR})
    climb = st["steps"][::-1]              # the plan lists them wall first
    wall_x = climb_frame(reach)[2] if reach else climb[-1]["front_x_m"] + climb[-1]["tread_m"]
    profile, z = [[climb[0]["front_x_m"] - APPROACH_M, 0.0]], 0.0
    for s in climb:
        profile += [[s["front_x_m"], z], [s["front_x_m"], s["height_m"]]]
        z = s["height_m"]
    profile.append([wall_x, z])
    lines = [{"label": f"lane {st['lane_width_m']:.2f} m" if y == lo else "",
              "points": rounded([W(x, y, zz + 2e-3) for x, zz in profile]), "color": TREAD_COLOR}
             for y in (lo, hi)]
    if reach:
        h = float(reach["height"])
        lines.append(_line(f"sill {h:.2f} m", W(wall_x, lo - 0.2, h), W(wall_x, hi + 0.2, h)))
    return {"quads": quads, "lines": lines}


def _ramp(sc, st: dict, reach: dict) -> dict:
    W = _world(reach)
    y = float(np.asarray(sc.poses[st["plank"]][1], float) @ climb_frame(reach)[1])
    a, b = y - TARGET_HALF_M, y + TARGET_HALF_M
    h, x = st["height_m"], st["wall_x_m"]
    if st.get("support"):
        z = st["support_top_m"]
        lines = [_line(f"sill {h:.2f} m", W(x, a, h), W(x, b, h)),
                 _line(f"support edge {z:.2f} m", W(st["edge_x_m"], a, z),
                       W(st["edge_x_m"], b, z))]
    else:
        lines = [_line(f"target edge {h:.2f} m", W(x, a, h), W(x, b, h))]
    return {"quads": [], "lines": lines}


def _bridge(sc, st: dict) -> dict:
    lines = []
    for here, there in ((st["from"], st["to"]), (st["to"], st["from"])):
        d = sc.poses[there][1] - sc.poses[here][1]
        edge, _ = facing_edge(sc, here, [d[0], d[1], 0.0])
        lines.append(_line(f"ledge {here}", sc.W1(here, edge.p0_O), sc.W1(here, edge.p1_O)))
    return {"quads": [], "lines": lines}


def overlays(plan: dict, sc) -> dict:
    """``{"quads": [{label, corners (4, 3), color}], "lines": [{label, points (k, 3),
    color}], "boxes": [{name, size, pose, color}]}``; empty lists for a lever design."""
    st = plan.get("structure") or {}
    kind = st.get("kind")
    if kind == "stairs":
        out = _stairs(st, _reach(plan))
    elif kind == "ramp":
        out = _ramp(sc, st, _reach(plan))
    elif kind == "bridge":
        out = _bridge(sc, st)
    else:
        out = {"quads": [], "lines": []}
    out["boxes"] = [{"name": v["name"], "label": f"test vehicle {v['mass']:g} kg",
                     "size": rounded(v["size"]),
                     "pose": rounded(np.concatenate([v["position"], v["quaternion_wxyz"]])),
                     "color": VEHICLE_COLOR} for v in vehicles(plan)]
    return out
