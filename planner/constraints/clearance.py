"""Keeping objects apart: separating planes and the ground.

A separating plane (every corner of a on the outside of a face plane of b) is sufficient for
two convex bodies not to interpenetrate, smooth in the poses, and cheap; FCL's signed distance
re-checks the result in verification.
"""
from __future__ import annotations

from ..model import length_residual
from . import Template
from .contact import plane_distance


class MinDistance(Template):
    NAME = "min_distance"
    ARGS = {"a": "object", "plane": "face", "min": "number"}
    OPTIONAL = {"min": 0.0}

    @classmethod
    def build(cls, model, args, label):
        a, plane = args["a"], args["plane"]
        dmin = float(args.get("min", 0.0))
        body = model.problem.object(a).body
        # Only the hull's corners matter for a plane test.
        for i, v in enumerate(body.mesh.convex_hull.vertices):
            d = plane_distance(model, plane, model.point_W(a, v))
            model.add(length_residual(label, f"corner {i} beyond plane", d, ">=", dmin))


class AboveGround(Template):
    NAME = "above_ground"
    ARGS = {"object": "object"}

    @classmethod
    def build(cls, model, args, label):
        a = args["object"]
        for i, v in enumerate(model.problem.object(a).body.mesh.convex_hull.vertices):
            z = model.point_W(a, v)[2]
            model.add(length_residual(label, f"corner {i} height", z, ">=", 0.0))



class ClearOf(Template):
    """Every hull corner of a at least ``min`` outside b's hull, by the signed-distance lower
    bound of ``robot.polytope_distance``. Weaker than a separating plane (two edges can still
    cross; FCL's reject catches that) but needs no choice of plane. Kept for the measurement
    in the README; the built-in domains use ``min_distance``."""
    NAME = "clear_of"
    ARGS = {"a": "object", "b": "object", "min": "number"}
    OPTIONAL = {"min": 0.0}

    @classmethod
    def build(cls, model, args, label):
        from .robot import polytope_distance
        a, b = args["a"], args["b"]
        dmin = float(args.get("min", 0.0))
        for i, v in enumerate(model.problem.object(a).body.mesh.convex_hull.vertices):
            d = polytope_distance(model, b, model.point_W(a, v))
            model.add(length_residual(label, f"corner {i} outside {b}", d, ">=", dmin))
