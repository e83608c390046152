"""The independent re-check of stacks and stairs from a plan's numbers (see ``verify``): who
rests on whom is read from the design's ``support`` fields, heights and extents from the poses
(numpy), never from the solver's variables. ``stairs_figures`` is the plan's ``structure``
block: the steps, their rises and treads, the lane and each stack's stability margin.

Stairs and ramps are measured in the climb's frame (``climb_frame``: along the reach's
``facing``, +x by default): the figures named ``*_x_m`` are coordinates along the climb, which
are world x for a climb along +x, and the lane's are across it.
"""
from __future__ import annotations

import numpy as np

from ..core.geometry import climb_frame
from ..physics.shared_geometry import end_edge
from .scene import Check, edge_on_face, min_distance


def hull_W(sc, name: str) -> np.ndarray:
    return sc.W(name, sc.bodies[name].mesh.convex_hull.vertices)


def top_face(sc, name: str):
    """The face of ``name`` whose normal points up, and its corners in the world."""
    body = sc.bodies[name]
    f = max(body.faces.values(), key=lambda f: float(sc.dirW(name, f.normal_O)[2]))
    return f, sc.W(name, f.vertices_O)


def support_of(sc, name: str) -> str | None:
    return (sc.plan["design"]["objects"].get(name) or {}).get("support")


def chain(sc, top: str) -> list[str]:
    """``top`` and the movable objects under it, top first."""
    out = [top]
    while (s := support_of(sc, out[-1])) not in (None, "ground") \
            and s in sc.plan["design"]["objects"]:
        out.append(s)
    return out


def com_margin(sc, group: list[str], face_owner: str, face, extra=None) -> float:
    """Smallest inward distance of the group's centre of mass, dropped vertically, from the
    edges of ``face`` (a face of ``face_owner``); negative outside. ``extra``: a point mass
    (mass, point) added to the group (a test vehicle)."""
    spec = sc.plan["scene"]["objects"]
    m = [spec[n]["mass_kg"] for n in group]
    p = [sc.W1(n, sc.bodies[n].com_O) for n in group]
    if extra is not None:
        m.append(extra[0])
        p.append(np.asarray(extra[1], float))
    c = sum(mi * pi for mi, pi in zip(m, p)) / sum(m)
    return sc.inside([face_owner, face.name], c)


def stack_levels(sc, top: str, vehicle_kg: float = 0.0, points=None) -> list[dict]:
    """For each object of the column under ``top``, with everything from it up to ``top``:
    the COM margin on its own base face and on its support's top face; with ``vehicle_kg``,
    also the least margin with a vehicle of that mass at any corner of ``top``'s top face
    (or at any of ``points``)."""
    col = chain(sc, top)
    corners = top_face(sc, top)[1] if points is None else np.asarray(points)
    out = []
    for i, c in enumerate(col):
        group = col[: i + 1]
        o = sc.plan["design"]["objects"][c]
        base = sc.bodies[c].faces[o["base_face"]]
        faces = [(c, base)]
        lvl = {"object": c, "carries": group[:-1][::-1], "on": o.get("support"),
               "margin_base_m": com_margin(sc, group, c, base)}
        s = o.get("support")
        if s not in (None, "ground"):
            faces.append((s, top_face(sc, s)[0]))
            lvl["margin_support_m"] = com_margin(sc, group, s, faces[-1][1])
        if vehicle_kg > 0:
            lvl["margin_with_vehicle_m"] = min(com_margin(sc, group, f_o, f, (vehicle_kg, q))
                                               for f_o, f in faces for q in corners)
        out.append(lvl)
    return out


def _stack_stable(sc, a, label):
    t = sc.tol
    out = []
    for lvl in stack_levels(sc, a["object"]):
        c = lvl["object"]
        out.append(Check(f"{label}: COM of {c} and what it carries inside its base (m)",
                         lvl["margin_base_m"], ">=", float(a.get("margin", 0.0)),
                         t.check_slack))
        if "margin_support_m" in lvl:
            out.append(Check(f"{label}: COM of {c} and what it carries inside {lvl['on']}'s top "
                             f"(m)", lvl["margin_support_m"], ">=", float(a.get("margin", 0.0)),
                             t.check_slack))
    return out


