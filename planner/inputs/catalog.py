"""Shapes -> trimesh meshes with named flat faces and straight edges, and their symmetries.

Every object frame O has its origin at the centre of the shape's bounding box. Faces are named
by their outward normal in O (``-z``, ``+x+z`` for a slanted prism face), edges by the sum of the
two face normals they join (``+x+z`` is the edge between ``+x`` and ``+z``); a mesh's faces and
edges are numbered (``facet0``, ``edge3``) since their normals have no natural names.
Faces are treated as their convex hull (a point is "on the face" when inside that hull).
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import trimesh
from scipy.spatial import ConvexHull

_GEOM_TOL = 1e-6          # relative to the shape's size: coincident vertices and normals


@dataclass(frozen=True)
class Face:
    name: str
    normal_O: np.ndarray      # (3,) outward unit normal
    center_O: np.ndarray      # (3,) centroid of the face polygon
    vertices_O: np.ndarray    # (k, 3) convex polygon, counter-clockwise seen from outside
    area_m2: float


@dataclass(frozen=True)
class Edge:
    name: str
    p0_O: np.ndarray
    p1_O: np.ndarray
    faces: tuple[str, str]

    @property
    def length_m(self) -> float:
        return float(np.linalg.norm(self.p1_O - self.p0_O))


@dataclass(frozen=True)
class Symmetry:
    """A rotation about the centre of mass that maps the body onto itself."""
    R: np.ndarray
    faces: dict[str, str]
    edges: dict[str, str]


@dataclass(frozen=True, eq=False)
class Body:
    """The geometry and mass of one object, in its own frame O."""
    shape: str
    size: tuple[float, ...]
    mass_kg: float
    com_O: np.ndarray
    mesh: trimesh.Trimesh = field(repr=False)
    faces: dict[str, Face] = field(repr=False)
    edges: dict[str, Edge] = field(repr=False)

    @property
    def vertices_O(self) -> np.ndarray:
        return np.asarray(self.mesh.vertices)

    @property
    def extents_m(self) -> np.ndarray:
        return np.asarray(self.mesh.extents)

    def height_on(self, base: str, p_O) -> np.ndarray:
        """Height above the ground of points p_O (n, 3) when the body rests on face ``base``."""
        f = self.faces[base]
        return -(np.atleast_2d(p_O) - f.center_O) @ f.normal_O

    def top_edges(self, base: str) -> list[str]:
        """Edges whose both ends are at the body's highest point when resting on ``base``."""
        top = float(np.max(self.height_on(base, self.vertices_O)))
        tol = _GEOM_TOL * max(self.extents_m)
        return [e.name for e in self.edges.values()
                if min(self.height_on(base, np.array([e.p0_O, e.p1_O]))) >= top - tol]

    def beside_edge(self, edge_name: str) -> np.ndarray:
        """The corners (k, 3) of the two faces that meet at the edge, off its line: a lever
        turning about the edge comes down on one of those faces first, at one of them (the
        body is convex)."""
        edge = self.edges[edge_name]
        e = (np.asarray(edge.p1_O) - edge.p0_O) / edge.length_m
        V = np.vstack([self.faces[f].vertices_O for f in edge.faces])
        d = V - edge.p0_O
        off = np.linalg.norm(d - np.outer(d @ e, e), axis=1) > _GEOM_TOL * max(self.extents_m)
        return np.unique(np.round(V[off], 12), axis=0)

    @property
    def long_axis(self) -> int:
        return int(np.argmax(self.extents_m))

    def long_faces(self) -> list[str]:
        """Faces parallel to the body's longest axis (a plank's sides)."""
        ax = self.long_axis
        return [f.name for f in self.faces.values() if abs(f.normal_O[ax]) < 1e-6]

    def end_faces(self) -> list[str]:
        """Faces across the body's longest axis (a plank's two ends)."""
        ax = self.long_axis
        return [f.name for f in self.faces.values() if abs(abs(f.normal_O[ax]) - 1) < 1e-6]

    def opposite_face(self, name: str) -> str:
        n = self.faces[name].normal_O
        best = min(self.faces.values(), key=lambda f: float(f.normal_O @ n))
        if best.normal_O @ n > -1 + 1e-6:
            raise KeyError(f"face {name} has no parallel opposite face")
        return best.name

    def nearest_face(self, p_O) -> str:
        """The face whose plane is nearest to p_O among faces whose polygon it projects into."""
        def dist(f: Face) -> float:
            return abs(float((np.asarray(p_O) - f.center_O) @ f.normal_O))
        return min(self.faces.values(), key=dist).name

    @cached_property
    def hull_planes(self) -> tuple[np.ndarray, np.ndarray]:
        """The convex hull's face planes (object frame): unit outward normals N (k, 3) and
        offsets o (k,) with N @ p - o <= 0 inside. Coplanar triangles give one plane; a
        triangle that is not part of a coplanar facet gives its own."""
        hull = self.mesh.convex_hull
        n = hull.facets_normal if len(hull.facets) else hull.face_normals
        o = hull.facets_origin if len(hull.facets) else hull.triangles_center
        planes = {tuple(np.round(np.r_[ni, ni @ oi], 9)) for ni, oi in zip(n, o)}
        planes |= {tuple(np.round(np.r_[ni, ni @ ci], 9))
                   for ni, ci in zip(hull.face_normals, hull.triangles_center)}
        P = np.array(sorted(planes))
        return P[:, :3], P[:, 3]

    @cached_property
    def symmetries(self) -> list[Symmetry]:
        return _symmetries(self)

    def canonical(self, kind: str, name: str, fixed: tuple[tuple[str, str], ...] = ()) -> str:
        """The representative of ``name`` (a face or edge) among its images under the body's
        symmetries that keep every feature in ``fixed`` ((kind, name) pairs) in place."""
        images = [name]
        for s in self.symmetries:
            if all(getattr(s, k + "s")[n] == n for k, n in fixed):
                images.append(getattr(s, kind + "s")[name])
        return min(images)


