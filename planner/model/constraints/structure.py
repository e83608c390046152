"""Structures a vehicle climbs or crosses (DESIGN §2, §5; seed 002 §2.1): stacks of boxes,
stairs, ramps and bridges.

Stacks and stairs are written so that, for boxes on fixed base faces and quarter turns, every
residual is affine in the variables (heights are constants fixed by the discrete choices, the
(u, v) of each box enter linearly): the search then solves the node as a linear program
(``solve.solve_linear``). A height condition is a constant: when it fails no solve is needed
(the cheap necessary conditions the search tries first).
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from ...core.geometry import climb_frame
from ...core.tolerances import TOL
from ...inputs.domain import TYPES
from ...physics.shared_geometry import end_edge
from ..continuous import Residual, length_residual
from .base import Feature, Template
from .clearance import corners_beyond_plane
from .contact import EdgeOnFace, add_inside, plane_distance


def is_constant(R) -> bool:
    return isinstance(R, ca.DM) or (isinstance(R, ca.SX) and R.is_constant())


def along(model, name: str, direction, side: int, vertices=None):
    """The largest (side=+1) or smallest (side=-1) coordinate along the unit ``direction``
    (numpy) of the object's hull corners (or of ``vertices``, object frame). Affine in the
    pose when its rotation is constant (the extreme corner is then known); else a max."""
    R, p = model.pose(name)
    V = model.problem.object(name).body.mesh.convex_hull.vertices if vertices is None \
        else np.asarray(vertices)
    d = np.asarray(direction, float)
    if is_constant(R):
        Rn = np.array(ca.DM(R))
        vals = V @ (Rn.T @ d)
        i = int(np.argmax(side * vals))
        return float(vals[i]) + ca.dot(ca.DM(d), p)
    out = None
    for v in V:
        c = ca.dot(ca.DM(d), R @ ca.DM(v) + p)
        out = c if out is None else (ca.fmax(out, c) if side > 0 else ca.fmin(out, c))
    return out


def top_face_along(model, name: str, direction, side: int):
    """``along`` the unit ``direction`` over the corners of the object's top face."""
    face, _ = model.top_of(name)
    return along(model, name, direction, side,
                 model.problem.object(name).body.faces[face].vertices_O)


def group_com(model, names: list[str]):
    m = [model.problem.object(n).mass_kg for n in names]
    tot = float(sum(m))
    c = sum((mi / tot) * model.point_W(n, model.problem.object(n).body.com_O)
            for mi, n in zip(m, names))
    return c, tot


def const(v: float) -> ca.SX:
    return ca.SX(float(v))


class StackStable(Template):
    """The seed's COM-face constraint for stacks: for every object of the column under
    ``object`` (itself included), the centre of mass of it and everything it carries projects
    inside the face it rests on and inside the top face of its support — so inside their
    contact region — by ``margin``. Added each time the column grows, so every stage of the
    build stands, not only the finished stack."""
    NAME = "stack_stable"
    ARGS = {"object": "object", "margin": "number"}
    OPTIONAL = {"margin": 0.0}

    @classmethod
    def build(cls, model, args, label):
        margin = float(args.get("margin", 0.0))
        for c in model.column(args["object"]):
            group = [c] + model.supported_by(c)
            com, _ = group_com(model, group)
            pl = model.placements[c]
            add_inside(model, label, Feature(c, pl.face), com, f"COM over {c}'s base",
                       margin)
            if pl.support != "ground":
                add_inside(model, label, Feature(pl.support, model.top_of(pl.support)[0]), com,
                           f"COM over {pl.support}'s top", margin)