def step_order(plan: dict) -> list[tuple[str, dict]]:
    """The steps of a stairs plan, wall first: (top object, the stair_step arguments)."""
    return [(u["args"]["top"], u["args"]) for u in plan["design"]["constraints"]
            if u["template"] == "stair_step"]


def stairs_figures(sc) -> dict | None:
    """The stairs' figures, computed once per scene (every step's check reads them)."""
    if "stairs_figures" not in sc.cache:
        sc.cache["stairs_figures"] = _stairs_figures(sc)
    return sc.cache["stairs_figures"]


def _stairs_figures(sc) -> dict | None:
    steps = step_order(sc.plan)
    if not steps:
        return None
    out, lane = [], [-np.inf, np.inf]
    above = float(steps[0][1]["reach"]["height"])
    n, w, riser_x = climb_frame(steps[0][1]["reach"])   # the first step's riser: the wall
    for top, a in steps:
        col = chain(sc, top)
        _, T = top_face(sc, top)
        z = float(T[:, 2].max())
        lane = [max(lane[0], float((T @ w).min())), min(lane[1], float((T @ w).max()))]
        x_lo, x_hi = float((T @ n).min()), float((T @ n).max())
        out.append({"top": top, "column": col[::-1], "height_m": z, "rise_m": above - z,
                    "tread_m": (riser_x or 0.0) - x_lo, "gap_to_riser_m": (riser_x or 0.0) - x_hi,
                    "front_x_m": x_lo,
                    "column_front_x_m": float(min((hull_W(sc, c) @ n).min() for c in col)),
                    "column_back_x_m": float(max((hull_W(sc, c) @ n).max() for c in col)),
                    "stability": stack_levels(sc, top, float(a.get("vehicle_mass", 0.0)))})
        above = z
        riser_x = None        # set by the next step: its riser is in this column
        out[-1]["_col"] = col
    for k in range(1, len(out)):
        z = out[k]["height_m"]
        prev = [q for q in out[k - 1]["_col"] if float(top_face(sc, q)[1][:, 2].max())
                > z + sc.tol.contact_m]
        riser = min(prev, key=lambda q: float(top_face(sc, q)[1][:, 2].max()))
        front = out[k - 1]["column_front_x_m"]
        x_riser = float((hull_W(sc, riser) @ n).min())
        T = top_face(sc, out[k]["top"])[1]
        out[k]["tread_m"] = front - out[k]["front_x_m"]
        out[k]["gap_to_riser_m"] = x_riser - float((T @ n).max())
        out[k]["riser"] = riser
    for s in out:
        s.pop("_col")
    margins = [lv[k] for s in out for lv in s["stability"] for k in ("margin_base_m",
                                                                   "margin_support_m") if k in lv]
    loaded = [lv["margin_with_vehicle_m"] for s in out for lv in s["stability"]
              if "margin_with_vehicle_m" in lv]
    spots = []
    for s in out:
        T = top_face(sc, s["top"])[1]
        depth = min(s["tread_m"], float((T @ n).max()) - s["front_x_m"])
        point = n * (s["front_x_m"] + depth / 2) + w * (sum(lane) / 2)
        spots.append({"on": s["top"], "point": [float(point[0]), float(point[1]),
                                                s["height_m"]],
                      "depth_m": depth, "width_m": lane[1] - lane[0]})
        if n[0] != 1.0:         # a turned climb: the vehicle faces up it (default: +x)
            spots[-1]["axes"] = [n.tolist(), w.tolist(), [0.0, 0.0, 1.0]]
    return {"kind": "stairs", "steps": out, "first_rise_m": above,
            "lane_m": lane, "lane_width_m": lane[1] - lane[0],
            "min_stability_margin_m": float(min(margins)),
            "min_margin_with_vehicle_m": float(min(loaded)) if loaded else None,
            "vehicle_spots": spots}