def make_mesh(shape: str, size, file_mesh: trimesh.Trimesh | None = None) -> trimesh.Trimesh:
    if shape == "box":
        return trimesh.creation.box(extents=size)
    if shape == "prism":
        base, height, length = size
        # Isosceles cross-section in the x-z plane, extruded along y, then centred.
        tri = np.array([[-base / 2, 0.0], [base / 2, 0.0], [0.0, height]])
        m = trimesh.creation.extrude_triangulation(tri, np.array([[0, 1, 2]]), height=length)
        m.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
        m.apply_translation(-m.bounds.mean(axis=0))
        return m
    if shape == "cylinder":
        diameter, length = size
        return trimesh.creation.cylinder(radius=diameter / 2, height=length, sections=32)
    if shape == "mesh":
        m = file_mesh.copy()
        m.apply_translation(-m.bounds.mean(axis=0))
        return m
    raise ValueError(shape)


def make_body(shape: str, size, mass_kg: float, com_O=None,
              file_mesh: trimesh.Trimesh | None = None) -> Body:
    mesh = make_mesh(shape, size, file_mesh)
    com = np.asarray(mesh.center_mass if com_O is None else com_O, dtype=float)
    faces = _faces(mesh, shape)
    edges = _edges(mesh, shape, faces) if shape != "cylinder" else {}
    return Body(shape, tuple(float(s) for s in size), float(mass_kg), com, mesh, faces, edges)


def _axis_name(v: np.ndarray) -> str:
    return "".join(("+" if c > 0 else "-") + a for c, a in zip(v, "xyz") if abs(c) > 0.3)


def _faces(mesh: trimesh.Trimesh, shape: str) -> dict[str, Face]:
    if shape == "cylinder":
        groups = [np.flatnonzero(np.abs(mesh.face_normals[:, 2]) > 1 - 1e-9)]
        groups = [groups[0][mesh.face_normals[groups[0], 2] > 0],
                  groups[0][mesh.face_normals[groups[0], 2] < 0]]
    else:
        # trimesh's facets leave out single-triangle faces (a prism's ends): add them back.
        groups = [np.asarray(f) for f in mesh.facets]
        covered = set(np.concatenate(groups)) if groups else set()
        groups += [np.array([i]) for i in range(len(mesh.faces)) if i not in covered]
    raw = []
    for tris in groups:
        n = mesh.face_normals[tris[0]]
        pts = np.unique(mesh.vertices[mesh.faces[tris].ravel()], axis=0)
        raw.append((n, _ordered_polygon(pts, n), float(mesh.area_faces[tris].sum())))
    raw.sort(key=lambda r: (-round(r[2], 9), tuple(np.round(r[0], 6))))
    names = [_axis_name(n) for n, _, _ in raw]
    if shape == "mesh" or len(set(names)) < len(names):
        names = [f"facet{i}" for i in range(len(raw))]
    return {nm: Face(nm, n, poly.mean(axis=0), poly, area)
            for nm, (n, poly, area) in zip(names, raw)}


