"""Kinematic robot models: a mobile or fixed base and one serial chain to the pushing hand.

A chain is a list of joints, each with its origin in the previous link's frame, an axis, limits
and a nominal torque, followed by the link it moves (mass, centre of mass, collision capsule).
Bodies that do not move during the push (Krang's other arm, braked) hang off a joint as
``fixed`` links. Everything is in SI units and radians; link frames follow the joint.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.geometry import rpy_to_R
from ..core.validate import Reader


@dataclass(frozen=True)
class Capsule:
    p0: np.ndarray            # (3,) in the link frame
    p1: np.ndarray
    radius: float


@dataclass(frozen=True)
class Link:
    name: str
    mass_kg: float
    com: np.ndarray           # (3,) in the link frame
    capsule: Capsule | None
    touches_ground: bool = False   # wheels: exempt from the ground-clearance check
    touches_tool: bool = False     # the gripper: exempt from clearance to the pushed object


@dataclass(frozen=True)
class Joint:
    name: str
    R_origin: np.ndarray      # (3, 3) joint frame in the parent frame
    p_origin: np.ndarray      # (3,)
    axis: np.ndarray          # (3,) unit, in the joint frame
    lower: float
    upper: float
    torque_Nm: float          # nominal limit for τ = Jᵀ f
    link: Link
    braked: bool              # held at the posture's value during the push
    fixed_links: tuple[tuple[Link, np.ndarray, np.ndarray], ...] = ()  # (link, R, p) rigid


@dataclass(frozen=True)
class Base:
    kind: str                 # balancing | fixed
    link: Link
    axis_height_m: float      # balancing: the wheel axis above the ground; fixed: 0
    max_lean_rad: float       # balancing: how far the body may lean to balance
    footprint_m: float        # balancing: wheel diameter (front to back)
    fixed_links: tuple[tuple[Link, np.ndarray, np.ndarray], ...] = ()


@dataclass(frozen=True)
class Chain:
    base: Base
    joints: tuple[Joint, ...]
    hand_offset: np.ndarray   # (3,) the hand (gripper centre) in the last link's frame
    posture: str
    home: dict                # joint -> nominal value of a push stance (sampling centre)

    @property
    def names(self) -> list[str]:
        return [j.name for j in self.joints]

    @property
    def mass_kg(self) -> float:
        return self.base.link.mass_kg + sum(f[0].mass_kg for f in self.base.fixed_links) + sum(j.link.mass_kg + sum(f[0].mass_kg for f in
                                                                  j.fixed_links)
                                            for j in self.joints)


def _link(r: Reader) -> Link:
    r.only(("name", "mass", "com", "capsule", "touches_ground", "touches_tool"),
           required=("name", "mass"))
    cap = None
    if r.has("capsule"):
        c = r.sub("capsule")
        c.only(("from", "to", "radius"), required=("from", "to", "radius"))
        cap = Capsule(np.array(c.vector("from", 3)), np.array(c.vector("to", 3)),
                      c.number("radius", positive=True))
    return Link(r.str("name"), r.number("mass", nonnegative=True),
                np.array(r.vector("com", 3)) if r.has("com") else np.zeros(3), cap,
                r.bool("touches_ground", False), r.bool("touches_tool", False))


def _origin(r: Reader, key: str) -> tuple[np.ndarray, np.ndarray]:
    if not r.has(key):
        return np.eye(3), np.zeros(3)
    o = r.sub(key)
    o.only(("xyz", "rpy"))
    p = np.array(o.vector("xyz", 3)) if o.has("xyz") else np.zeros(3)
    R = rpy_to_R(o.vector("rpy", 3)) if o.has("rpy") else np.eye(3)
    return R, p


def _fixed(r: Reader) -> tuple:
    out = []
    for fr in r.items("fixed") if r.has("fixed") else []:
        fr.only(("origin", "link"), required=("link",))
        Rf, pf = _origin(fr, "origin")
        out.append((_link(fr.sub("link")), Rf, pf))
    return tuple(out)


def read_chain(r: Reader) -> Chain:
    """The ``kinematics`` block of a robot file."""
    r.only(("base", "joints", "hand", "posture", "postures", "arm", "home"),
           required=("base", "joints", "hand"))
    b = r.sub("base")
    b.only(("type", "link", "wheel_radius", "max_lean", "footprint", "fixed"),
           required=("type", "link"))
    kind = b.str("type", choices=("balancing", "fixed"))
    base = Base(kind, _link(b.sub("link")),
                b.number("wheel_radius", 0.0, nonnegative=True) if kind == "balancing" else 0.0,
                b.number("max_lean", 0.5, positive=True) if kind == "balancing" else 0.0,
                b.number("footprint", 0.0, nonnegative=True), _fixed(b))
    arm = r.sub("arm") if r.has("arm") else None
    mode = "free"
    if arm is not None:
        arm.only(("mode", "posture"))
        mode = arm.str("mode", "free", choices=("free", "braked"))
    postures = {}
    if r.has("postures"):
        pr = r.sub("postures")
        for name in pr.data:
            q = pr.sub(name)
            postures[name] = {k: q.number(k) for k in q.data}
    posture = arm.str("posture", "") if arm is not None and arm.has("posture") else ""
    if mode == "braked" and posture not in postures:
        raise (arm or r).error(f"a braked arm needs a posture from 'postures'; got '{posture}'",
                               "posture")
    joints = []
    for jr in r.items("joints"):
        jr.only(("name", "origin", "axis", "limits", "torque", "link", "fixed", "arm"),
                required=("name", "axis", "limits", "torque", "link"))
        name = jr.str("name")
        R, p = _origin(jr, "origin")
        axis = np.array(jr.vector("axis", 3))
        if np.linalg.norm(axis) < 1e-9:
            raise jr.error("axis must not be zero", "axis")
        lo, hi = jr.vector("limits", 2)
        if hi < lo:
            raise jr.error(f"upper limit {hi:g} below lower {lo:g}", "limits")
        fixed = _fixed(jr)
        is_arm = jr.bool("arm", False)
        joints.append(Joint(name, R, p, axis / np.linalg.norm(axis), lo, hi,
                            jr.number("torque", positive=True), _link(jr.sub("link")),
                            is_arm and mode == "braked", fixed))
    for j in joints:
        if j.braked and j.name not in postures[posture]:
            raise r.error(f"posture '{posture}' gives no value for braked joint {j.name}",
                          "postures")
    braked_values = postures.get(posture, {})
    joints = [_with_posture(j, braked_values) for j in joints]
    home = {}
    if r.has("home"):
        h = r.sub("home")
        names = {j.name for j in joints}
        for k in h.data:
            if k not in names:
                raise h.error(f"no joint named {k}", k)
            home[k] = h.number(k)
    return Chain(base, tuple(joints), np.array(r.vector("hand", 3)), posture, home)


def _with_posture(j: Joint, values: dict) -> Joint:
    if not j.braked:
        return j
    v = values[j.name]
    return Joint(j.name, j.R_origin, j.p_origin, j.axis, v, v, j.torque_Nm, j.link, True,
                 j.fixed_links)


