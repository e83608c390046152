"""The robot as the planner sees it: each link's collision capsule, posed in the world by the
forward kinematics of the plan's configuration (``robots.kinematics.frames``)."""
from __future__ import annotations

import numpy as np

from ..robots import robot_config
from ..robots.kinematics import frames
from .poses import rounded


def has_chain(plan: dict) -> bool:
    """Whether the plan states a robot configuration to draw (a kinematic robot's push pose;
    a robot given only by a reach band has none)."""
    rb = plan.get("robot") or {}
    return bool(rb.get("joints")) and bool(rb.get("base"))


def capsules(chain, base_xyyaw, lean: float, q) -> list[dict]:
    """Every link's capsule in the world: ``{"name", "radius", "a", "b"}``, the segment's
    ends ``a``, ``b`` (m), for the configuration (base x, y, yaw; lean; joint angles)."""
    links, fixed = frames(chain, base_xyyaw, lean, np.asarray(q, float))
    out = []
    for link, R, p in links + fixed:
        c = link.capsule
        if c is not None:
            out.append({"name": link.name, "radius": float(c.radius),
                        "a": rounded(p + R @ c.p0), "b": rounded(p + R @ c.p1)})
    return out


def push_pose(plan: dict) -> dict | None:
    """The robot in its push pose: ``{"name", "links": capsules(...)}``, or None."""
    if not has_chain(plan):
        return None
    _, chain, base, lean, q = robot_config(plan)
    return {"name": plan["robot"]["name"], "links": capsules(chain, base, lean, q)}