def _ordered_polygon(pts: np.ndarray, n: np.ndarray) -> np.ndarray:
    u = np.cross(n, [1.0, 0, 0]) if abs(n[0]) < 0.9 else np.cross(n, [0, 1.0, 0])
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    uv = np.column_stack([pts @ u, pts @ v])
    hull = ConvexHull(uv)
    return pts[hull.vertices]          # counter-clockwise in (u, v), i.e. about +n


def _edges(mesh: trimesh.Trimesh, shape: str, faces: dict[str, Face]) -> dict[str, Edge]:
    scale = float(max(mesh.extents))
    tri_face = np.full(len(mesh.faces), -1)
    names = list(faces)
    for i, f in enumerate(faces.values()):
        on = np.abs((mesh.triangles_center - f.center_O) @ f.normal_O) < _GEOM_TOL * scale
        tri_face[on & (np.abs(mesh.face_normals @ f.normal_O - 1) < 1e-6)] = i
    shared: dict[tuple[int, int], list[np.ndarray]] = {}
    for (ta, tb), ev in zip(mesh.face_adjacency, mesh.face_adjacency_edges):
        fa, fb = sorted((int(tri_face[ta]), int(tri_face[tb])))
        if fa != fb and fa >= 0:
            shared.setdefault((fa, fb), []).extend(mesh.vertices[ev])
    raw = []
    for (fa, fb), pts in shared.items():
        pts = np.array(pts)
        d = pts[-1] - pts[0]
        d /= np.linalg.norm(d)
        s = pts @ d
        p0, p1 = pts[np.argmin(s)], pts[np.argmax(s)]
        if tuple(np.round(p0, 9)) > tuple(np.round(p1, 9)):
            p0, p1 = p1, p0
        raw.append((names[fa], names[fb], p0, p1))
    raw.sort(key=lambda r: (tuple(np.round((r[2] + r[3]) / 2, 6)), r[0], r[1]))
    out_names = [_axis_name(faces[a].normal_O + faces[b].normal_O) for a, b, _, _ in raw]
    if shape == "mesh" or len(set(out_names)) < len(out_names):
        out_names = [f"edge{i}" for i in range(len(raw))]
    return {nm: Edge(nm, p0, p1, (a, b)) for nm, (a, b, p0, p1) in zip(out_names, raw)}


def _proper_signed_permutations() -> list[np.ndarray]:
    out = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1, -1), repeat=3):
            R = np.zeros((3, 3))
            for i, (j, s) in enumerate(zip(perm, signs)):
                R[i, j] = s
            if np.linalg.det(R) > 0:
                out.append(R)
    return out


def _symmetries(body: Body) -> list[Symmetry]:
    """The axis-aligned rotations (of the 24) that map the body, its mass centre included,
    onto itself. Other symmetries are not found, which only costs pruning, never a design."""
    tol = _GEOM_TOL * float(max(body.extents_m)) * 10
    V = body.vertices_O - body.com_O
    centre = body.mesh.bounds.mean(axis=0) - body.com_O
    out = []
    for R in _proper_signed_permutations():
        if np.allclose(R, np.eye(3)):
            continue
        W = V @ R.T
        if np.linalg.norm(centre @ R.T - centre) > tol:
            continue
        dists = np.linalg.norm(W[:, None, :] - V[None, :, :], axis=2).min(axis=1)
        if dists.max() > tol:
            continue
        fmap, emap = {}, {}
        for f in body.faces.values():
            n2, c2 = R @ f.normal_O, R @ (f.center_O - body.com_O) + body.com_O
            match = [g.name for g in body.faces.values()
                     if np.allclose(g.normal_O, n2, atol=1e-6)
                     and np.linalg.norm(g.center_O - c2) < tol]
            fmap[f.name] = match[0] if match else None
        for e in body.edges.values():
            ends = sorted(tuple(np.round(R @ (p - body.com_O) + body.com_O, 6))
                          for p in (e.p0_O, e.p1_O))
            match = [g.name for g in body.edges.values()
                     if sorted(tuple(np.round(p, 6)) for p in (g.p0_O, g.p1_O)) == ends]
            emap[e.name] = match[0] if match else None
        if None in fmap.values() or None in emap.values():
            continue
        out.append(Symmetry(R, fmap, emap))
    return out