def _vehicle_stable(model, label: str, top: str, m_v: float, points=None,
                    what: str = "the vehicle at tread corner") -> None:
    """The column under ``top`` stands with a vehicle of mass ``m_v`` anywhere on its tread:
    the centre of mass of each level's load plus the vehicle stays inside that level's base
    face and its support's top face. The combined centre of mass is affine in where the
    vehicle stands and the faces are convex, so the tread's corners are the cases to check.
    ``points``: other places for the extra mass (a plank's edge load)."""
    if m_v <= 0:
        return
    face, _ = model.top_of(top)
    corners = points if points is not None else [
        model.point_W(top, v) for v in model.problem.object(top).body.faces[face].vertices_O]
    col = model.column(top)
    for i, c in enumerate(col):
        com, m = group_com(model, col[: i + 1])
        pl = model.placements[c]
        faces = [Feature(c, pl.face)]
        if pl.support != "ground":
            faces.append(Feature(pl.support, model.top_of(pl.support)[0]))
        for k, q in enumerate(corners):
            both = (m * com + m_v * q) / (m + m_v)
            for f in faces:
                add_inside(model, label, f, both, f"COM with {what} {k}, over {f}")


def _rise_limits(model, reach: dict, max_rise: float):
    """The height window for the next step's top: under the previous step (the window sill
    for the first) by more than nothing and at most ``max_rise``."""
    if model.steps:
        above = model.top_of(model.steps[-1])[1]
        return above, above - TOL.contact_m, above - max_rise
    h = float(reach["height"])
    return h, h, h - max_rise


def steps_below(z: float, max_rise: float) -> int:
    """How many more steps a step at height ``z`` needs below it: the least k with
    z - k * max_rise <= max_rise."""
    return max(0, int(np.ceil(z / max_rise - 1.0 - 1e-9)))


def descent(z: float, max_rise: float) -> float:
    """The least total column height the steps below a step at height ``z`` need: the j-th
    of ``steps_below`` at least z - j * max_rise high."""
    return float(sum(z - j * max_rise for j in range(1, steps_below(z, max_rise) + 1)))


def _unused(model) -> list:
    return [o for o in model.problem.objects if not o.fixed and o.name not in model.placements]


def _spare(model) -> float:
    """The most height the objects not yet used could add: each stood on its longest side."""
    return sum(float(max(o.body.extents_m)) for o in _unused(model))


class ColumnReach(Template):
    """A cheap necessary condition on a column under construction (a constant: no solve): it
    can still reach the next step's height window with every box not yet used stacked on it,
    and it is not already above the window (stacking only adds height)."""
    NAME = "column_reach"
    ARGS = {"top": "object", "reach": "reach", "max_rise": "number"}
    PRUNE = True

    @classmethod
    def label_in(cls, model, args):
        _, z = model.top_of(args["top"])
        free = _unused(model)
        low = min((float(min(o.body.extents_m)) for o in free), default=np.inf)
        return (f"column_reach[{args['top']} at {z:.6g} m, under "
                f"{model.steps[-1] if model.steps else 'the sill'}, {len(free)} unused, spare "
                f"{_spare(model):.6g} m, lowest {low:.6g} m]")

    @classmethod
    def build(cls, model, args, label):
        _, z = model.top_of(args["top"])
        r = float(args["max_rise"])
        _, hi, lo = _rise_limits(model, args["reach"], r)
        spare = _spare(model)
        model.add(length_residual(label, "column top height", const(z), "<=", hi))
        # What the unused boxes must still add: this column up to its window, and below it a
        # step at least every max_rise down to the ground (``descent``).
        need = max(0.0, lo - z) + descent(max(z, lo), r)
        model.add(length_residual(label, "height the unused boxes could add, less what the "
                                  "column and the steps below it need", const(spare - need),
                                  ">=", 0.0))
        # Each step still needed below takes a box of its own, and the lowest a box no
        # higher than max_rise on some face.
        k = steps_below(max(z, lo), r)
        free = _unused(model)
        model.add(Residual(label, "unused boxes less the steps still needed below",
                           const(len(free) - k), ">=", 0.0, "", 1.0))
        if k:
            low = min((float(min(o.body.extents_m)) for o in free), default=np.inf)
            model.add(length_residual(label, "lowest height an unused box can stand at (for "
                                      "the first step)", const(min(low, 1e3)), "<=", r))


