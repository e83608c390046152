"""A thin python-fcl wrapper: signed distances between posed bodies.

Boxes are ``fcl.Box``; prisms, cylinders and meshes their convex hull as ``fcl.Convex`` (signed
distance on BVH meshes reads 0 when penetrating, see ENGINEERING.md). A fresh request and result
per query, since fcl accumulates into a reused result.
"""
from __future__ import annotations

import fcl
import numpy as np

from .catalog import Body


def geometry(body: Body):
    if body.shape == "box":
        return fcl.Box(*body.size)
    hull = body.mesh.convex_hull
    faces = np.hstack([np.full((len(hull.faces), 1), 3), hull.faces]).ravel()
    return fcl.Convex(np.asarray(hull.vertices, float), len(hull.faces), faces)


def collision_object(body: Body, R_WO: np.ndarray, p_WO: np.ndarray) -> fcl.CollisionObject:
    return fcl.CollisionObject(geometry(body), fcl.Transform(np.asarray(R_WO, float),
                                                             np.asarray(p_WO, float)))


def signed_distance(a: fcl.CollisionObject, b: fcl.CollisionObject) -> float:
    """Distance between two convex objects, negative when they interpenetrate (m)."""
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
        objs[n] = collision_object(model.problem.object(n).body, R, p)
    out = []
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            d = signed_distance(objs[a], objs[b])
            if d < -tol_m:
                out.append((a, b, d))
    return out
