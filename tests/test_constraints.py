"""Templates as CasADi residuals: zero on a configuration that meets them, not otherwise."""
from types import SimpleNamespace

import casadi as ca
import numpy as np
import pytest

from conftest import EXAMPLES
from planner.api import load
from planner.model.constraints import TEMPLATES, Feature
from planner.model.continuous import Model
from planner.search import solve as solve_module
from planner.search.solve import BATCH_ROWS, compiled


def _values(model):
    f = ca.Function("r", [model.x], [ca.vertcat(*[r.expr() for r in model.residuals])])
    return lambda x: np.array(f(x)).ravel()


def _on_floor(model, x: float, y: float, yaw: float = 0.0) -> np.ndarray:
    """The variables (u, v, yaw) of an object on the floor at world (x, y): u and v are
    relative to the search box's centre."""
    c, _ = model.scene_frame()
    return np.array([x - c[0], y - c[1], yaw])


@pytest.fixture
def problem():
    return load(EXAMPLES / "krang_lever_50kg.yaml")


def test_registry_has_the_required_templates():
    for t in ("face_on_face", "edge_on_face", "com_over_face", "point_on_face",
              "min_distance", "lever_moment"):
        assert t in TEMPLATES


def test_face_on_face_stacks_one_block_on_another(problem):
    m = Model(problem)
    m.place_on_ground("block1", "-z")
    m.place_free("block2")
    TEMPLATES["face_on_face"].build(m, {"a": Feature("block2", "-z"), "b": Feature("block1", "+z")},
                                    "f")
    r = _values(m)
    # block1 at the search box's centre, yaw 0; block2 straight above it, identity orientation.
    x_ok = np.array([0, 0, 0, 0, 0, 0.3, 1, 0, 0, 0])
    assert np.abs(r(x_ok)).max() < 1e-12
    assert np.abs(r(x_ok + np.r_[0, 0, 0, 0, 0, 0.01, 0, 0, 0, 0])).max() > 1e-3
    assert np.abs(r(x_ok + np.r_[0, 0, 0, 0.5, 0, 0, 0, 0, 0, 0])).max() > 1e-3   # off the top


def test_com_over_face_on_the_ground_always_holds_for_a_box(problem):
    m = Model(problem)
    m.place_on_ground("block1", "-x")
    TEMPLATES["com_over_face"].build(m, {"face": Feature("block1", "-x"), "margin": 0.0}, "c")
    assert np.abs(_values(m)(np.array([1.0, 2.0, 0.7]))).max() == 0.0


def test_min_distance_keeps_corners_outside_a_plane(problem):
    m = Model(problem)
    m.place_on_ground("block1", "-z")
    TEMPLATES["min_distance"].build(m, {"a": "block1", "plane": Feature("load", "-x"),
                                        "min": 0.0}, "d")
    r = _values(m)
    assert np.abs(r(_on_floor(m, 1.0, 0))).max() == 0.0      # well clear of x = 1.775
    assert np.abs(r(_on_floor(m, 1.7, 0))).max() > 0.0       # corners past the load's face


def test_clear_of_keeps_corners_outside_another_hull(problem):
    m = Model(problem)
    m.place_on_ground("block1", "-z")
    TEMPLATES["clear_of"].build(m, {"a": "block1", "b": "load", "min": 0.0}, "c")
    r = _values(m)
    assert np.abs(r(_on_floor(m, 1.0, 0))).max() == 0.0
    assert np.abs(r(_on_floor(m, 1.8, 0))).max() > 0.0       # corners inside the load


def test_candidates_are_scored_only_until_the_deadline(problem, monkeypatch):
    """A solve's candidate scoring looks at the deadline before each batch: the batches
    begun before it score exactly as without a deadline, the rest inf (not evaluated), and
    past it none is evaluated. (A clock of the test's own: the deadline passes after the
    first look, whatever the machine's speed.)"""
    m = Model(problem)
    m.place_on_ground("block1", "-z")
    TEMPLATES["clear_of"].build(m, {"a": "block1", "b": "load", "min": 0.0}, "c")
    comp = compiled(m)
    X = np.random.default_rng(0).uniform(-1.0, 1.0, (2 * BATCH_ROWS + 3, len(m.vars)))
    full = comp.batch_E(X)
    looks = iter([0.0] + [2.0] * 10)
    monkeypatch.setattr(solve_module, "time", SimpleNamespace(monotonic=lambda: next(looks)))
    cut = comp.batch_E(X, deadline=1.0)
    assert np.isfinite(full).all()
    assert np.array_equal(cut[:BATCH_ROWS], full[:BATCH_ROWS])
    assert np.isinf(cut[BATCH_ROWS:]).all()
    assert np.isinf(comp.batch_E(X, deadline=1.0)).all()


def test_the_stroke_functions_cache_keeps_the_recently_used(monkeypatch):
    """A bench worker solves problem after problem: the stroke's Functions are kept for at
    most SAMPLE_CACHE objects' keys, the least recently used dropped first."""
    from collections import OrderedDict
    import planner.model.constraints.lever as lever
    monkeypatch.setattr(lever, "SAMPLE_CACHE", 2)
    monkeypatch.setattr(lever, "_SAMPLE_FUNCTIONS", OrderedDict())
    built = []

    def entry(key):
        return lever._sample_entry(key, lambda: built.append(key) or key)
    entry("a"), entry("b"), entry("a"), entry("c")
    assert list(lever._SAMPLE_FUNCTIONS) == ["a", "c"]
    entry("a"), entry("b")
    assert built == ["a", "b", "c", "b"]