class StairColumn(Template):
    """A box of the column under construction stands before the wall plane and in front of
    every box of the step above (the columns are built wall first, each in front of the last),
    along the climb (``climb_frame``: +x unless the reach has a ``facing``)."""
    NAME = "stair_column"
    ARGS = {"object": "object", "reach": "reach"}

    @classmethod
    def label_in(cls, model, args):
        return (f"stair_column[{args['object']} before "
                f"{model.steps[-1] if model.steps else 'the wall'}]")

    @classmethod
    def build(cls, model, args, label):
        b = args["object"]
        n, _, wall = climb_frame(args["reach"])
        back = along(model, b, n, +1)
        if not model.steps:
            model.add(length_residual(label, f"{b} before the wall plane", back, "<=", wall))
            return
        for q in model.column(model.steps[-1]):
            model.add(length_residual(label, f"{b} in front of {q}",
                                      along(model, q, n, -1) - back, ">=", 0.0))


class StairStep(Template):
    """The column under ``top`` becomes the next step down (the first one against the wall):
    its top rises at most ``max_rise`` to the step above (the window sill at ``reach.height``
    for the first), its tread is at least ``min_tread`` deep and ends within ``tolerance`` of
    the riser above it (the wall plane for the first), the column stands in front of the one
    above (no box of it beyond the riser), and a lane ``min_width`` wide runs over every
    tread. Depths are along the climb, the lane across it (``climb_frame``)."""
    NAME = "stair_step"
    ARGS = {"top": "object", "reach": "reach", "max_rise": "number", "min_tread": "number",
            "min_width": "number", "tolerance": "number", "vehicle_mass": "number"}
    OPTIONAL = {"vehicle_mass": 0.0}

    @classmethod
    def label_in(cls, model, args):
        return f"stair_step[{args['top']} under {model.steps[-1] if model.steps else 'the sill'}]"

    @classmethod
    def build(cls, model, args, label):
        top = args["top"]
        _, z = model.top_of(top)
        tol = float(args["tolerance"])
        _, hi, lo = _rise_limits(model, args["reach"], float(args["max_rise"]))
        model.add(length_residual(label, "step top height", const(z), "<=", hi))
        model.add(length_residual(label, "step top height", const(z), ">=", lo))
        if model.dead is not None:
            return
        n, w, wall = climb_frame(args["reach"])
        tread_front = top_face_along(model, top, n, -1)
        tread_back = top_face_along(model, top, n, +1)
        # No box of the column behind the riser or the wall: ``stair_column`` holds that for
        # each box as it is placed.
        if not model.steps:
            model.add(length_residual(label, "tread reaches the wall", tread_back, ">=",
                                      wall - tol))
            model.add(length_residual(label, "tread depth", wall - tread_front, ">=",
                                      float(args["min_tread"]), TOL.margin_m))
        else:
            prev = model.column(model.steps[-1])
            # The riser right above this tread: the lowest object of the column above whose
            # top is higher than this step (the ones lower stand beside this column).
            riser = min((q for q in prev if model.top_of(q)[1] > z + TOL.contact_m),
                        key=lambda q: model.top_of(q)[1])
            for q in prev:
                model.add(length_residual(label, f"tread depth to {q}", along(model, q, n, -1)
                                          - tread_front, ">=", float(args["min_tread"]),
                                          TOL.margin_m))
            model.add(length_residual(label, f"gap from the tread to the riser {riser}",
                                      along(model, riser, n, -1) - tread_back, "<=", tol))
        if "lane.lo" not in model.named:
            # The lane's edges, across the climb, relative to the scene box's centre; sampled
            # within the box's half extent across it.
            c, half = model.scene_frame()
            c_w, half_w = c @ w[:2], np.abs(w[:2]) @ half
            model.named["lane.lo"] = c_w + model.new_var("lane.lo", -half_w, half_w,
                                                         search=True)
            model.named["lane.hi"] = c_w + model.new_var("lane.hi", -half_w, half_w,
                                                         search=True)
            model.add(length_residual(label, "lane width", model.named["lane.hi"]
                                      - model.named["lane.lo"], ">=", float(args["min_width"]),
                                      TOL.margin_m))
        model.add(length_residual(label, "tread covers the lane (left)",
                                  model.named["lane.lo"] - top_face_along(model, top, w, -1),
                                  ">=", 0.0))
        model.add(length_residual(label, "tread covers the lane (right)",
                                  top_face_along(model, top, w, +1) - model.named["lane.hi"],
                                  ">=", 0.0))
        _vehicle_stable(model, label, top, float(args.get("vehicle_mass", 0.0)))
        model.steps.append(top)


