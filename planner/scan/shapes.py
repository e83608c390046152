"""The shapes a cluster is tried as besides the upright box: a prism on its base (ridge up,
along either footprint axis) and a cylinder lying along either axis or standing; each placed by
yaw, footprint centre, size and support height, refined by least squares on signed distances.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from . import sdf
from .sdf import local


@dataclass
class Shape:
    shape: str                  # box | prism | cylinder
    yaw: float
    centre_xy: np.ndarray
    dims: np.ndarray            # the shape's size
    z0: float                   # the support's height
    axis: int                   # prism ridge / lying cylinder axis: 0 = box x, 1 = box y; 2 = up

    def frame(self) -> tuple[np.ndarray, np.ndarray]:
        """R_GO, p_GO in smplan's frame for the shape."""
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        u, v, up = np.array([c, s, 0.0]), np.array([-s, c, 0.0]), np.array([0.0, 0.0, 1.0])
        if self.shape == "prism":       # triangle in x-z, extruded along y (the ridge)
            R = np.column_stack([-v, u, up]) if self.axis == 0 else np.column_stack([u, v, up])
        elif self.shape == "cylinder" and self.axis < 2:      # axis z_O horizontal
            R = np.column_stack([v, up, u]) if self.axis == 0 else np.column_stack([-u, up, v])
        else:
            R = np.column_stack([u, v, up])
        return R, np.array([*self.centre_xy, self.z0 + self.height / 2])

    @property
    def height(self) -> float:
        if self.shape == "prism":
            return float(self.dims[1])
        if self.shape == "cylinder":
            return float(self.dims[0] if self.axis < 2 else self.dims[1])
        return float(self.dims[2])

    def distance(self, pts: np.ndarray) -> np.ndarray:
        """Signed distances (n,) of points in G to the shape's surface."""
        R, p = self.frame()
        q = local(pts, R, p)
        if self.shape == "prism":
            return sdf.prism(q, self.dims)
        if self.shape == "cylinder":
            return sdf.cylinder(q, self.dims)
        return sdf.box(q, self.dims)

    def refined(self, pts: np.ndarray, scale: float) -> "Shape":
        """Least squares on the signed distances (soft-L1 at the noise scale)."""
        x0 = np.array([*self.centre_xy, self.yaw, *self.dims])

        def resid(x):
            m = Shape(self.shape, x[2], x[:2], np.maximum(x[3:], 1e-3), self.z0, self.axis)
            return m.distance(pts)
        sol = least_squares(resid, x0, loss="soft_l1", f_scale=scale, max_nfev=60,
                            x_scale=np.r_[0.05, 0.05, 0.05, np.maximum(self.dims, 0.05)])
        x = sol.x
        return Shape(self.shape, float(x[2]), x[:2], np.maximum(x[3:], 1e-3), self.z0, self.axis)


def candidates(y: float, c: np.ndarray, half: np.ndarray, top: float,
               z0: float) -> list[Shape]:
    """Prisms and cylinders started from the points' own extents (yaw, footprint centre, half
    extents, top): the refined box has fitted its side planes into a prism's slopes or a
    cylinder's curve."""
    a, b, h = 2 * half[0], 2 * half[1], top - z0
    return [Shape("prism", y, c, np.array([b, h, a]), z0, 0),
            Shape("prism", y, c, np.array([a, h, b]), z0, 1),
            Shape("cylinder", y, c, np.array([(b + h) / 2, a]), z0, 0),
            Shape("cylinder", y, c, np.array([(a + h) / 2, b]), z0, 1),
            Shape("cylinder", y, c, np.array([(a + b) / 2, h]), z0, 2)]
