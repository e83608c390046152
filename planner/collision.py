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
