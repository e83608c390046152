"""Forward kinematics, link poses, centre of mass and the hand Jacobian of a ``Chain``, written
once over numpy and CasADi SX (the ``geometry`` helpers and ``_ops`` dispatch on type).

Configuration: base (x, y, yaw) on the ground, the lean about the wheel axis (balancing bases),
then one angle per joint. The hand Jacobian comes from CasADi (``ca.jacobian``) in the solver
and from the joints' axes in the verifier (``hand_jacobian``), so the two never share a
derivative.
"""
from __future__ import annotations

import functools

import casadi as ca
import numpy as np

from ..core.geometry import Rz
from .model import Chain


@functools.lru_cache(maxsize=64)
def _axis_K(axis: tuple) -> tuple[np.ndarray, np.ndarray]:
    """K and K @ K of a unit axis (the cross-product matrix), per axis: every joint's axis is
    one of a few, and building them was a fifth of a stroke's reach."""
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]],
                 float)
    return K, K @ K


def _rot_axis(axis: np.ndarray, q):
    """Rotation by angle q about a fixed unit axis (Rodrigues), numpy or SX."""
    K, KK = _axis_K(tuple(float(v) for v in axis))
    if isinstance(q, (ca.SX, ca.MX)):
        return ca.DM(np.eye(3)) + ca.sin(q) * ca.DM(K) + (1 - ca.cos(q)) * ca.DM(KK)
    return np.eye(3) + np.sin(q) * K + (1 - np.cos(q)) * KK


def _Ry(q):
    return _rot_axis(np.array([0.0, 1.0, 0.0]), q)


def frames(chain: Chain, base_xyyaw, lean, q):
    """World poses (R, p) of: the base link, then each joint's link, in chain order; plus the
    fixed links as (link, R, p). ``q`` lists one angle per joint."""
    x, y, yaw = base_xyyaw
    sym = any(isinstance(v, (ca.SX, ca.MX)) for v in (x, y, yaw, lean, *q))
    if sym:
        p = ca.vertcat(x, y, chain.base.axis_height_m)
    else:
        p = np.array([x, y, chain.base.axis_height_m], float)
    R = Rz(yaw)
    if chain.base.kind == "balancing":
        R = R @ _Ry(lean)
    out = [(chain.base.link, R, p)]
    fixed = [(link, R @ (ca.DM(Rf) if sym else Rf), p + R @ (ca.DM(pf) if sym else pf))
             for link, Rf, pf in chain.base.fixed_links]
    for j, qj in zip(chain.joints, q):
        p = p + R @ (ca.DM(j.p_origin) if sym else j.p_origin)
        R = R @ (ca.DM(j.R_origin) if sym else j.R_origin) @ _rot_axis(j.axis, qj)
        out.append((j.link, R, p))
        for link, Rf, pf in j.fixed_links:
            fixed.append((link, R @ (ca.DM(Rf) if sym else Rf),
                          p + R @ (ca.DM(pf) if sym else pf)))
    return out, fixed


def hand_point(chain: Chain, base_xyyaw, lean, q):
    links, _ = frames(chain, base_xyyaw, lean, q)
    _, R, p = links[-1]
    off = ca.DM(chain.hand_offset) if isinstance(R, (ca.SX, ca.MX)) else chain.hand_offset
    return p + R @ off


def centre_of_mass(chain: Chain, base_xyyaw, lean, q):
    links, fixed = frames(chain, base_xyyaw, lean, q)
    total, acc = 0.0, 0
    for link, R, p in links + fixed:
        com = ca.DM(link.com) if isinstance(R, (ca.SX, ca.MX)) else link.com
        acc = acc + link.mass_kg * (p + R @ com)
        total += link.mass_kg
    return acc / total


def spheres(chain: Chain, base_xyyaw, lean, q):
    """Each capsule as a row of spheres 1.8 radii apart: (link, centre, radius) in the world.
    The solver keeps these clear with a margin; verification checks the exact capsules with
    FCL, so a gap between spheres can cost a restart but never a wrong design."""
    links, fixed = frames(chain, base_xyyaw, lean, q)
    out = []
    for link, R, p in links + fixed:
        c = link.capsule
        if c is None:
            continue
        length = float(np.linalg.norm(c.p1 - c.p0))
        n = max(1, int(np.ceil(length / (1.8 * c.radius))) + 1)
        for t in np.linspace(0.0, 1.0, n):
            local = c.p0 + t * (c.p1 - c.p0)
            loc = ca.DM(local) if isinstance(R, (ca.SX, ca.MX)) else local
            out.append((link, p + R @ loc, c.radius))
    return out


def hand_jacobian(chain: Chain, base_xyyaw, lean, q) -> np.ndarray:
    """(3, n_joints) ∂hand/∂q, numpy, from the chain's frames: joint i turns the hand about
    its world axis z_i through its origin o_i, so column i is z_i × (hand − o_i) — exact, one
    forward pass (central differences took two per joint, half of a stroke's reach), and
    derived apart from CasADi's ``ca.jacobian`` the solver uses."""
    links, _ = frames(chain, base_xyyaw, lean, np.asarray(q, float))
    _, R_h, p_h = links[-1]
    hand = p_h + R_h @ chain.hand_offset
    J = np.zeros((3, len(chain.joints)))
    for i, j in enumerate(chain.joints):
        _, R, o = links[i + 1]
        z = R @ j.axis
        d = hand - o
        J[:, i] = (z[1] * d[2] - z[2] * d[1], z[2] * d[0] - z[0] * d[2],
                   z[0] * d[1] - z[1] * d[0])
    return J
