"""The re-check's scene of a plan and what every verifier shares: the ``Check`` record, bodies
rebuilt from the plan's numbers (trimesh, cached on them), their poses (numpy), and the two
feature verifiers that both ``verify`` and ``verify_structure`` run (an edge on a face, a
minimum distance beyond a plane). Readers outside the re-check (the plan builder, the
executor, the pictures, the viewer) read a plan's scene through ``Scene`` too.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import trimesh

from ..core.geometry import quat_to_R
from ..core.tolerances import Tolerances
from ..inputs.catalog import Body, make_body
from ..inputs.slot import make_slot
from ..physics.mechanics import face_inward_distances


@dataclass
class Check:
    name: str
    value: float
    op: str
    limit: float
    tol: float

    @property
    def ok(self) -> bool:
        if self.op == "<=":
            return self.value <= self.limit + self.tol
        if self.op == ">=":
            return self.value >= self.limit - self.tol
        return abs(self.value - self.limit) <= self.tol

    def json(self) -> dict:
        return {"name": self.name, "value": float(self.value), "op": self.op,
                "limit": float(self.limit), "tolerance": float(self.tol), "ok": bool(self.ok)}


@lru_cache(maxsize=256)
def _body(shape: str, size: tuple, mass_kg: float, com: tuple, file: str | None) -> Body:
    """Bodies rebuilt from a plan's numbers, cached on those numbers (a goal node may be
    re-checked several times while its design is polished)."""
    mesh = trimesh.load(file, force="mesh") if shape == "mesh" else None
    return make_body(shape, size, mass_kg, com, mesh)


class Scene:
    """A plan's design as the re-check sees it: bodies rebuilt from the plan's numbers, their
    poses, the loads' slots, and the point, direction and face queries every verifier uses;
    ``cache`` holds figures one verifier computes and others read (the stairs').
    """

    def __init__(self, plan: dict):
        self.plan = plan
        self.tol = Tolerances(**plan.get("tolerances", {}))
        self.bodies: dict[str, Body] = {}
        self.poses: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        spec = plan["scene"]["objects"]
        for name, s in spec.items():
            self.bodies[name] = _body(s["shape"], tuple(s["size"]), s["mass_kg"],
                                      tuple(s["com"]), s.get("file"))
            if s.get("fixed"):
                self.poses[name] = (quat_to_R(s["quaternion_wxyz"]), np.array(s["position"]))
        for name, o in plan["design"]["objects"].items():
            self.poses[name] = (quat_to_R(o["quaternion_wxyz"]), np.array(o["position"]))
        self.slots = {name: make_slot(s["size"], s["lift"], s["lift_depth"])
                      for name, s in spec.items() if s.get("lift_depth")}
        self.g = plan["scene"]["gravity"]
        self.friction = plan["scene"]["friction"]
        self.cache: dict = {}

    def W(self, name: str, p_O) -> np.ndarray:
        R, p = self.poses[name]
        return np.atleast_2d(p_O) @ R.T + p

    def W1(self, name: str, p_O) -> np.ndarray:
        return self.W(name, p_O)[0]

    def dirW(self, name: str, v_O) -> np.ndarray:
        return self.poses[name][0] @ np.asarray(v_O, float)

    def to_O(self, name: str, p_W) -> np.ndarray:
        R, p = self.poses[name]
        return R.T @ (np.asarray(p_W) - p)

    def face(self, feat):
        return self.bodies[feat[0]].faces[feat[1]]

    def plane_dist(self, feat, p_W) -> float:
        f = self.face(feat)
        return float((self.to_O(feat[0], p_W) - f.center_O) @ f.normal_O)

    def inside(self, feat, p_W) -> float:
        """Smallest inward distance of p_W (projected into the face's plane) from its edges."""
        return float(min(face_inward_distances(self.face(feat), self.to_O(feat[0], p_W))))


def point_of(sc: Scene, ref: dict) -> np.ndarray:
    """A constraint's point reference in the world: the plan's hand point, or a load's
    lift point."""
    if ref["kind"] == "hand":
        return np.array(sc.plan["mechanics"]["hand_point"])
    lift = sc.plan["scene"]["objects"][ref["object"]]["lift"]
    return sc.W1(ref["object"], lift)


def edge_on_face(sc, a, label):
    """The checks of an ``edge_on_face`` use (also the stairs', ramps' and bridges' edges)."""
    (eo, en), face = a["edge"], a["face"]
    edge = sc.bodies[eo].edges[en]
    p0, p1 = sc.W1(eo, edge.p0_O), sc.W1(eo, edge.p1_O)
    t = sc.tol
    out = [Check(f"{label}: edge end {i} on face plane (m)", abs(sc.plane_dist(face, q)), "<=",
                 0.0, t.contact_m) for i, q in enumerate((p0, p1))]
    body = sc.bodies[face[0]]
    if float(a.get("across", 1.0)) != 0.0:
        e = (p1 - p0) / np.linalg.norm(p1 - p0)
        d = sc.dirW(face[0], np.eye(3)[body.long_axis])
        out.append(Check(f"{label}: across the edge (|cos|)", abs(float(d @ e)), "<=", 0.0,
                         t.angle_rad))
        c0 = sc.W1(face[0], body.faces[face[1]].center_O)
        s = float((c0 - p0) @ e)
        fo = body.faces[face[1]]
        w_ax = [i for i in range(3) if i != body.long_axis and abs(fo.normal_O[i]) < 0.5][0]
        half_w = body.extents_m[w_ax] / 2
        out.append(Check(f"{label}: face width on the edge (m)",
                         min(s - half_w, edge.length_m - half_w - s), ">=", 0.0, t.contact_m))
        out.append(Check(f"{label}: crossing inside the face (m)", sc.inside(face, p0 + s * e),
                         ">=", 0.0, t.contact_m))
    else:
        # Some point of the segment inside the face: sample it finely.
        ts = np.linspace(0, 1, 201)
        best = max(sc.inside(face, p0 + u * (p1 - p0)) for u in ts)
        out.append(Check(f"{label}: edge meets the face (m)", best, ">=", 0.0, t.contact_m))
    return out


def min_distance(sc, a, label):
    """The checks of a ``min_distance`` use (also a ramp's and a bridge's clearances)."""
    V = sc.W(a["a"], sc.bodies[a["a"]].mesh.convex_hull.vertices)
    d = min(sc.plane_dist(a["plane"], v) for v in V)
    return [Check(f"{label}: nearest corner beyond plane (m)", d, ">=", float(a["min"]),
                  sc.tol.penetration_m)]