class StairFoot(Template):
    """The lowest step is at most ``max_rise`` above the ground (a constant)."""
    NAME = "stair_foot"
    ARGS = {"max_rise": "number"}

    @classmethod
    def label_in(cls, model, args):
        return f"stair_foot[{model.steps[-1] if model.steps else ''}]"

    @classmethod
    def build(cls, model, args, label):
        if not model.steps:
            raise ValueError("stair_foot needs a step (use it after stair_step)")
        z = model.top_of(model.steps[-1])[1]
        model.add(length_residual(label, "first rise from the ground", const(z), "<=",
                                  float(args["max_rise"])))


# --- planks: bridges and ramps --------------------------------------------------------------

def ledge_under(model, s: str) -> str:
    """The fixed object at the bottom of the stack ``s`` stands in (``s`` itself if fixed)."""
    while model.placements.get(s) and model.placements[s].kind != "fixed":
        s = model.placements[s].support
    return s


def span_direction(model, a: str, c: str) -> np.ndarray:
    """Horizontal unit vector from the fixed object under ``a`` towards the one under ``c``
    (the ledges of a bridge): fixed, so the choice of facing edges is a constant."""
    d = np.asarray(model.problem.object(ledge_under(model, c)).p_WO
                   - model.problem.object(ledge_under(model, a)).p_WO, float)
    d[2] = 0.0
    n = np.linalg.norm(d)
    if n < 1e-9:
        raise ValueError(f"{a} and {c} stand over one another: no span between them")
    return d / n


def _ledge_gap(model, a: str, c: str, u: np.ndarray) -> float:
    """The horizontal gap between the two fixed ledges under a and c, along u, less the most
    that boxes stacked on them could overhang (each at most half its longest side past what it
    rests on, with its centre of mass over it)."""
    ends = [ledge_under(model, a), ledge_under(model, c)]
    la, lc = (model.problem.object(s) for s in ends)
    xa = float(np.max((la.body.vertices_O @ la.R_WO.T + la.p_WO) @ u))
    xc = float(np.min((lc.body.vertices_O @ lc.R_WO.T + lc.p_WO) @ u))
    boxes = sum(float(max(o.body.extents_m)) / 2 for o in model.problem.objects
                if TYPES["box"](o) and (o.name not in model.placements
                                        or model.placements[o.name].kind == "on"))
    return xc - xa - boxes


class PlankLength(Template):
    """A cheap necessary condition (a constant): the plank is long enough to span the gap
    between the two ledges with ``min_overlap`` on each, even if every box there overhangs
    the gap as far as it could."""
    NAME = "plank_length"
    ARGS = {"plank": "object", "from": "object", "to": "object", "min_overlap": "number"}
    PRUNE = True

    @classmethod
    def label_in(cls, model, args):
        u = span_direction(model, args["from"], args["to"])
        return (f"plank_length[{args['plank']} over {args['from']}-{args['to']}, gap "
                f"{_ledge_gap(model, args['from'], args['to'], u):.6g} m]")

    @classmethod
    def build(cls, model, args, label):
        u = span_direction(model, args["from"], args["to"])
        body = model.problem.object(args["plank"]).body
        L = float(body.extents_m[body.long_axis])
        model.add(length_residual(label, "plank length less the overlaps", const(
            L - 2 * float(args["min_overlap"])), ">=",
            _ledge_gap(model, args["from"], args["to"], u)))


