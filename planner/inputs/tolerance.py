"""The problem's ``tolerance``: how far a lever design's placement may be off, and friction's
range, for the re-check at the box's corners (``checks.tolerance``).

    tolerance: {position: 0.02, yaw: 0.05, friction: [0.45, 0.75]}

``position`` (m) and ``yaw`` (rad) not written come from the robot file's ``placement``
(how well that robot places a block and a plank); ``friction`` not written means the
problem's own coefficients. ``tolerance: {}`` is the robot's placement error alone.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..core.validate import Reader


@dataclass(frozen=True)
class Tolerance:
    """The box a lever design must work in: placement error (m, rad) and friction's range."""
    position_m: float = 0.0
    yaw_rad: float = 0.0
    friction: tuple[float, float] | None = None     # None: the problem's coefficients only

    @property
    def active(self) -> bool:
        return self.position_m > 0 or self.yaw_rad > 0 or self.friction is not None

    def json(self) -> dict:
        return {"position": self.position_m, "yaw": self.yaw_rad,
                "friction": list(self.friction) if self.friction is not None else None}

    @staticmethod
    def from_json(d: dict | None) -> "Tolerance":
        if not d:
            return Tolerance()
        fr = d.get("friction")
        return Tolerance(float(d.get("position", 0.0)), float(d.get("yaw", 0.0)),
                         None if fr is None else (float(fr[0]), float(fr[1])))


def read_tolerance(t: Reader, placement: tuple[float, float] | None) -> Tolerance:
    """A problem's ``tolerance`` mapping; ``placement``: the robot's (position, yaw) error,
    the defaults."""
    t.only(("position", "yaw", "friction"))
    pos0, yaw0 = placement or (None, None)
    for key, default in (("position", pos0), ("yaw", yaw0)):
        if not t.has(key) and default is None:
            raise t.error(f"give '{key}': the robot has no 'placement' to take it from")
    pos = t.number("position", pos0, nonnegative=True, within="placement_error")
    yaw = t.number("yaw", yaw0, nonnegative=True, within="placement_yaw")
    friction = None
    if t.has("friction") and t.data["friction"] is not None:     # null: as a plan writes none
        lo, hi = t.vector("friction", 2, within="friction")
        if hi < lo:
            raise t.error(f"a range [low, high]: {hi:g} is below {lo:g}", "friction")
        friction = (lo, hi)
    return Tolerance(pos, yaw, friction)
