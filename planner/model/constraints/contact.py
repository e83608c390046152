"""Contact templates: the seed's projection constraints (002 §2.1, Fig. 3) — points of one
object projected onto a face of another must lie on its plane and inside its polygon."""
from __future__ import annotations

import casadi as ca
import numpy as np

from ...physics.mechanics import face_inward_distances
from ..continuous import length_residual
from .base import Template


def face_frame_point(model, feat, p_W):
    """A world point expressed in the frame of the object owning ``feat``."""
    R, p = model.pose(feat.obj)
    return R.T @ (p_W - p)


def add_inside(model, label: str, face_feat, p_W, what: str, margin_m: float = 0.0) -> None:
    face = model.problem.object(face_feat.obj).body.faces[face_feat.name]
    p_O = face_frame_point(model, face_feat, p_W)
    for i, d in enumerate(face_inward_distances(face, p_O)):
        model.add(length_residual(label, f"{what} inside face, edge {i}", d, ">=", margin_m))


def plane_distance(model, face_feat, p_W):
    face = model.problem.object(face_feat.obj).body.faces[face_feat.name]
    p_O = face_frame_point(model, face_feat, p_W)
    return ca.dot(ca.DM(face.normal_O), p_O - ca.DM(face.center_O))


class FaceOnFace(Template):
    """Face a of one object flat against face b of another: normals opposite, a's corners on
    b's plane, a's centre inside b's polygon."""
    NAME = "face_on_face"
    ARGS = {"a": "face", "b": "face"}

    @classmethod
    def build(cls, model, args, label):
        a, b = args["a"], args["b"]
        fa = model.problem.object(a.obj).body.faces[a.name]
        n_a = model.dir_W(a.obj, fa.normal_O)
        fb = model.problem.object(b.obj).body.faces[b.name]
        n_b = model.dir_W(b.obj, fb.normal_O)
        model.add(length_residual(label, "normals opposite (1 + n_a.n_b)", 1 + ca.dot(n_a, n_b),
                                  "==", 0.0))
        for i, v in enumerate(fa.vertices_O):
            model.add(length_residual(label, f"corner {i} to plane", plane_distance(
                model, b, model.point_W(a.obj, v)), "==", 0.0))
        add_inside(model, label, b, model.point_W(a.obj, fa.center_O), "centre")
        model.contacts.append({"a": a.obj, "a_feature": f"face {a.name}", "b": b.obj,
                               "b_feature": f"face {b.name}",
                               "point": model.point_W(a.obj, fa.center_O)})