def _stair_step(sc, a, label):
    t = sc.tol
    steps = [s for s, _ in step_order(sc.plan)]
    k = steps.index(a["top"])
    fig = stairs_figures(sc)["steps"]
    s = fig[k]
    tol = float(a["tolerance"])
    above = fig[k - 1]["height_m"] if k else float(a["reach"]["height"])
    f, _ = top_face(sc, a["top"])
    out = [Check(f"{label}: tread horizontal (n_z)", float(sc.dirW(a["top"], f.normal_O)[2]),
                 ">=", 1.0, t.angle_rad),
           Check(f"{label}: rise to the step above (m)", s["rise_m"], "<=",
                 float(a["max_rise"]), t.contact_m),
           Check(f"{label}: rise to the step above (m)", s["rise_m"], ">=",
                 0.0 if not k else t.contact_m, t.contact_m),
           Check(f"{label}: tread depth (m)", s["tread_m"], ">=", float(a["min_tread"]),
                 t.contact_m),
           Check(f"{label}: gap from the tread to its riser (m)", s["gap_to_riser_m"], "<=",
                 tol, t.contact_m)]
    # Every box before the wall / in front of the step above: ``_stair_column``'s checks.
    if k == 0:
        out.append(Check(f"{label}: top step under the sill (m)", s["height_m"], "<=",
                         above, t.contact_m))
    for lv in s["stability"]:
        if "margin_with_vehicle_m" in lv:
            out.append(Check(f"{label}: stands with a {float(a['vehicle_mass']):g} kg vehicle "
                             f"anywhere on the tread: COM over {lv['object']}'s support (m)",
                             lv["margin_with_vehicle_m"], ">=", 0.0, t.check_slack))
    _, w, _ = climb_frame(a["reach"])
    lane = [max(float((top_face(sc, q)[1] @ w).min()) for q in steps[: k + 1]),
            min(float((top_face(sc, q)[1] @ w).max()) for q in steps[: k + 1])]
    out.append(Check(f"{label}: lane over every tread so far (m wide)", lane[1] - lane[0],
                     ">=", float(a["min_width"]), t.contact_m))
    return out


def _stair_column(sc, a, label):
    """The box stands before the wall and in front of the step above it: the step whose
    column is next towards the wall from the box's own column."""
    b = a["object"]
    steps = [s for s, _ in step_order(sc.plan)]
    # The step whose column holds it (a column never closed would come after the last).
    mine = next((k for k, s in enumerate(steps) if b in chain(sc, s)), len(steps))
    n, _, wall = climb_frame(a["reach"])
    back = float((hull_W(sc, b) @ n).max())
    if mine == 0:
        return [Check(f"{label}: before the wall plane (m)", back, "<=", wall,
                      sc.tol.penetration_m)]
    front = min(float((hull_W(sc, q) @ n).min()) for q in chain(sc, steps[mine - 1]))
    return [Check(f"{label}: in front of the step above (m)", front - back, ">=", 0.0,
                  sc.tol.penetration_m)]


def _stair_foot(sc, a, label):
    fig = stairs_figures(sc)
    return [Check(f"{label}: first rise from the ground (m)", fig["first_rise_m"], "<=",
                  float(a["max_rise"]), sc.tol.contact_m)]


def _span(sc, a: str, c: str) -> np.ndarray:
    """Horizontal unit vector from the fixed ledge under ``a`` to the one under ``c``."""
    ends = []
    for s in (a, c):
        while s in sc.plan["design"]["objects"]:
            s = support_of(sc, s)
        ends.append(np.asarray(sc.plan["scene"]["objects"][s]["position"], float))
    d = ends[1] - ends[0]
    d[2] = 0.0
    return d / np.linalg.norm(d)


def _plank_spot(sc, plank: str, top, point, depth: float, width: float, up_along) -> dict:
    """Where a test vehicle stands on a plank (``simulate``'s ``placements``): the stretch of
    its top face that the design's statics cover, centred at ``point``, ``depth`` long along
    the plank, ``width`` across; its frame: along the plank (pointing along ``up_along``: up a
    leaning plank, from ``from`` to ``to`` on a level one), across, up the plank's top normal."""
    body = sc.bodies[plank]
    along_ = sc.dirW(plank, np.eye(3)[body.long_axis])
    along_ = along_ if float(along_ @ np.asarray(up_along, float)) >= 0 else -along_
    up = sc.dirW(plank, top.normal_O)
    return {"on": plank, "point": np.asarray(point, float).tolist(), "depth_m": float(depth),
            "width_m": width, "axes": [along_.tolist(), np.cross(up, along_).tolist(),
                                       up.tolist()]}


