"""Robot model files: a hand-force limit, and either a kinematic chain (``kinematics``: the
push pose is solved with the design, see ``model/constraints/robot.py``) or only a band of hand
heights at which the robot can push (checked as ``reach_band``)."""
from __future__ import annotations

import functools

from dataclasses import dataclass
from pathlib import Path

from ..core.errors import RobotError
from ..core.resources import builtin_names, robots_dir
from ..core.validate import Reader
from ..core.yamlio import load_yaml
from .model import Chain, read_chain


@dataclass(frozen=True)
class Robot:
    name: str
    description: str
    file: Path
    mass_kg: float
    max_hand_force_N: float
    reach_band_m: tuple[float, float] | None   # lowest and highest hand height for a push (m)
    chain: Chain | None = None
    manipulation: "Manipulation | None" = None
    # How well it places a fulcrum and a lever: (position m, yaw rad), the problem's
    # ``tolerance`` defaults; None: not stated.
    placement: tuple[float, float] | None = None


@dataclass(frozen=True)
class Manipulation:
    """The limits the executor's steps are checked against."""
    arms: int
    arm_spacing_m: float
    max_grip_force_N: float
    grip_friction: float
    max_arm_load_N: float
    max_push_force_N: float


def builtin_robots() -> list[str]:
    return builtin_names(robots_dir())


def load_robot(path: Path) -> Robot:
    """A robot file, read once per (path, modification time): the re-check reloads the plan's
    robot for every design it checks, and parsing the chain was a sixth of a solve."""
    p = Path(path).resolve()
    return _load_robot(p, p.stat().st_mtime_ns if p.exists() else 0)


@functools.lru_cache(maxsize=32)
def _load_robot(path: Path, mtime_ns: int) -> Robot:
    data, marks = load_yaml(path, RobotError)
    r = Reader(data, (), marks, RobotError)
    r.only(("smplan_robot", "name", "description", "mass", "max_hand_force", "reach_band",
            "kinematics", "manipulation", "placement"), required=("smplan_robot", "max_hand_force"))
    if r.int("smplan_robot") != 1:
        raise r.error("unsupported robot format; this smplan reads format 1", "smplan_robot")
    if not r.has("reach_band") and not r.has("kinematics"):
        raise r.error("give 'kinematics' (a chain) or at least a 'reach_band'")
    band = None
    if r.has("reach_band"):
        b = r.sub("reach_band")
        b.only(("min_height", "max_height"), required=("min_height", "max_height"))
        lo, hi = b.number("min_height", nonnegative=True), b.number("max_height", positive=True)
        if hi <= lo:
            raise b.error(f"max_height ({hi:g}) must be above min_height ({lo:g})", "max_height")
        band = (lo, hi)
    chain = read_chain(r.sub("kinematics")) if r.has("kinematics") else None
    mass = chain.mass_kg if chain else r.number("mass", default=0.0, nonnegative=True)
    manip = None
    if r.has("manipulation"):
        m = r.sub("manipulation")
        m.only(("arms", "arm_spacing", "max_grip_force", "grip_friction", "max_arm_load",
                "max_push_force"), required=("arms", "max_grip_force", "grip_friction",
                                             "max_arm_load", "max_push_force"))
        manip = Manipulation(m.int("arms", minimum=1), m.number("arm_spacing", 0.0,
                                                                   nonnegative=True),
                             m.number("max_grip_force", positive=True),
                             m.number("grip_friction", positive=True),
                             m.number("max_arm_load", positive=True),
                             m.number("max_push_force", positive=True))
    placement = None
    if r.has("placement"):
        pl = r.sub("placement")
        pl.only(("position", "yaw"), required=("position", "yaw"))
        placement = (pl.number("position", nonnegative=True, within="placement_error"),
                     pl.number("yaw", nonnegative=True, within="placement_yaw"))
    return Robot(r.str("name", default=path.stem), r.str("description", default=""), path,
                 mass, r.number("max_hand_force", positive=True), band, chain, manip,
                 placement)


def robot_config(plan: dict):
    """The robot of a plan and its push pose as the plan states it: (robot, chain, base
    (x, y, yaw), lean, joint values in the chain's order). The re-check, the stroke, the
    pictures and the viewer all read the pose from here."""
    rb = plan["robot"]
    robot = load_robot(Path(rb["file"]))
    chain = robot.chain
    base = (rb["base"]["x"], rb["base"]["y"], rb["base"]["yaw"])
    q = [rb["joints"][n] for n in chain.names]
    return robot, chain, base, rb.get("lean_rad", 0.0), q