class LevelBridge(Template):
    """A plank lying flat on the top of ``from`` (its placement) and on the top of ``to``,
    which must stand exactly as high (a constant), its long axis along the span, resting at
    least ``min_overlap`` on each and its whole width on both. Affine: the LP path."""
    NAME = "level_bridge"
    ARGS = {"plank": "object", "from": "object", "to": "object", "min_overlap": "number"}

    @classmethod
    def build(cls, model, args, label):
        l, a, c = args["plank"], args["from"], args["to"]
        u = span_direction(model, a, c)
        w = np.array([-u[1], u[0], 0.0])
        _, za = model.top_of(a)
        _, zc = model.top_of(c)
        R, _ = model.pose(l)
        body = model.problem.object(l).body
        if not is_constant(R):
            raise ValueError("level_bridge needs the plank placed with a fixed turn")
        d = np.array(ca.DM(R)) @ np.eye(3)[body.long_axis]
        model.add(length_residual(label, "plank's long axis off the span (1 - |cos|)",
                                  const(1.0 - abs(float(d @ u))), "<=", TOL.angle_rad))
        model.add(length_residual(label, f"height of {c}'s top less {a}'s", const(zc - za),
                                  "==", 0.0))
        if model.dead is not None:
            return
        om = float(args["min_overlap"])
        model.add(length_residual(label, f"overlap on {a}", along(model, a, u, +1)
                                  - along(model, l, u, -1), ">=", om, TOL.margin_m))
        model.add(length_residual(label, f"overlap on {c}", along(model, l, u, +1)
                                  - along(model, c, u, -1), ">=", om, TOL.margin_m))
        for s in (a, c):
            model.add(length_residual(label, f"plank's width on {s} (left)",
                                      along(model, l, w, -1) - along(model, s, w, -1), ">=",
                                      0.0))
            model.add(length_residual(label, f"plank's width on {s} (right)",
                                      along(model, s, w, +1) - along(model, l, w, +1), ">=",
                                      0.0))
        mid = (along(model, l, u, +1) + along(model, c, u, -1)) / 2
        centre = model.point_W(l, body.faces[model.placements[l].face].center_O)
        model.contacts.append({"a": l, "a_feature": f"face {model.placements[l].face}",
                               "b": c, "b_feature": f"face {model.top_of(c)[0]}",
                               "point": centre + ca.DM(u) * (mid - ca.dot(ca.DM(u), centre))})


def facing_edge(model, s: str, u: np.ndarray, side: int) -> str:
    """The edge of ``s``'s top face that faces along ``side * u`` (its rotation constant)."""
    top, _ = model.top_of(s)
    body = model.problem.object(s).body
    R = np.array(ca.DM(model.pose(s)[0]))
    f = body.faces[top]
    edges = [e for e in body.edges.values() if top in e.faces]
    return max(edges, key=lambda e: side * float((R @ ((e.p0_O + e.p1_O) / 2 - f.center_O)) @ u)
               ).name