def _leaning_spot(sc, plank: str, top, k: dict) -> dict:
    """A leaning plank's vehicle spot: from its foot to the edge it bears on, the stretch
    ``leaning_plank``'s statics hold a vehicle anywhere on (``leaning``'s figures ``k``)."""
    body = sc.bodies[plank]
    thick = float(sorted(body.extents_m)[0])
    foot = k["corners"].mean(axis=0)
    mid = foot + k["d"] * (k["a"] / 2) + sc.dirW(plank, top.normal_O) * thick
    return _plank_spot(sc, plank, top, mid, k["a"], float(sorted(body.extents_m)[1]), k["d"])


def bridge_figures(sc, use: dict) -> dict:
    a = use["args"]
    l, s_from, s_to = a["plank"], a["from"], a["to"]
    u = _span(sc, s_from, s_to)
    body = sc.bodies[l]
    d = sc.dirW(l, np.eye(3)[body.long_axis])
    P = hull_W(sc, l) @ u
    A, C = hull_W(sc, s_from) @ u, hull_W(sc, s_to) @ u
    top = body.faces[body.opposite_face(a["bottom"][1])] if "bottom" in a else \
        body.faces[body.opposite_face(sc.plan["design"]["objects"][l]["base_face"])]
    width = float(sorted(body.extents_m)[1])
    gap = float(C.min() - A.max())
    out = {"kind": "bridge", "plank": l, "from": s_from, "to": s_to,
           "gap_m": gap, "overlap_from_m": float(A.max() - P.min()),
           "overlap_to_m": float(P.max() - C.min()),
           "slope_rad": float(np.arcsin(min(1.0, abs(float(d[2]))))),
           "plank_length_m": float(body.extents_m[body.long_axis])}
    if "bottom" in a:                                   # sloped: it leans on an edge
        _, _, high, _, e = _sloped_geometry(sc, a)
        q = sc.W1(high, (e.p0_O + e.p1_O) / 2)
        k = leaning(sc, l, a["bottom"][1], a["end"][1], q, float(a.get("vehicle_mass", 0.0)),
                    float(a["friction"]))
        out["vehicle_spots"] = [_leaning_spot(sc, l, top, k)]
        return out
    # A level plank lies on both tops: with a vehicle over either ledge or between them, the
    # load's centre of mass stays between the plank's two bearings.
    lo, hi = max(float(P.min()), float(A.min())), min(float(P.max()), float(C.max()))
    centre = sc.W1(l, top.center_O)
    mid = centre + u * ((lo + hi) / 2 - float(centre @ u))
    out["vehicle_spots"] = [_plank_spot(sc, l, top, mid, hi - lo, width, u)]
    return out


def structure_figures(sc) -> dict | None:
    """The ``structure`` block of a plan: stairs, ramp or bridge figures, or None (a lever)."""
    for use in sc.plan["design"]["constraints"]:
        if use["template"] in ("level_bridge", "sloped_bridge"):
            return bridge_figures(sc, use)
        if use["template"] in ("ramp_plank", "raised_ramp"):
            return ramp_figures(sc, use)
    return stairs_figures(sc)


