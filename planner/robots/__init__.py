"""Robot model files. Until the kinematics backend lands, a robot is a hand-force limit and the
band of hand heights at which it can push down (checked as ``reach_band``, not ``reach``)."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..errors import RobotError
from ..resources import builtin_names, robots_dir
from ..validate import Reader
from ..yamlio import load_yaml


@dataclass(frozen=True)
class Robot:
    name: str
    description: str
    file: Path
    mass_kg: float
    max_hand_force_N: float
    reach_band_m: tuple[float, float]      # lowest and highest hand height for a push (m)


def builtin_robots() -> list[str]:
    return builtin_names(robots_dir())


def load_robot(path: Path) -> Robot:
    data, marks = load_yaml(path, RobotError)
    r = Reader(data, (), marks, RobotError)
    r.only(("smplan_robot", "name", "description", "mass", "max_hand_force", "reach_band"),
           required=("smplan_robot", "max_hand_force", "reach_band"))
    if r.int("smplan_robot") != 1:
        raise r.error("unsupported robot format; this smplan reads format 1", "smplan_robot")
    band = r.sub("reach_band")
    band.only(("min_height", "max_height"), required=("min_height", "max_height"))
    lo, hi = band.number("min_height", nonnegative=True), band.number("max_height", positive=True)
    if hi <= lo:
        raise band.error(f"max_height ({hi:g}) must be above min_height ({lo:g})", "max_height")
    return Robot(r.str("name", default=path.stem), r.str("description", default=""), path,
                 r.number("mass", default=0.0, nonnegative=True),
                 r.number("max_hand_force", positive=True), (lo, hi))