def leaning_plank(model, label: str, plank: str, bottom, end, u: np.ndarray, z_low: float,
                  up_point, min_overlap: float, slope_limit: float) -> dict:
    """The conditions shared by a ramp and a sloped bridge: a plank whose ``end`` rests on a
    horizontal surface at ``z_low`` and whose underside bears on a horizontal edge higher up
    (``up_point`` on it), the plank rising along ``u``. Returns the symbols the caller adds
    its own conditions on (the low end's corners, the plank's direction, the edge's position
    along it)."""
    body = model.problem.object(plank).body
    L = float(body.extents_m[body.long_axis])
    d = -model.dir_W(plank, body.faces[end.name].normal_O)      # from the low end upwards
    corners = [model.point_W(plank, v) for v in end_edge(body, bottom.name, end.name)]
    for i, q in enumerate(corners):
        model.add(length_residual(label, f"low end corner {i} on its surface (height)", q[2],
                                  "==", z_low))
    side = np.array([-u[1], u[0], 0.0])
    model.add(length_residual(label, "plank in the climb's vertical plane (sin)",
                              ca.dot(d, ca.DM(side)), "==", 0.0))
    model.add(length_residual(label, "climbing the right way (cos)", ca.dot(d, ca.DM(u)), ">=",
                              0.0))
    model.add(length_residual(label, "slope (sin)", d[2], ">=", 0.0))
    model.add(length_residual(label, "slope (sin)", d[2], "<=", float(np.sin(slope_limit)),
                              TOL.margin_m))
    model.add(length_residual(label, "upper edge on the plank's underside",
                              plane_distance(model, bottom, up_point), "==", 0.0))
    low_mid = (corners[0] + corners[1]) / 2
    a = ca.dot(up_point - low_mid, d)           # from the low end to the edge, along the plank
    model.add(length_residual(label, "plank beyond the upper edge (overlap)", L - a, ">=",
                              min_overlap, TOL.margin_m))
    model.add(length_residual(label, "upper edge past the low end", a, ">=", 0.1 * L))
    # Statics in the climb's plane. The edge pushes square to the plank (N_e) and can hold
    # friction along it (F_e); the foot's surface gives N_g and F_g. Moments about the foot
    # fix N_e; with tan(slope) <= friction (the slope limit) the edge can take
    # F_e = N_e tan(slope), which leaves the foot no horizontal force at all, and then the
    # foot stays down (N_g >= 0) whenever the edge is past the plank's middle, whatever the
    # vehicle's place between foot and edge. Sufficient, and simple: neither end slides.
    model.add(length_residual(label, "edge past the plank's middle (the foot stays down)", a,
                              ">=", L / 2, TOL.margin_m))
    return {"corners": corners, "d": d, "a": a, "L": L}


def plank_on_edge(model, label: str, args: dict, owner: str, below: list[str],
                  rise: np.ndarray, z_low: float):
    """A plank (``args``: plank, bottom, end, max_slope, min_overlap, friction) leaning from a
    surface at ``z_low`` onto the top edge of ``owner`` that faces down the climb ``rise``:
    that edge on the plank's underside and across it, no corner of ``below`` above the
    underside, and ``leaning_plank``'s conditions with the slope within the friction angle.
    Returns ``leaning_plank``'s symbols and the edge."""
    e = facing_edge(model, owner, -rise, +1)
    EdgeOnFace.build(model, {"edge": Feature(owner, e, "edge"), "face": args["bottom"],
                             "across": 1.0}, label)
    for c in below:
        corners_beyond_plane(model, label, c, args["bottom"], 0.0, f"of {c} under the plank")
    edge = model.problem.object(owner).body.edges[e]
    q = model.point_W(owner, (edge.p0_O + edge.p1_O) / 2)
    limit = min(float(args["max_slope"]), float(np.arctan(float(args["friction"]))))
    return leaning_plank(model, label, args["plank"], args["bottom"], args["end"], rise, z_low,
                         q, float(args["min_overlap"]), limit), edge


