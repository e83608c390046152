"""A load's lift feature as a slot: a notch along the foot of one side face.

A lever whose tip only touches a load's lift point slides off it as the load tips (the lift
point moves towards the pivot while the tip swings back towards the fulcrum; measured in
MuJoCo, a 50 kg box lost the tip at 14° of the 32° it needed). So a load with a ``lift_depth``
has a notch under its lift point: open at the lift face and at the ground, ``lift_depth`` deep
into the load, as wide as the face, its ceiling at the lift point's height. The lever's tip
goes in under the ceiling, and the lift point is the ceiling's front edge, bearing on the
lever's top face. The notch is empty space: the load's mass, centre of mass and inertia stay
those of the declared box (a pallet or a crate on runners is like this); only its collision
shape — here, and in the MuJoCo scene — is the box minus the notch.

Object frame conventions: the load is a box whose z axis is up (it is fixed upright) and the
lift face is one of its four side faces.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Slot:
    axis: int               # 0 or 1: the lift face's normal axis in the object frame
    sign: float             # +1 or -1: which side
    depth_m: float          # how far the notch runs into the load from the lift face
    ceiling_O: float        # z of the notch's ceiling in the object frame (the lift point's)
    parts: tuple            # the solid as boxes: ((centre_O (3,), size (3,)), ...)

    def depth_of(self, p_O: np.ndarray, half: np.ndarray) -> np.ndarray:
        """How far points (object frame, (..., 3)) lie inside the lift face's plane."""
        return half[self.axis] - self.sign * np.asarray(p_O)[..., self.axis]


def lift_face_axis(size: np.ndarray, lift_O: np.ndarray) -> tuple[int, float]:
    """The side face the lift point lies on: the axis where it is closest to the surface."""
    half = np.asarray(size, float) / 2
    gaps = [half[k] - abs(lift_O[k]) for k in (0, 1)]
    k = int(np.argmin(gaps))
    return k, float(np.sign(lift_O[k]) or 1.0)


def make_slot(size, lift_O, depth_m: float) -> Slot | None:
    """The notch of a box ``size`` under ``lift_O``; None when ``depth_m`` is 0 (a lift point
    on the bare face: a handle or a ledge edge). Raises ValueError for a notch that leaves no
    solid or does not fit."""
    if depth_m <= 0:
        return None
    size = np.asarray(size, float)
    half = size / 2
    lift_O = np.asarray(lift_O, float)
    k, s = lift_face_axis(size, lift_O)
    if depth_m >= size[k]:
        raise ValueError(f"lift_depth {depth_m:g} m cuts through the load "
                         f"(it is {size[k]:g} m deep there)")
    z_c = float(lift_O[2])
    if z_c <= -half[2] + 1e-6 or z_c >= half[2] - 1e-6:
        raise ValueError("a slot's ceiling (the lift point) must lie between the load's bottom "
                         f"and top, got z = {z_c:g} in the object frame")
    top_h = half[2] - z_c
    top = (np.array([0.0, 0.0, z_c + top_h / 2]), np.array([size[0], size[1], top_h]))
    foot_size = size.copy()
    foot_size[k] = size[k] - depth_m
    foot_size[2] = z_c + half[2]
    foot_c = np.zeros(3)
    foot_c[k] = -s * depth_m / 2          # the foot is the part of the footprint behind the notch
    foot_c[2] = (-half[2] + z_c) / 2
    return Slot(k, s, float(depth_m), z_c, (top, (foot_c, foot_size)))
