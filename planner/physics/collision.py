"""A thin python-fcl wrapper: signed distances between posed bodies.

Boxes are ``fcl.Box``; prisms, cylinders and meshes their convex hull as ``fcl.Convex`` (signed
distance on BVH meshes reads 0 when penetrating, see ENGINEERING.md). A fresh request and result
per query, since fcl accumulates into a reused result. FCL decides contact and the distance
apart; the depth of an overlap is ours (``signed_distance`` says why).
"""
from __future__ import annotations

from dataclasses import dataclass

import fcl
import numpy as np

from ..inputs.catalog import Body
from ..inputs.slot import Slot


def geometry(body: Body):
    if body.shape == "box":
        return fcl.Box(*body.size)
    hull = body.mesh.convex_hull
    faces = np.hstack([np.full((len(hull.faces), 1), 3), hull.faces]).ravel()
    return fcl.Convex(np.asarray(hull.vertices, float), len(hull.faces), faces)


@dataclass
class Posed:
    """An FCL object with what the penetration depth needs when FCL's own cannot be trusted:
    its convex hull in the world (corners, face normals, edge directions), or for a capsule
    its segment and radius."""
    obj: fcl.CollisionObject
    V: np.ndarray | None = None
    normals: np.ndarray | None = None
    edges: np.ndarray | None = None
    capsule: tuple | None = None          # (a, b, radius), world


def _unit_rows(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=1)
    v = v[n > 1e-9] / n[n > 1e-9, None]
    return np.unique(np.round(v * np.sign(v[:, [0]] + 1e-12), 9), axis=0) if len(v) else v


def posed_hull(vertices_O: np.ndarray, faces_normals_O: np.ndarray, edges_O: np.ndarray,
               R: np.ndarray, p: np.ndarray, obj) -> Posed:
    return Posed(obj, vertices_O @ R.T + p, _unit_rows(faces_normals_O @ R.T),
                 _unit_rows(edges_O @ R.T))


def _box_parts(size) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    h = np.asarray(size, float) / 2
    V = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
    return V, np.eye(3), np.eye(3)


def _hull_of(body: Body) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    hull = body.mesh.convex_hull
    E = hull.vertices[hull.edges_unique[:, 1]] - hull.vertices[hull.edges_unique[:, 0]]
    return np.asarray(hull.vertices, float), np.asarray(hull.face_normals, float), E


def collision_object(body: Body, R_WO: np.ndarray, p_WO: np.ndarray, slot: Slot | None = None
                     ) -> Posed | list[Posed]:
    """One convex object, or for a slotted load the boxes its solid is made of."""
    R_WO, p_WO = np.asarray(R_WO, float), np.asarray(p_WO, float)
    if slot is not None:
        out = []
        for c, size in slot.parts:
            t = R_WO @ np.asarray(c, float) + p_WO
            out.append(posed_hull(*_box_parts(size), R_WO, t,
                                  fcl.CollisionObject(fcl.Box(*size), fcl.Transform(R_WO, t))))
        return out
    parts = _box_parts(body.size) if body.shape == "box" else _hull_of(body)
    return posed_hull(*parts, R_WO, p_WO,
                      fcl.CollisionObject(geometry(body), fcl.Transform(R_WO, p_WO)))


def capsule_object(a: np.ndarray, b: np.ndarray, radius: float, R: np.ndarray) -> Posed:
    length = float(np.linalg.norm(b - a))
    return Posed(fcl.CollisionObject(fcl.Capsule(radius, length), fcl.Transform(R, (a + b) / 2)),
                 capsule=(np.asarray(a, float), np.asarray(b, float), float(radius)))


def signed_distance(a, b) -> float:
    """Distance between two objects, negative when they interpenetrate (m). An object made of
    convex parts (a list) is their union: its distance is the smallest of its parts'.

    Apart, FCL's GJK distance. In contact or overlapping, the depth comes from our own
    separating-axis test, not FCL's signed distance: its EPA throws on some exactly touching
    pairs (python-fcl does not catch it: the process aborts; FCL issues #390, #445, #493 —
    two stacked crates of a generated stairs problem did it), and touching is the normal
    state of a stack."""
    if isinstance(a, list) or isinstance(b, list):
        return min(signed_distance(x, y) for x in (a if isinstance(a, list) else [a])
                   for y in (b if isinstance(b, list) else [b]))
    if not fcl.collide(a.obj, b.obj, fcl.CollisionRequest(), fcl.CollisionResult()):
        d = float(fcl.distance(a.obj, b.obj, fcl.DistanceRequest(), fcl.DistanceResult()))
        if d >= 0:
            return d
    if a.capsule is not None or b.capsule is not None:
        cap, hull = (a, b) if a.capsule is not None else (b, a)
        return -capsule_depth(cap.capsule, hull)
    return -sat_depth(a, b)


def sat_depth(a: Posed, b: Posed) -> float:
    """Penetration depth of two convex polytopes (>= 0; 0 when touching or apart): the least
    overlap of their projections over the separating-axis candidates, the face normals of
    both and the cross products of their edge directions, which contain the direction of
    least translation."""
    axes = [a.normals, b.normals]
    cross = np.cross(a.edges[:, None, :], b.edges[None, :, :]).reshape(-1, 3)
    axes.append(_unit_rows(cross))
    N = np.vstack([x for x in axes if len(x)])
    pa, pb = a.V @ N.T, b.V @ N.T
    overlap = np.minimum(pa.max(axis=0) - pb.min(axis=0), pb.max(axis=0) - pa.min(axis=0))
    return float(max(0.0, overlap.min()))


def capsule_depth(cap: tuple, hull: Posed, samples: int = 33) -> float:
    """How deep a capsule reaches into a convex polytope (>= 0): its radius plus the deepest
    point of its segment inside the polytope's face planes, on a fine sampling of the
    segment, or the radius less the segment's distance when the segment stays outside."""
    a, b, r = cap
    pts = a + np.linspace(0.0, 1.0, samples)[:, None] * (b - a)
    # Face planes of the hull from its corners: for each normal, the support offset.
    N = np.vstack([hull.normals, -hull.normals])
    off = (hull.V @ N.T).max(axis=0)
    inside = (off[None, :] - pts @ N.T).min(axis=1)     # > 0 inside, depth to the nearest face
    deepest = float(inside.max())
    return max(0.0, r + deepest) if deepest > -r else 0.0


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
