"""Keeping objects apart: separating planes and the ground.

A separating plane (every corner of a on the outside of a face plane of b) is sufficient for
two convex bodies not to interpenetrate, smooth in the poses, and cheap; FCL's signed distance
re-checks the result in verification.
"""
from __future__ import annotations

from ...core.tolerances import TOL
from ...physics.shared_geometry import tip_top_corners
from ..continuous import length_residual
from .base import Template
from .contact import plane_distance, resolve_point
from .robot import polytope_distance


class MinDistance(Template):
    NAME = "min_distance"
    ARGS = {"a": "object", "plane": "face", "min": "number"}
    OPTIONAL = {"min": 0.0}

    @classmethod
    def build(cls, model, args, label):
        corners_beyond_plane(model, label, args["a"], args["plane"],
                             float(args.get("min", 0.0)), "beyond plane")


def corners_beyond_plane(model, label: str, obj: str, plane, dmin: float, what: str) -> None:
    """Every hull corner of ``obj`` at least ``dmin`` beyond the face ``plane`` (only the
    hull's corners matter for a plane test)."""
    for i, v in enumerate(model.problem.object(obj).body.mesh.convex_hull.vertices):
        d = plane_distance(model, plane, model.point_W(obj, v))
        model.add(length_residual(label, f"corner {i} {what}", d, ">=", dmin))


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
        a, b = args["a"], args["b"]
        dmin = float(args.get("min", 0.0))
        for i, v in enumerate(model.problem.object(a).body.mesh.convex_hull.vertices):
            d = polytope_distance(model, b, model.point_W(a, v))
            model.add(length_residual(label, f"corner {i} outside {b}", d, ">=", dmin))


# The fraction of the slot's depth the solver aims the lever's bite at (see ``InSlot``).
BITE_AIM = 0.2


class InSlot(Template):
    """A lever's tip under a load's lift point: the lift point bears on the lever's top face
    ``insertion`` from the tip end, the lever reaches no deeper into the load than its slot
    (``lift_depth``; 0 for a bare face, where the lever stays outside it and the lift point is
    within ``bare_bite`` of the tip), and the tip's top corners stay under the slot's ceiling."""
    NAME = "in_slot"
    ARGS = {"lever": "object", "tip": "face", "top": "face", "lift": "point", "plane": "face",
            "bare_bite": "number"}
    OPTIONAL = {"bare_bite": 0.02}

    @classmethod
    def label(cls, args):
        return f"in_slot[{args['lever']}, {args['plane'].obj}]"

    @classmethod
    def build(cls, model, args, label):
        lever, tip, top, plane = args["lever"], args["tip"], args["top"], args["plane"]
        load = model.problem.object(plane.obj)
        depth = load.slot.depth_m if load.slot is not None else 0.0
        body = model.problem.object(lever).body
        A = resolve_point(model, args["lift"])
        corners_beyond_plane(model, label, lever, plane, -depth, "deeper than the slot")
        bite = -plane_distance(model, tip, A)
        # The solver aims for BITE_AIM of the slot: the lift point slides towards the tip as
        # the load tips, and a bite at its bound leaves the slot at the first step.
        # Within a tolerance box the lever may lie ``position`` further out of the slot
        # (``checks.tolerance``), so its bite must leave that much (less the re-check's
        # contact tolerance: a necessary condition, so a proof under it stays one).
        pos = model.problem.tolerance.position_m
        model.add(length_residual(label, "lift point's distance from the tip end (bite)", bite,
                                  ">=", max(0.0, pos - TOL.contact_m) if pos > 0 else 0.0,
                                  BITE_AIM * depth))
        model.add(length_residual(label, "lift point's distance from the tip end (bite)", bite,
                                  "<=", depth if depth > 0 else float(args["bare_bite"])))
        if depth > 0:
            for i, v in enumerate(tip_top_corners(body, tip.name, top.name)):
                z = model.point_W(lever, v)[2]
                model.add(length_residual(label, f"tip corner {i} under the slot's ceiling",
                                          z - A[2], "<=", 0.0))
