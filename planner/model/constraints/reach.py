"""``reach_band``: until the kinematics backend lands, the robot can push at a point whose
height lies in the band its robot file gives (the JSON calls this ``reach_band``, not
``reach``)."""
from __future__ import annotations

from ...core.tolerances import TOL
from ..continuous import length_residual
from .base import Template
from .contact import resolve_point


class ReachBand(Template):
    NAME = "reach_band"
    ARGS = {"point": "point", "band": "band"}

    @classmethod
    def build(cls, model, args, label):
        lo, hi = args["band"]
        z = resolve_point(model, args["point"])[2]
        model.add(length_residual(label, "hand height", z, ">=", lo, TOL.margin_m))
        model.add(length_residual(label, "hand height", z, "<=", hi, TOL.margin_m))