def _level_bridge(sc, a, label):
    t = sc.tol
    l, s_from, s_to = a["plank"], a["from"], a["to"]
    u = _span(sc, s_from, s_to)
    w = np.array([-u[1], u[0], 0.0])
    fig = bridge_figures(sc, {"args": a})
    body = sc.bodies[l]
    d = sc.dirW(l, np.eye(3)[body.long_axis])
    o = sc.plan["design"]["objects"][l]
    under = float(sc.W(l, body.faces[o["base_face"]].vertices_O)[:, 2].max())
    out = [Check(f"{label}: long axis along the span (1 - |cos|)", 1 - abs(float(d @ u)), "<=",
                 0.0, t.angle_rad),
           Check(f"{label}: {s_to}'s top at the plank's underside (m)",
                 abs(float(top_face(sc, s_to)[1][:, 2].max()) - under), "<=", 0.0, t.contact_m),
           Check(f"{label}: overlap on {s_from} (m)", fig["overlap_from_m"], ">=",
                 float(a["min_overlap"]), t.contact_m),
           Check(f"{label}: overlap on {s_to} (m)", fig["overlap_to_m"], ">=",
                 float(a["min_overlap"]), t.contact_m)]
    Pw = hull_W(sc, l) @ w
    for s in (s_from, s_to):
        Sw = hull_W(sc, s) @ w
        out.append(Check(f"{label}: plank's width on {s} (m inside)",
                         float(min(Pw.min() - Sw.min(), Sw.max() - Pw.max())), ">=", 0.0,
                         t.contact_m))
    return out


def leaning(sc, plank: str, bottom: str, end: str, up_point, vehicle_kg: float,
            mu: float) -> dict:
    """Figures of a plank leaning from a surface onto an edge, from the plan's numbers: the
    low end's corners, the direction up the plank, the distance from the low end to the edge
    along it, the overlap beyond, the slope, and the statics with the vehicle at the edge."""
    body = sc.bodies[plank]
    L = float(body.extents_m[body.long_axis])
    d = -sc.dirW(plank, body.faces[end].normal_O)
    corners = sc.W(plank, np.array(end_edge(body, bottom, end)))
    a = float((np.asarray(up_point) - corners.mean(axis=0)) @ d)
    W, V = body.mass_kg * sc.g, vehicle_kg * sc.g
    cos, sin = float(np.hypot(d[0], d[1])), float(d[2])
    # The statics of ``constraints.structure.leaning_plank``, the vehicle at the edge: the
    # edge takes F_e = N_e tan(slope) so the foot needs no friction; N_g must stay >= 0.
    N_e = cos * (W * L / 2 + V * a) / a if a > 0 else np.inf
    return {"corners": corners, "d": d, "a": a, "L": L, "overlap_m": L - a,
            "slope_rad": float(np.arcsin(np.clip(sin, -1.0, 1.0))),
            "edge_force_N": N_e, "foot_normal_N": W + V - N_e / cos,
            "edge_friction_ratio": sin / cos, "friction": mu}


def _leaning_checks(sc, label, k: dict, plank: str, bottom, z_low: float, up_point, u,
                    min_overlap: float, limit: float) -> list:
    t = sc.tol
    side = np.array([-u[1], u[0], 0.0])
    out = [Check(f"{label}: low end corner {i} on its surface (m)", abs(float(q[2]) - z_low),
                 "<=", 0.0, t.contact_m) for i, q in enumerate(k["corners"])]
    out += [Check(f"{label}: plank in the climb's vertical plane (|sin|)",
                  abs(float(k["d"] @ side)), "<=", 0.0, t.angle_rad),
            Check(f"{label}: rising towards the edge (sin)", float(k["d"][2]), ">=", 0.0,
                  t.angle_rad),
            Check(f"{label}: climbing the right way (cos)", float(k["d"] @ u), ">=", 0.0,
                  t.angle_rad),
            Check(f"{label}: slope (rad)", k["slope_rad"], "<=", limit, t.angle_rad),
            Check(f"{label}: upper edge on the plank's underside (m)",
                  abs(sc.plane_dist([plank, bottom], up_point)), "<=", 0.0, t.contact_m),
            Check(f"{label}: overlap beyond the upper edge (m)", k["overlap_m"], ">=",
                  min_overlap, t.contact_m),
            Check(f"{label}: edge friction needed / available (tan slope)",
                  k["edge_friction_ratio"], "<=", k["friction"], t.angle_rad),
            Check(f"{label}: edge past the plank's middle, the foot stays down (m)",
                  k["a"] - k["L"] / 2, ">=", 0.0, t.contact_m)]
    return out


