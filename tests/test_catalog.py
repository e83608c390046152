"""Faces and edges come from the geometry; symmetric features are recognised."""
import numpy as np
import pytest

from planner.inputs.catalog import make_body
from planner.inputs.objects import builtin_catalog


def test_cinder_block_has_three_heights():
    e = builtin_catalog()["cinder_block"].fields
    b = make_body("box", e["size"], e["mass"])
    heights = sorted({round(float(b.height_on(f, b.vertices_O).max()), 6) for f in b.faces})
    assert heights == [0.2, 0.22, 0.44]


def test_box_features_named_by_normals():
    b = make_body("box", [1.0, 0.5, 0.2], 3.0)
    assert sorted(b.faces) == sorted(["+x", "-x", "+y", "-y", "+z", "-z"])
    assert len(b.edges) == 12 and "+x+z" in b.edges
    e = b.edges["+x+z"]
    assert np.allclose(sorted([e.p0_O[1], e.p1_O[1]]), [-0.25, 0.25])
    assert set(b.top_edges("-z")) == {"+x+z", "-x+z", "+y+z", "-y+z"}


def test_prism_faces_include_single_triangle_ends():
    b = make_body("prism", [0.3, 0.25, 0.4], 5.0)
    assert len(b.faces) == 5          # trimesh's facets alone give 3
    assert b.top_edges("-z") == ["+z"]
    assert b.com_O[2] == pytest.approx(-0.25 / 2 + 0.25 / 3)


def test_mesh_faces_are_numbered_facets():
    import trimesh
    from planner.core.resources import objects_dir
    m = trimesh.load(objects_dir() / "meshes" / "hex_log.obj", force="mesh")
    b = make_body("mesh", m.extents, 10.0, file_mesh=m)
    assert len(b.faces) == 8 and all(n.startswith("facet") for n in b.faces)
    assert len(b.edges) == 18


def test_symmetry_classes_of_features():
    b = make_body("box", [0.44, 0.22, 0.20], 15)
    assert {b.canonical("face", f) for f in b.faces} == {"+x", "+y", "+z"}
    top = b.top_edges("-x")
    assert len({b.canonical("edge", e, (("face", "-x"),)) for e in top}) == 2
    # An off-centre mass breaks the symmetry: every face is its own class.
    lop = make_body("box", [0.44, 0.22, 0.20], 15, com_O=[0.05, 0.02, 0.01])
    assert {lop.canonical("face", f) for f in lop.faces} == set(lop.faces)