class EdgeOnFace(Template):
    """An edge of one object (a fulcrum's top edge) lying on a face of another (a lever's
    underside). With ``across`` (default) the face's object crosses the edge at right angles,
    centred, its whole width on the edge — a lever resting across a fulcrum."""
    NAME = "edge_on_face"
    ARGS = {"edge": "edge", "face": "face", "across": "number"}
    OPTIONAL = {"across": 1.0}

    @classmethod
    def build(cls, model, args, label):
        e, f = args["edge"], args["face"]
        edge = model.problem.object(e.obj).body.edges[e.name]
        p0, p1 = model.point_W(e.obj, edge.p0_O), model.point_W(e.obj, edge.p1_O)
        for i, q in enumerate((p0, p1)):
            model.add(length_residual(label, f"edge end {i} to face plane",
                                      plane_distance(model, f, q), "==", 0.0))
        body = model.problem.object(f.obj).body
        across = float(args.get("across", 1.0)) != 0.0
        if across:
            axis = np.eye(3)[body.long_axis]
            d = model.dir_W(f.obj, axis)
            e_dir = (p1 - p0) / edge.length_m
            model.add(length_residual(label, "face's long axis across the edge (cos)",
                                      ca.dot(d, e_dir), "==", 0.0))
            # The crossing point: where the face's centre line meets the edge.
            face = body.faces[f.name]
            c0 = model.point_W(f.obj, face.center_O)
            t = ca.dot(c0 - p0, e_dir)
            pl = model.placements.get(f.obj)
            if pl is not None and pl.kind == "across" and (pl.support, pl.edge, pl.face) == \
                    (e.obj, e.name, f.name):
                # Placed across this edge (``Model.place_across``): its centre line crosses
                # the edge's middle by construction. Said as the number it is: in a turned
                # scene the expression keeps round-off terms in the placement's variables
                # (the edge's direction is only perpendicular to the plank's plane up to
                # 1e-17), so a fulcrum's edge shorter than the plank is wide was no longer
                # a failing constant, and a turned problem lost its proof.
                t = ca.SX(edge.length_m / 2)
            half_w = _half_width(body, f.name)
            model.add(length_residual(label, "face within the edge (start)", t, ">=", half_w))
            model.add(length_residual(label, "face within the edge (end)", t, "<=",
                                      edge.length_m - half_w))
            point = p0 + t * e_dir
            # The crossing lies on the face's centre line, inside its length.
            p_O = face_frame_point(model, f, point)
            width_axis = [i for i in range(3) if i != body.long_axis
                          and abs(face.normal_O[i]) < 0.5][0]
            model.add(length_residual(label, "edge crosses the face's centre line",
                                      p_O[width_axis] - face.center_O[width_axis], "==", 0.0))
            add_inside(model, label, f, point, "crossing")
        else:
            t = model.new_var(f"{label}.t", 0.0, 1.0)
            point = p0 + t * (p1 - p0)
            model.add(length_residual(label, "contact on the edge (start)", t * edge.length_m,
                                      ">=", 0.0))
            model.add(length_residual(label, "contact on the edge (end)", t * edge.length_m,
                                      "<=", edge.length_m))
            add_inside(model, label, f, point, "contact")
        model.contacts.append({"a": f.obj, "a_feature": f"face {f.name}", "b": e.obj,
                               "b_feature": f"edge {e.name}", "point": point})


def _half_width(body, face_name: str) -> float:
    face = body.faces[face_name]
    axes = [i for i in range(3) if i != body.long_axis and abs(face.normal_O[i]) < 0.5]
    return float(body.extents_m[axes[0]]) / 2


class PointOnFace(Template):
    """A point (a load's lift point) on a face's plane and inside its polygon; with ``near``, no
    farther than ``within`` from the plane of another face of the same object (the lever's tip
    end), so the contact is at the tip."""
    NAME = "point_on_face"
    ARGS = {"point": "point", "face": "face", "near": "face", "within": "number"}
    OPTIONAL = {"near": None, "within": 0.02}

    @classmethod
    def build(cls, model, args, label):
        pt, f = args["point"], args["face"]
        p_W = resolve_point(model, pt)
        model.add(length_residual(label, "point to face plane", plane_distance(model, f, p_W),
                                  "==", 0.0))
        add_inside(model, label, f, p_W, "point")
        if args.get("near") is not None:
            model.add(length_residual(label, f"distance from face {args['near'].name}",
                                      -plane_distance(model, args["near"], p_W), "<=",
                                      float(args.get("within", 0.02))))
        model.contacts.append({"a": f.obj, "a_feature": f"face {f.name}", "b": pt.obj,
                               "b_feature": f"{pt.kind} point", "point": p_W})


class SquareToFace(Template):
    """The object's long axis lies in the vertical plane through a face's normal: a lever that
    meets the load square-on rather than at a slant."""
    NAME = "square_to_face"
    ARGS = {"object": "object", "face": "face"}

    @classmethod
    def build(cls, model, args, label):
        body = model.problem.object(args["object"]).body
        d = model.dir_W(args["object"], np.eye(3)[body.long_axis])
        f = args["face"]
        n = model.dir_W(f.obj, model.problem.object(f.obj).body.faces[f.name].normal_O)
        model.add(length_residual(label, "long axis off the face's normal plane (sin)",
                                  d[0] * n[1] - d[1] * n[0], "==", 0.0))


def resolve_point(model, pt):
    if pt.kind == "hand":
        return model.points[("hand", pt.obj)]
    return model.point_W(pt.obj, np.asarray(pt.p_O, float))