def _sloped_geometry(sc, a):
    """Which support is low, which high, the high one's facing edge midpoint, the climb's
    direction (from the plan's numbers)."""
    s_from, s_to = a["from"], a["to"]
    u = _span(sc, s_from, s_to)
    (low, z_low), (high, _) = sorted(((s, float(top_face(sc, s)[1][:, 2].max()))
                                      for s in (s_from, s_to)), key=lambda t: t[1])
    rise = u if low == s_from else -u
    return low, z_low, high, rise, facing_edge(sc, high, -rise)[0]


def _sloped_bridge(sc, a, label):
    t = sc.tol
    l, bottom, end = a["plank"], a["bottom"], a["end"]
    low, z_low, high, rise, e = _sloped_geometry(sc, a)
    q = sc.W1(high, (e.p0_O + e.p1_O) / 2)
    mu = float(a["friction"])
    limit = min(float(a["max_slope"]), float(np.arctan(mu)))
    k = leaning(sc, l, bottom[1], end[1], q, float(a.get("vehicle_mass", 0.0)), mu)
    out = edge_on_face(sc, {"edge": [high, e.name], "face": bottom, "across": 1.0},
                        f"{label}: on {high}'s edge")
    out += min_distance(sc, {"a": high, "plane": bottom, "min": 0.0}, f"{label}: {high}")
    out += _leaning_checks(sc, label, k, l, bottom[1], z_low, q, rise,
                           float(a["min_overlap"]), limit)
    f, _ = top_face(sc, low)
    facing = float((hull_W(sc, low) @ rise).max())
    for i, p in enumerate(k["corners"]):
        out.append(Check(f"{label}: low end corner {i} on {low}'s top (m inside)",
                         sc.inside([low, f.name], p), ">=", 0.0, t.contact_m))
        out.append(Check(f"{label}: low end corner {i} in from {low}'s edge (m)",
                         facing - float(rise @ p), ">=", float(a["min_overlap"]), t.contact_m))
    return out


def facing_edge(sc, name: str, direction) -> tuple:
    """The edge of ``name``'s top face that faces ``direction`` (world), and its midpoint."""
    f, _ = top_face(sc, name)
    e = max((e for e in sc.bodies[name].edges.values() if f.name in e.faces),
            key=lambda e: float(sc.dirW(name, (e.p0_O + e.p1_O) / 2 - f.center_O)
                                @ np.asarray(direction, float)))
    return e, sc.W1(name, (e.p0_O + e.p1_O) / 2)


def _support_edge(sc, top: str, n: np.ndarray):
    """The front top edge (facing down the climb ``n``) of a raised ramp's support column
    and its midpoint."""
    return facing_edge(sc, top, -n + 0.0)


def _ramp_edge(sc, a) -> np.ndarray:
    """Where a ramp's plank bears: the target edge (a platform's: the wall plane's line at
    the target height, across the climb where the plank's centre is), or its support's edge."""
    n, w, wall = climb_frame(a["reach"])
    if "support" in a:
        return _support_edge(sc, a["support"], n)[1]
    centre = sc.W1(a["plank"], sc.bodies[a["plank"]].com_O)
    q = n * wall + w * float(w @ centre)
    return np.array([q[0], q[1], float(a["reach"]["height"])])


def ramp_figures(sc, use: dict) -> dict:
    a = use["args"]
    l = a["plank"]
    body = sc.bodies[l]
    h = float(a["reach"]["height"])
    n, _, x = climb_frame(a["reach"])
    q = _ramp_edge(sc, a)
    k = leaning(sc, l, a["bottom"][1], a["end"][1], q, float(a.get("vehicle_mass", 0.0)),
                float(a["friction"]))
    foot = k["corners"].mean(axis=0)
    top = body.faces[body.opposite_face(a["bottom"][1])]
    support = {"support": chain(sc, a["support"])[::-1],
               "support_top_m": float(q[2])} if "support" in a else {}
    return {"kind": "ramp", "plank": l, "height_m": h, "edge_x_m": float(q @ n), "wall_x_m": x,
            **support,
            "foot_x_m": float(foot @ n), "slope_rad": k["slope_rad"],
            "overlap_m": k["overlap_m"], "contact_from_foot_m": k["a"],
            "edge_friction_ratio": k["edge_friction_ratio"], "friction": k["friction"],
            "edge_force_N": k["edge_force_N"], "foot_normal_N": k["foot_normal_N"],
            "vehicle_spots": [_leaning_spot(sc, l, top, k)]}


