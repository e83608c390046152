"""Geometry the solver and the independent re-check both need, in one place so that neither
reaches into the other: the solver's constraint templates and the re-check (``verify``,
``verify_structure``, the stroke it recomputes) import it; it imports neither.

What is shared is only the *definition* of a few named points and one angle, taken from a
body's faces in its own frame or from three points:

- ``tip_top_corners``: the corners where a lever's tip end face meets its top face;
- ``end_edge``: the corners where a plank's underside meets one of its ends;
- ``tip_over_angle``: the tilt about the pivot axis at which the load's centre of mass comes
  over the pivot.

Everything else the re-check recomputes on its own from the plan's numbers: the bodies
(rebuilt with trimesh), the poses (numpy, from the written quaternions), the distances
(FCL's signed distances where the solver used separating planes), the statics
(``mechanics.lever_statics`` on numpy inputs), the whole stroke and the robot's poses along
it, and the stairs', ramps' and bridges' figures. A mistake in one of the definitions here
would be made by both; a mistake in how either side uses them would not.
"""
from __future__ import annotations

import numpy as np


def _on_face(body, corners_of: str, face: str) -> list:
    """The corners of face ``corners_of`` that lie in the plane of face ``face`` (object
    frame)."""
    f = body.faces[face]
    return [v for v in body.faces[corners_of].vertices_O
            if abs(float((v - f.center_O) @ f.normal_O)) < 1e-9]


def tip_top_corners(body, tip: str, top: str) -> list:
    """The corners shared by a lever's tip end face and its top face (object frame)."""
    return _on_face(body, tip, top)


def end_edge(body, bottom: str, end: str) -> list:
    """The two corners (object frame) where a plank's underside meets one of its ends."""
    return _on_face(body, end, bottom)


def tip_over_angle(P, e_P, c_M) -> float:
    """The load's tilt about the pivot axis (point P, unit direction e_P) at which its centre
    of mass c_M is over the pivot: from there on it goes over by itself."""
    r = c_M - P
    r_perp = r - (r @ e_P) * e_P
    return float(np.arctan2(np.hypot(r_perp[0], r_perp[1]), r_perp[2]))