class SlopedBridge(Template):
    """A plank from the top of the lower support up onto the facing top edge of the higher:
    its end resting on the lower one's top at least ``min_overlap`` in from that support's
    facing edge, its underside on the higher one's edge with at least ``min_overlap`` beyond,
    neither support above the plank, its slope at most ``max_slope`` and not sliding (the
    slope within the friction angle, the edge past the plank's middle; see ``leaning_plank``).
    ``vehicle_mass`` only enters the plan's figures."""
    NAME = "sloped_bridge"
    ARGS = {"plank": "object", "bottom": "face", "end": "face", "from": "object", "to": "object",
            "max_slope": "number", "min_overlap": "number", "friction": "number",
            "vehicle_mass": "number"}
    OPTIONAL = {"vehicle_mass": 0.0}

    @classmethod
    def label(cls, args):
        return f"sloped_bridge[{args['bottom']}, {args['end'].name} down, on {args['from']}, " \
               f"{args['to']}]"

    @classmethod
    def build(cls, model, args, label):
        a, c = args["from"], args["to"]
        u = span_direction(model, a, c)
        (low, z_low), (high, _) = sorted(((s, model.top_of(s)[1]) for s in (a, c)),
                                         key=lambda t: t[1])
        rise = u if low == a else -u               # the plank climbs from low to high
        k, _ = plank_on_edge(model, label, args, high, [high], rise, z_low)
        top, _ = model.top_of(low)
        facing = along(model, low, rise, +1)
        for i, p in enumerate(k["corners"]):
            add_inside(model, label, Feature(low, top), p, f"low end corner {i} on {low}")
            model.add(length_residual(label, f"low end corner {i} in from {low}'s edge",
                                      facing - ca.dot(ca.DM(rise), p), ">=",
                                      float(args["min_overlap"]), TOL.margin_m))


def platform_at(problem, reach: dict) -> str | None:
    """The fixed object whose front top edge is the ramp's target edge (its nearest point
    along the climb on the wall plane, its top at ``reach.height``, within a millimetre), if
    the scene has one."""
    n, _, wall = climb_frame(reach)
    h = float(reach["height"])
    for o in problem.objects:
        if o.fixed and o.R_WO is not None:
            V = o.body.vertices_O @ o.R_WO.T + o.p_WO
            if abs((V @ n).min() - wall) < 1e-3 and abs(V[:, 2].max() - h) < 1e-3:
                return o.name
    return None


class RampPlank(Template):
    """A plank from the ground up onto the edge where the wall plane meets ``z = reach.height``
    (a platform's front edge): its end on the ground, its underside on the edge with at least
    ``min_overlap`` beyond it, climbing along the reach's direction (``climb_frame``), its
    slope at most ``max_slope`` and not sliding (``tan(slope) <= friction`` and the edge past
    the plank's middle: see ``leaning_plank``). ``vehicle_mass`` only enters the plan's figures."""
    NAME = "ramp_plank"
    ARGS = {"plank": "object", "bottom": "face", "end": "face", "reach": "reach",
            "max_slope": "number", "min_overlap": "number", "friction": "number",
            "vehicle_mass": "number"}
    OPTIONAL = {"vehicle_mass": 0.0}

    @classmethod
    def label(cls, args):
        return f"ramp_plank[{args['bottom']}, {args['end'].name} down]"

    @classmethod
    def build(cls, model, args, label):
        l = args["plank"]
        body = model.problem.object(l).body
        L = float(body.extents_m[body.long_axis])
        h = float(args["reach"]["height"])
        n, w, wall = climb_frame(args["reach"])
        mu = float(args["friction"])
        limit = min(float(args["max_slope"]), float(np.arctan(mu)))
        # A cheap necessary condition: the plank must reach the edge within the slope limit.
        model.add(length_residual(label, "plank length at the steepest slope, less the overlap",
                                  const((L - float(args["min_overlap"])) * np.sin(limit)), ">=",
                                  h))
        if model.dead is not None:
            return
        centre = model.point_W(l, body.com_O)
        # The edge's point in the plank's vertical plane: on the wall plane, across the climb
        # where the plank's centre is.
        across = ca.dot(ca.DM(w), centre)
        q = ca.vertcat(n[0] * wall + w[0] * across, n[1] * wall + w[1] * across, h)
        deck = platform_at(model.problem, args["reach"])
        # Something must be there to lean on: a fixed object with that front top edge (for a
        # bare target, such as a window sill, the ramp domain raises a support of boxes).
        model.add(length_residual(label, "a fixed object's front top edge at the target "
                                  "(1 if there is one)", const(float(deck is not None)), "==",
                                  1.0))
        if deck is not None:
            # The plank lands on the platform: its whole width within the platform's.
            o = model.problem.object(deck)
            ys = (o.body.vertices_O @ o.R_WO.T + o.p_WO) @ w
            model.add(length_residual(label, f"plank's width on {deck} (left)",
                                      along(model, l, w, -1), ">=", float(ys.min())))
            model.add(length_residual(label, f"plank's width on {deck} (right)",
                                      along(model, l, w, +1), "<=", float(ys.max())))
        leaning_plank(model, label, l, args["bottom"], args["end"], n, 0.0,
                      q, float(args["min_overlap"]), limit)
        model.contacts.append({"a": l, "a_feature": f"face {args['bottom'].name}", "b": "ground",
                               "b_feature": "plane z=0", "point": centre})


