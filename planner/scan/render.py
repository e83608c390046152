"""Depth images of a problem's scene, for tests and benchmarks: what a Kinect would see.

A pinhole camera (Kinect v1: 640 x 480, f = 525 px) casts one ray a pixel with trimesh
(``mesh.ray``: Embree through ``embreex`` when installed, ~0.1 s an image; otherwise trimesh's
own ray-triangle code, which needs ``rtree`` and takes ~10 s). The depth noise follows the
Kinect's: Gaussian along the ray with sigma growing with depth squared (3 mm at 1.5 m), no
return beyond the range limits or at grazing incidence, and a share of pixels dropped at
random. Objects are drawn with their declared shapes (a load's slot is not drawn).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from ..inputs.problem import Problem
from .pose import pose


@dataclass(frozen=True)
class Camera:
    width: int = 640
    height: int = 480
    f_px: float = 525.0
    min_range_m: float = 0.5
    max_range_m: float = 4.5

    def scaled(self, factor: float) -> "Camera":
        """The same field of view at ``factor`` times the resolution."""
        return Camera(int(round(self.width * factor)), int(round(self.height * factor)),
                      self.f_px * factor, self.min_range_m, self.max_range_m)

    def rays_C(self) -> np.ndarray:
        """(h * w, 3) unit ray directions in the optical frame, row by row."""
        u, v = np.meshgrid(np.arange(self.width) + 0.5, np.arange(self.height) + 0.5)
        d = np.stack([(u - self.width / 2) / self.f_px, (v - self.height / 2) / self.f_px,
                      np.ones_like(u)], axis=-1).reshape(-1, 3)
        return d / np.linalg.norm(d, axis=1, keepdims=True)


@dataclass(frozen=True)
class Noise:
    sigma_m_at_1m5: float = 0.003       # depth noise at 1.5 m; it grows with depth squared
    dropout: float = 0.02               # share of pixels with no return, at random
    max_incidence_rad: float = 1.40     # no return from surfaces seen more obliquely (80°)


NO_NOISE = Noise(0.0, 0.0, np.pi / 2)


@dataclass(frozen=True)
class Rendered:
    points_C: np.ndarray      # (n, 3) in the camera's optical frame
    labels: np.ndarray        # (n,) index into ``names`` (-1: the ground)
    names: tuple[str, ...]
    X_WC: np.ndarray


def scene_meshes(problem: Problem, ground_m: float = 12.0) -> tuple[list[trimesh.Trimesh],
                                                                       list[str]]:
    """The world-frame meshes of every object that has a pose, and a ground square."""
    meshes, names = [], []
    for o in problem.objects:
        if o.p_WO is None:
            continue
        m = o.body.mesh.copy()
        m.apply_transform(pose(o.R_WO, o.p_WO))
        meshes.append(m)
        names.append(o.name)
    g = trimesh.creation.box(extents=[ground_m, ground_m, 0.02])
    g.apply_translation([0.0, 0.0, -0.01])
    return meshes + [g], names


def render(problem: Problem, X_WC: np.ndarray, rng: np.random.Generator,
           camera: Camera = Camera(), noise: Noise = Noise()) -> Rendered:
    """One depth image of the problem's scene from the camera pose X_WC (optical frame)."""
    meshes, names = scene_meshes(problem)
    scene = trimesh.util.concatenate(meshes)
    owner = np.concatenate([np.full(len(m.faces), i if i < len(names) else -1)
                            for i, m in enumerate(meshes)])
    d_C = camera.rays_C()
    d_W = d_C @ X_WC[:3, :3].T
    o_W = np.broadcast_to(X_WC[:3, 3], d_W.shape)
    hit, ray, tri = scene.ray.intersects_location(o_W, d_W, multiple_hits=False)
    rng_m = np.linalg.norm(hit - X_WC[:3, 3], axis=1)
    depth = rng_m * d_C[ray, 2]                     # along the optical axis, as a Kinect reports
    cos_inc = np.abs(np.einsum("ij,ij->i", scene.face_normals[tri], d_W[ray]))
    keep = ((depth >= camera.min_range_m) & (depth <= camera.max_range_m)
            & (cos_inc >= np.cos(noise.max_incidence_rad))
            & (rng.random(len(ray)) >= noise.dropout))
    sigma = noise.sigma_m_at_1m5 * (depth / 1.5) ** 2
    depth_noisy = depth + rng.standard_normal(len(depth)) * sigma
    ray, depth_noisy, tri = ray[keep], depth_noisy[keep], tri[keep]
    pts_C = d_C[ray] * (depth_noisy / d_C[ray, 2])[:, None]
    return Rendered(pts_C, owner[tri], tuple(names), X_WC)


# Where a robot's head camera (1.7-1.8 m up) stands to see each example's objects whole, every
# one within ~3.5 m (the depth noise grows with range squared: 2 cm at 4 m hides a plank).
VIEWS = {
    "krang_lever_50kg": (((0.0, 0.4, 1.7), (0.0, -1.8, 0.0)), ((0.6, -1.6, 1.8), (1.5, 0.5, 0.3))),
    "krang_lever_100kg": (((0.0, 0.4, 1.7), (0.0, -1.8, 0.0)),
                          ((0.6, -1.6, 1.8), (1.5, 0.5, 0.3))),
    "stairs_two_step_window": (((0.8, -0.9, 1.7), (0.8, 1.5, 0.15)),),
    "ramp_platform": (((0.0, 0.6, 1.7), (0.0, 2.6, 0.0)), ((0.0, 0.0, 1.7), (2.5, 0.0, 0.3))),
}


def voxel_thin(points: np.ndarray, voxel_m: float) -> np.ndarray:
    """One point per voxel (the first), to make small files of a dense scan."""
    if voxel_m <= 0:
        return points
    _, first = np.unique(np.floor(points / voxel_m).astype(np.int64), axis=0, return_index=True)
    return points[np.sort(first)]