def _raised_ramp(sc, a, label):
    t = sc.tol
    l, top = a["plank"], a["support"]
    h = float(a["reach"]["height"])
    n, _, x = climb_frame(a["reach"])
    e, q = _support_edge(sc, top, n)
    mu = float(a["friction"])
    limit = min(float(a["max_slope"]), float(np.arctan(mu)))
    k = leaning(sc, l, a["bottom"][1], a["end"][1], q, float(a.get("vehicle_mass", 0.0)), mu)
    T = top_face(sc, top)[1]
    out = [Check(f"{label}: support top under the target (m)", float(T[:, 2].max()), "<=", h,
                 t.contact_m),
           Check(f"{label}: support top within tolerance of the target (m)",
                 float(T[:, 2].max()), ">=", h - float(a["tolerance"]), t.contact_m),
           Check(f"{label}: support's top reaches the wall (m)", float((T @ n).max()), ">=",
                 x - float(a["tolerance"]), t.contact_m),
           Check(f"{label}: plank's upper end before the wall (m)",
                 float((hull_W(sc, l) @ n).max()), "<=", x, t.penetration_m)]
    out += edge_on_face(sc, {"edge": [top, e.name], "face": a["bottom"], "across": 1.0},
                         f"{label}: on {top}'s edge")
    for c in chain(sc, top):
        out += min_distance(sc, {"a": c, "plane": a["bottom"], "min": 0.0}, f"{label}: {c}")
    out += _leaning_checks(sc, label, k, l, a["bottom"][1], 0.0, q, n,
                           float(a["min_overlap"]), limit)
    m_v = float(a.get("vehicle_mass", 0.0))
    if m_v > 0:
        ends = sc.W(top, np.array([e.p0_O, e.p1_O]))
        plank_load = sc.plan["scene"]["objects"][l]["mass_kg"] + m_v
        for lv_p, lv_v in zip(stack_levels(sc, top, plank_load, ends),
                              stack_levels(sc, top, m_v)):
            out.append(Check(f"{label}: support stands with the plank's load on its edge: COM "
                             f"over {lv_p['object']}'s support (m)",
                             lv_p["margin_with_vehicle_m"], ">=", 0.0, t.check_slack))
            out.append(Check(f"{label}: support stands with a {m_v:g} kg vehicle on its top: "
                             f"COM over {lv_v['object']}'s support (m)",
                             lv_v["margin_with_vehicle_m"], ">=", 0.0, t.check_slack))
    return out


def _ramp_plank(sc, a, label):
    l = a["plank"]
    h = float(a["reach"]["height"])
    n, w, x = climb_frame(a["reach"])
    q = _ramp_edge(sc, a)
    mu = float(a["friction"])
    limit = min(float(a["max_slope"]), float(np.arctan(mu)))
    k = leaning(sc, l, a["bottom"][1], a["end"][1], q, float(a.get("vehicle_mass", 0.0)), mu)
    out = _leaning_checks(sc, label, k, l, a["bottom"][1], 0.0, q, n,
                          float(a["min_overlap"]), limit)
    spec = sc.plan["scene"]["objects"]
    for name, o in spec.items():
        if o.get("fixed") and name in sc.poses:
            V = hull_W(sc, name)
            if abs((V @ n).min() - x) < 1e-3 and abs(V[:, 2].max() - h) < 1e-3:
                P, Vw = hull_W(sc, l) @ w, V @ w
                out.append(Check(f"{label}: plank's width on {name} (m inside)",
                                 float(min(P.min() - Vw.min(), Vw.max() - P.max())),
                                 ">=", 0.0, sc.tol.contact_m))
    return out


VERIFIERS = {"stack_stable": _stack_stable, "stair_step": _stair_step,
             "stair_foot": _stair_foot, "stair_column": _stair_column,
             "level_bridge": _level_bridge, "sloped_bridge": _sloped_bridge,
             "ramp_plank": _ramp_plank, "raised_ramp": _raised_ramp}
