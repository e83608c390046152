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

from ..model import length_residual
from ..tolerances import TOL
from . import Feature, Template
from .contact import add_inside


def is_constant(R) -> bool:
    return isinstance(R, ca.DM) or (isinstance(R, ca.SX) and R.is_constant())


def extreme(model, name: str, axis: int, side: int, vertices=None):
    """The largest (side=+1) or smallest (side=-1) world coordinate along ``axis`` of the
    object's hull corners (or of ``vertices``, object frame). Affine in the pose when its
    rotation is constant (the extreme corner is then known); else a smooth-enough max."""
    R, p = model.pose(name)
    V = model.problem.object(name).body.mesh.convex_hull.vertices if vertices is None \
        else np.asarray(vertices)
    if is_constant(R):
        Rn = np.array(ca.DM(R))
        vals = V @ Rn[axis]
        i = int(np.argmax(side * vals))
        return float(vals[i]) + p[axis]
    out = None
    for v in V:
        c = (R @ ca.DM(v))[axis] + p[axis]
        out = c if out is None else (ca.fmax(out, c) if side > 0 else ca.fmin(out, c))
    return out


def top_face_extreme(model, name: str, axis: int, side: int):
    face, _ = model.top_of(name)
    return extreme(model, name, axis, side, model.problem.object(name).body.faces[face].vertices_O)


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


def _rise_limits(model, z: float, reach: dict, max_rise: float):
    """The height window for the next step's top: under the previous step (the window sill
    for the first) by more than nothing and at most ``max_rise``."""
    if model.steps:
        above = model.top_of(model.steps[-1])[1]
        return above, above - TOL.contact_m, above - max_rise
    h = float(reach["height"])
    return h, h, h - max_rise


def _spare(model) -> float:
    """The most height the objects not yet used could add: each stood on its longest side."""
    return sum(float(max(o.body.extents_m)) for o in model.problem.objects
               if not o.fixed and o.name not in model.placements)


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
        return (f"column_reach[{args['top']} at {z:.6g} m, under "
                f"{model.steps[-1] if model.steps else 'the sill'}, spare {_spare(model):.6g} m]")

    @classmethod
    def build(cls, model, args, label):
        _, z = model.top_of(args["top"])
        _, hi, lo = _rise_limits(model, z, args["reach"], float(args["max_rise"]))
        spare = _spare(model)
        model.add(length_residual(label, "column top height", const(z), "<=", hi))
        model.add(length_residual(label, "column top with every unused box on it", const(
            z + spare), ">=", lo))


class StairColumn(Template):
    """A box of the column under construction stands before the wall plane and in front of
    every box of the step above (the columns are built wall first, each in front of the last)."""
    NAME = "stair_column"
    ARGS = {"object": "object", "reach": "reach"}

    @classmethod
    def label_in(cls, model, args):
        return (f"stair_column[{args['object']} before "
                f"{model.steps[-1] if model.steps else 'the wall'}]")

    @classmethod
    def build(cls, model, args, label):
        b = args["object"]
        back = extreme(model, b, 0, +1)
        if not model.steps:
            model.add(length_residual(label, f"{b} before the wall plane", back, "<=",
                                      float(args["reach"]["at"]["x"])))
            return
        for q in model.column(model.steps[-1]):
            model.add(length_residual(label, f"{b} in front of {q}",
                                      extreme(model, q, 0, -1) - back, ">=", 0.0))


class StairStep(Template):
    """The column under ``top`` becomes the next step down (the first one against the wall):
    its top rises at most ``max_rise`` to the step above (the window sill at ``reach.height``
    for the first), its tread is at least ``min_tread`` deep and ends within ``tolerance`` of
    the riser above it (the wall plane ``x = reach.at.x`` for the first), the column stands in
    front of the one above (no box of it beyond the riser), and a lane ``min_width`` wide
    runs over every tread."""
    NAME = "stair_step"
    ARGS = {"top": "object", "reach": "reach", "max_rise": "number", "min_tread": "number",
            "min_width": "number", "tolerance": "number"}

    @classmethod
    def label_in(cls, model, args):
        return f"stair_step[{args['top']} under {model.steps[-1] if model.steps else 'the sill'}]"

    @classmethod
    def build(cls, model, args, label):
        top = args["top"]
        _, z = model.top_of(top)
        tol = float(args["tolerance"])
        above, hi, lo = _rise_limits(model, z, args["reach"], float(args["max_rise"]))
        model.add(length_residual(label, "step top height", const(z), "<=", hi))
        model.add(length_residual(label, "step top height", const(z), ">=", lo))
        col = model.column(top)
        x_min_tread = top_face_extreme(model, top, 0, -1)
        x_max_tread = top_face_extreme(model, top, 0, +1)
        if not model.steps:
            wall = float(args["reach"]["at"]["x"])
            for c in col:
                model.add(length_residual(label, f"{c} before the wall plane",
                                          extreme(model, c, 0, +1), "<=", wall))
            model.add(length_residual(label, "tread reaches the wall", x_max_tread, ">=",
                                      wall - tol))
            model.add(length_residual(label, "tread depth", wall - x_min_tread, ">=",
                                      float(args["min_tread"]), TOL.margin_m))
        else:
            prev = model.column(model.steps[-1])
            # The riser right above this tread: the lowest object of the column above whose
            # top is higher than this step (the ones lower stand beside this column).
            riser = min((q for q in prev if model.top_of(q)[1] > z + TOL.contact_m),
                        key=lambda q: model.top_of(q)[1])
            for q in prev:
                front = extreme(model, q, 0, -1)
                for c in col:
                    model.add(length_residual(label, f"{c} in front of {q}",
                                              front - extreme(model, c, 0, +1), ">=", 0.0))
                model.add(length_residual(label, f"tread depth to {q}", front - x_min_tread,
                                          ">=", float(args["min_tread"]), TOL.margin_m))
            model.add(length_residual(label, f"gap from the tread to the riser {riser}",
                                      extreme(model, riser, 0, -1) - x_max_tread, "<=", tol))
        if "lane.lo" not in model.named:
            lo_, hi_ = model.scene_box()
            model.named["lane.lo"] = model.new_var("lane.lo", lo_[1], hi_[1])
            model.named["lane.hi"] = model.new_var("lane.hi", lo_[1], hi_[1])
            model.add(length_residual(label, "lane width", model.named["lane.hi"]
                                      - model.named["lane.lo"], ">=", float(args["min_width"]),
                                      TOL.margin_m))
        model.add(length_residual(label, "tread covers the lane (left)",
                                  model.named["lane.lo"] - top_face_extreme(model, top, 1, -1),
                                  ">=", 0.0))
        model.add(length_residual(label, "tread covers the lane (right)",
                                  top_face_extreme(model, top, 1, +1) - model.named["lane.hi"],
                                  ">=", 0.0))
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
