"""Where ``smplan simulate`` stands its test vehicle on a structure: one MuJoCo run per
placement (``simulate.simulate_structure``).

A plan's ``structure.vehicle_spots`` each describe the region the design condition covers for
a vehicle, as a rectangle in the spot's frame: centred at ``point`` (the surface, world
frame), ``depth_m`` along ``axes[0]`` and ``width_m`` along ``axes[1]``, ``axes[2]`` up the
surface's normal (``axes`` absent: the world's x, y, z). A stairs tread's spot is its exposed
part (from the nosing to the riser above or the box's back edge) across the lane; a plank's
is the stretch the plank's statics hold a vehicle on, along its centre line (foot to edge for
a ramp or a sloped bridge, ``axes[0]`` pointing up it; the part over a ledge or between them
for a level bridge, ``axes[0]`` from ``from`` to ``to``).

The condition is affine in where the vehicle stands over a convex region (its corners are the
cases: ``constraints.structure._vehicle_stable``), so the runs are: every spot's centre at once
(one vehicle each, as the design is used), then one vehicle alone at each corner of each
tread, its footprint's corner at the region's corner, or at each end of each plank's stretch
(a plank's condition is in the climb's vertical plane: across the plank the vehicle stays on
the centre line).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.geometry import R_to_quat

VEHICLE_SIZE = (0.25, 0.25, 0.1)      # the test vehicle's box, shrunk to fit a small tread
VEHICLE_FILL = 0.8
# The vehicle starts this far above the surface (no contact at t = 0, and no drop to speak of).
VEHICLE_LIFT_M = 1e-4

# (label, along, across): signs of the offsets from the spot's centre along axes[0] and
# axes[1]. On a tread axes[0] runs up the climb (towards the riser) and axes[1] to its left.
TREAD_CORNERS = (("front-right", -1, -1), ("front-left", -1, 1),
                 ("back-right", 1, -1), ("back-left", 1, 1))
PLANK_ENDS = (("start", -1, 0), ("end", 1, 0))


@dataclass(frozen=True)
class Placement:
    """One run's test vehicles: ``label`` where on the spot ("centre", "front-left", "start",
    ...), ``spot`` the index into ``vehicle_spots`` (None: a vehicle on every spot), ``on``
    the object under it (None with every spot), ``vehicles`` the boxes ({name, size, mass,
    position, quaternion_wxyz}, world frame) for ``simulate.build_xml``."""
    label: str
    spot: int | None
    on: str | None
    vehicles: tuple[dict, ...]


def footprint(spot: dict) -> tuple[float, float]:
    """The vehicle's (length along axes[0], width along axes[1]) on ``spot``: VEHICLE_SIZE,
    shrunk to VEHICLE_FILL of a region smaller than it."""
    return (min(VEHICLE_SIZE[0], VEHICLE_FILL * float(spot["depth_m"])),
            min(VEHICLE_SIZE[1], VEHICLE_FILL * float(spot["width_m"])))


def spot_frame(spot: dict) -> np.ndarray:
    """(3, 3) rotation whose columns are the spot's along, across and up, world frame."""
    return np.asarray(spot.get("axes", np.eye(3)), float).T


def vehicle_at(spot: dict, name: str, mass_kg: float, along: int = 0,
               across: int = 0) -> dict:
    """A vehicle box on ``spot``: at its centre (0, 0), or pushed to the region's edge along
    axes[0] (``along`` = -1 / +1) and across it (``across``) so that its footprint's edge lies
    on the region's. ``position`` is the box's centre, ``VEHICLE_LIFT_M`` above the surface."""
    sx, sy = footprint(spot)
    R = spot_frame(spot)
    c = (np.asarray(spot["point"], float)
         + R[:, 0] * along * (float(spot["depth_m"]) - sx) / 2
         + R[:, 1] * across * (float(spot["width_m"]) - sy) / 2
         + R[:, 2] * (VEHICLE_SIZE[2] / 2 + VEHICLE_LIFT_M))
    return {"name": name, "size": [sx, sy, VEHICLE_SIZE[2]], "mass": mass_kg,
            "position": c.tolist(), "quaternion_wxyz": R_to_quat(R).tolist()}


def vehicle_mass(plan: dict) -> float:
    return float((plan.get("structure") or {}).get("vehicle_mass_kg") or 0.0)


def vehicles(plan: dict) -> list[dict]:
    """A test vehicle (a box of ``structure.vehicle_mass_kg``) at the centre of each spot:
    each tread's exposed part (stairs), the middle of the plank's stretch (ramp, bridge)."""
    m = vehicle_mass(plan)
    if m <= 0:
        return []
    spots = (plan.get("structure") or {}).get("vehicle_spots") or []
    return [vehicle_at(s, f"vehicle{k}", m) for k, s in enumerate(spots)]


def placements(plan: dict) -> list[Placement]:
    """The runs of a structure plan: the centre run (``vehicles``; with no vehicle mass, the
    structure alone), then a vehicle alone at each corner of each tread (stairs) or at each
    end of each plank's stretch (ramp, bridge)."""
    st = plan.get("structure") or {}
    m = vehicle_mass(plan)
    out = [Placement("centre", None, None, tuple(vehicles(plan)))]
    if m <= 0:
        return out
    where = TREAD_CORNERS if st.get("kind") == "stairs" else PLANK_ENDS
    for k, spot in enumerate(st.get("vehicle_spots") or []):
        for label, along, across in where:
            out.append(Placement(label, k, spot.get("on"),
                                 (vehicle_at(spot, "vehicle", m, along, across),)))
    return out
