"""A thin python-fcl wrapper: signed distances between posed bodies.

Boxes are ``fcl.Box``; prisms, cylinders and meshes their convex hull as ``fcl.Convex`` (signed
distance on BVH meshes reads 0 when penetrating, see ENGINEERING.md). A fresh request and result
per query, since fcl accumulates into a reused result.
"""
from __future__ import annotations

import fcl
import numpy as np

from .catalog import Body
from .slot import Slot


def geometry(body: Body):
    if body.shape == "box":
        return fcl.Box(*body.size)
    hull = body.mesh.convex_hull
    faces = np.hstack([np.full((len(hull.faces), 1), 3), hull.faces]).ravel()
    return fcl.Convex(np.asarray(hull.vertices, float), len(hull.faces), faces)


def collision_object(body: Body, R_WO: np.ndarray, p_WO: np.ndarray, slot: Slot | None = None
                     ) -> fcl.CollisionObject | list[fcl.CollisionObject]:
    """One convex FCL object, or for a slotted load the boxes its solid is made of."""
    R_WO, p_WO = np.asarray(R_WO, float), np.asarray(p_WO, float)
    if slot is not None:
        return [fcl.CollisionObject(fcl.Box(*size), fcl.Transform(R_WO, R_WO @ c + p_WO))
                for c, size in slot.parts]
    return fcl.CollisionObject(geometry(body), fcl.Transform(R_WO, p_WO))


def signed_distance(a, b) -> float:
    """Distance between two objects, negative when they interpenetrate (m). An object made of
    convex parts (a list) is their union: its distance is the smallest of its parts'."""
    if isinstance(a, list) or isinstance(b, list):
        return min(signed_distance(x, y) for x in (a if isinstance(a, list) else [a])
                   for y in (b if isinstance(b, list) else [b]))
    req = fcl.DistanceRequest(enable_signed_distance=True)
    res = fcl.DistanceResult()
    return float(fcl.distance(a, b, req, res))


def penetrations(model, x, tol_m: float) -> list[tuple[str, str, float]]:
    """Pairs of a node's placed (and fixed) objects that interpenetrate by more than tol_m at
    x: the search's cheap reject (microseconds a pair) before a node is accepted."""
    import casadi as ca
    names = sorted(model.poses)
    f = ca.Function("poses", [model.x], [ca.vertcat(*[ca.vertcat(ca.vec(model.poses[n][0]),
                                                                 model.poses[n][1])
                                                      for n in names])])
    flat = np.array(f(x)).ravel()
    objs = {}
    for i, n in enumerate(names):
        R = flat[12 * i: 12 * i + 9].reshape(3, 3, order="F")
        p = flat[12 * i + 9: 12 * i + 12]
        o = model.problem.object(n)
        objs[n] = collision_object(o.body, R, p, o.slot)
    out = []
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            d = signed_distance(objs[a], objs[b])
            if d < -tol_m:
                out.append((a, b, d))
    return out
