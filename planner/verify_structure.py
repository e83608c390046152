"""The independent re-check of stacks and stairs from a plan's numbers (see ``verify``): who
rests on whom is read from the design's ``support`` fields, heights and extents from the poses
(numpy), never from the solver's variables. ``stairs_figures`` is the plan's ``structure``
block: the steps, their rises and treads, the lane and each stack's stability margin.
"""
from __future__ import annotations

import numpy as np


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


def com_margin(sc, group: list[str], face_owner: str, face) -> float:
    """Smallest inward distance of the group's centre of mass, dropped vertically, from the
    edges of ``face`` (a face of ``face_owner``); negative outside."""
    spec = sc.plan["scene"]["objects"]
    m = np.array([spec[n]["mass_kg"] for n in group])
    c = sum(mi * sc.W1(n, sc.bodies[n].com_O) for mi, n in zip(m, group)) / m.sum()
    return sc.inside([face_owner, face.name], c)


def stack_levels(sc, top: str) -> list[dict]:
    """For each object of the column under ``top``, with everything from it up to ``top``:
    the COM margin on its own base face and on its support's top face."""
    col = chain(sc, top)
    out = []
    for i, c in enumerate(col):
        group = col[: i + 1]
        o = sc.plan["design"]["objects"][c]
        base = sc.bodies[c].faces[o["base_face"]]
        lvl = {"object": c, "carries": group[:-1][::-1], "on": o.get("support"),
               "margin_base_m": com_margin(sc, group, c, base)}
        s = o.get("support")
        if s not in (None, "ground"):
            lvl["margin_support_m"] = com_margin(sc, group, s, top_face(sc, s)[0])
        out.append(lvl)
    return out


def _stack_stable(sc, a, label, Check):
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
    steps = step_order(sc.plan)
    if not steps:
        return None
    out, lane = [], [-np.inf, np.inf]
    above = float(steps[0][1]["reach"]["height"])
    riser_x = float(steps[0][1]["reach"]["at"]["x"])     # the first step's: the wall plane
    for top, a in steps:
        col = chain(sc, top)
        _, T = top_face(sc, top)
        z = float(T[:, 2].max())
        lane = [max(lane[0], float(T[:, 1].min())), min(lane[1], float(T[:, 1].max()))]
        x_lo, x_hi = float(T[:, 0].min()), float(T[:, 0].max())
        out.append({"top": top, "column": col[::-1], "height_m": z, "rise_m": above - z,
                    "tread_m": (riser_x or 0.0) - x_lo, "gap_to_riser_m": (riser_x or 0.0) - x_hi,
                    "front_x_m": x_lo,
                    "column_front_x_m": float(min(hull_W(sc, c)[:, 0].min() for c in col)),
                    "column_back_x_m": float(max(hull_W(sc, c)[:, 0].max() for c in col)),
                    "stability": stack_levels(sc, top)})
        above = z
        riser_x = None        # set by the next step: its riser is in this column
        out[-1]["_col"] = col
    for k in range(1, len(out)):
        z = out[k]["height_m"]
        prev = [q for q in out[k - 1]["_col"] if float(top_face(sc, q)[1][:, 2].max())
                > z + sc.tol.contact_m]
        riser = min(prev, key=lambda q: float(top_face(sc, q)[1][:, 2].max()))
        front = out[k - 1]["column_front_x_m"]
        x_riser = float(hull_W(sc, riser)[:, 0].min())
        T = top_face(sc, out[k]["top"])[1]
        out[k]["tread_m"] = front - out[k]["front_x_m"]
        out[k]["gap_to_riser_m"] = x_riser - float(T[:, 0].max())
        out[k]["riser"] = riser
    for s in out:
        s.pop("_col")
    margins = [lv[k] for s in out for lv in s["stability"] for k in ("margin_base_m",
                                                                   "margin_support_m") if k in lv]
    return {"kind": "stairs", "steps": out, "first_rise_m": above,
            "lane_m": lane, "lane_width_m": lane[1] - lane[0],
            "min_stability_margin_m": float(min(margins))}


def _stair_step(sc, a, label, Check):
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
    if k == 0:
        out.append(Check(f"{label}: column before the wall plane (m)", s["column_back_x_m"],
                         "<=", float(a["reach"]["at"]["x"]), t.penetration_m))
        out.append(Check(f"{label}: top step under the sill (m)", s["height_m"], "<=",
                         above, t.contact_m))
    else:
        out.append(Check(f"{label}: column in front of the step above (m)",
                         fig[k - 1]["column_front_x_m"] - s["column_back_x_m"], ">=", 0.0,
                         t.penetration_m))
    lane = [max(float(top_face(sc, n)[1][:, 1].min()) for n in steps[: k + 1]),
            min(float(top_face(sc, n)[1][:, 1].max()) for n in steps[: k + 1])]
    out.append(Check(f"{label}: lane over every tread so far (m wide)", lane[1] - lane[0],
                     ">=", float(a["min_width"]), t.contact_m))
    return out


def _stair_column(sc, a, label, Check):
    """The box stands before the wall and in front of the step above it: the step whose
    column is next towards the wall from the box's own column."""
    b = a["object"]
    steps = [s for s, _ in step_order(sc.plan)]
    mine = next((k for k, s in enumerate(steps) if b in chain(sc, s)), None)
    back = float(hull_W(sc, b)[:, 0].max())
    if not mine:     # the wall column (or a column that never became a step)
        if mine is None and steps:
            mine = len(steps)
        else:
            return [Check(f"{label}: before the wall plane (m)", back, "<=",
                          float(a["reach"]["at"]["x"]), sc.tol.penetration_m)]
    front = min(float(hull_W(sc, q)[:, 0].min()) for q in chain(sc, steps[mine - 1]))
    return [Check(f"{label}: in front of the step above (m)", front - back, ">=", 0.0,
                  sc.tol.penetration_m)]


def _stair_foot(sc, a, label, Check):
    fig = stairs_figures(sc)
    return [Check(f"{label}: first rise from the ground (m)", fig["first_rise_m"], "<=",
                  float(a["max_rise"]), sc.tol.contact_m)]


def structure_figures(sc) -> dict | None:
    """The ``structure`` block of a plan: stairs, ramp or bridge figures, or None (a lever)."""
    return stairs_figures(sc)


VERIFIERS = {"stack_stable": _stack_stable, "stair_step": _stair_step,
             "stair_foot": _stair_foot, "stair_column": _stair_column}