class SupportHeight(Template):
    """A cheap necessary condition (constants) on a support column under construction: not
    above ``reach.height``, and able to reach ``tolerance`` below it with every unused box
    stood on its longest side on it."""
    NAME = "support_height"
    ARGS = {"top": "object", "reach": "reach", "tolerance": "number"}
    PRUNE = True

    @classmethod
    def label_in(cls, model, args):
        _, z = model.top_of(args["top"])
        return f"support_height[{args['top']} at {z:.6g} m, spare {_spare(model):.6g} m]"

    @classmethod
    def build(cls, model, args, label):
        _, z = model.top_of(args["top"])
        h = float(args["reach"]["height"])
        model.add(length_residual(label, "support top height", const(z), "<=", h))
        model.add(length_residual(label, "support top with every unused box on it",
                                  const(z + _spare(model)), ">=", h - float(args["tolerance"])))


class RaisedRamp(Template):
    """A plank from the ground onto the front top edge of a column of boxes that stands
    against the wall plane (``climb_frame``) with its top within ``tolerance`` below
    ``reach.height`` (a bare target such as a window sill): the plank's underside on that edge
    with at least ``min_overlap`` beyond it and its upper end before the wall, no box of the
    column above the plank's underside, and the leaning conditions of a ramp."""
    NAME = "raised_ramp"
    ARGS = {"plank": "object", "bottom": "face", "end": "face", "support": "object",
            "reach": "reach", "max_slope": "number", "min_overlap": "number",
            "friction": "number", "tolerance": "number", "vehicle_mass": "number"}
    OPTIONAL = {"vehicle_mass": 0.0}

    @classmethod
    def label(cls, args):
        return f"raised_ramp[{args['bottom']}, {args['end'].name} down, on {args['support']}]"

    @classmethod
    def build(cls, model, args, label):
        l, top = args["plank"], args["support"]
        h = float(args["reach"]["height"])
        n, _, wall = climb_frame(args["reach"])
        tol = float(args["tolerance"])
        _, z = model.top_of(top)
        model.add(length_residual(label, "support top height", const(z), "<=", h))
        model.add(length_residual(label, "support top height", const(z), ">=", h - tol))
        if model.dead is not None:
            return
        model.add(length_residual(label, "support's top reaches the wall",
                                  top_face_along(model, top, n, +1), ">=", wall - tol))
        _, edge = plank_on_edge(model, label, args, top, model.column(top), n, 0.0)
        model.add(length_residual(label, "plank's upper end before the wall",
                                  along(model, l, n, +1), "<=", wall))
        # The support carries the plank: with the edge's friction taking F_e = N_e tan(slope)
        # (``leaning_plank``) the plank's load on the edge is vertical, (W L/2 + V a) / a, at
        # most W + V since the edge is past the middle. The column stands with that load at
        # the edge's ends, and with the vehicle on its top (the landing).
        m_v = float(args.get("vehicle_mass", 0.0))
        load = model.problem.object(l).mass_kg + m_v
        _vehicle_stable(model, label, top, load,
                        [model.point_W(top, edge.p0_O), model.point_W(top, edge.p1_O)],
                        "the plank's load at the edge's end")
        _vehicle_stable(model, label, top, m_v)
