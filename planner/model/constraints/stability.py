"""The seed's COM-face constraint: the centre of mass projects inside the support face."""
from __future__ import annotations

import casadi as ca

from ...core.tolerances import TOL
from ...physics.mechanics import face_inward_distances
from ..continuous import length_residual
from .base import Template


class ComOverFace(Template):
    """The object's centre of mass, projected along gravity, inside its (horizontal) support
    face, by ``margin`` metres."""
    NAME = "com_over_face"
    ARGS = {"face": "face", "margin": "number"}
    OPTIONAL = {"margin": 0.0}

    @classmethod
    def build(cls, model, args, label):
        f = args["face"]
        o = model.problem.object(f.obj)
        R, p = model.pose(f.obj)
        com_W = R @ ca.DM(o.body.com_O) + p
        face = o.body.faces[f.name]
        # Project the COM onto the face plane along z, in world terms, then into the frame.
        n_W = R @ ca.DM(face.normal_O)
        c_W = R @ ca.DM(face.center_O) + p
        t = ca.dot(c_W - com_W, n_W) / n_W[2]
        foot_W = com_W + t * ca.DM([0, 0, 1.0])
        foot_O = R.T @ (foot_W - p)
        margin = float(args.get("margin", 0.0))
        for i, d in enumerate(face_inward_distances(face, foot_O)):
            model.add(length_residual(label, f"COM inside face, edge {i}", d, ">=", margin,
                                      TOL.margin_m))
