"""The lever design at the corners of a tolerance box (planner/checks/tolerance.py): the lever
laid down again where a corner puts it, the friction corners that stand for the whole range,
and a design that works only at its exact pose refused with the corner named."""
import dataclasses
import itertools

import numpy as np
import pytest

from planner.checks.scene import Scene
from planner.checks.tolerance import (Perturbation, applied, friction_corners,
                                      perturbed_plan, pose_corners, reseat)
from planner.checks.verify import analyse, lever_setup
from planner.inputs.tolerance import Tolerance
from planner.physics.stroke import run

CORNER = Perturbation(fulcrum_along_m=0.02, fulcrum_across_m=-0.02, fulcrum_yaw_rad=0.05,
                      lever_slide_m=0.02, lever_yaw_rad=-0.05)


def _lever_use(plan):
    return next(u["args"] for u in plan["design"]["constraints"]
                if u["template"] == "lever_moment")


@pytest.fixture
def plan50(solved_plan):
    return solved_plan("krang_lever_50kg")          # a copy of its own for each test


def test_no_perturbation_is_the_planned_pose(plan50):
    a = _lever_use(plan50)
    out = perturbed_plan(plan50, a, Perturbation())
    for name in (a["lever_face"][0], a["edge"][0]):
        np.testing.assert_allclose(out["design"]["objects"][name]["position"],
                                   plan50["design"]["objects"][name]["position"], atol=1e-9)
    np.testing.assert_allclose(out["mechanics"]["hand_point"],
                               plan50["mechanics"]["hand_point"], atol=1e-9)


def test_the_lever_rests_on_the_moved_edge_and_the_lift_point(plan50):
    a = _lever_use(plan50)
    sc = Scene(plan50)
    (lever, bottom), (fulc, edge_name) = a["lever_face"], a["edge"]
    poses, _, slide = reseat(sc, a, CORNER)
    assert slide == 0.02                               # short of the slot's back wall
    moved = Scene(perturbed_plan(plan50, a, CORNER))
    body = moved.bodies[lever]
    top = body.faces[body.opposite_face(bottom)]
    edge = moved.bodies[fulc].edges[edge_name]
    for p_O in (edge.p0_O, edge.p1_O):                 # the edge lies on the bottom face
        assert abs(moved.plane_dist([lever, bottom], moved.W1(fulc, p_O))) < 1e-8
    A = moved.W1(a["load"], plan50["scene"]["objects"][a["load"]]["lift"])
    assert abs(moved.plane_dist([lever, top.name], A)) < 1e-8
    # The lift point sits 2 cm further from the lever's tip end than planned.
    tip = body.faces[a["tip"][1]]
    before = (sc.to_O(lever, A) - tip.center_O) @ tip.normal_O
    after = (moved.to_O(lever, A) - tip.center_O) @ tip.normal_O
    assert after - before == pytest.approx(-0.02, abs=1e-9)
    # The fulcrum moved 2 cm towards the load, 2 cm to the right and turned 0.05 rad.
    R0, p0 = sc.poses[fulc]
    R1, p1 = poses[fulc]
    assert np.linalg.norm(p1 - p0) == pytest.approx(0.02 * np.sqrt(2), abs=1e-12)
    assert np.arctan2((R1 @ R0.T)[1, 0], (R1 @ R0.T)[0, 0]) == pytest.approx(0.05)


def test_a_lever_slid_into_the_slot_stops_at_its_back_wall(plan50):
    """A slide past the slot's back wall is the slide to it: the robot lets the lever slide
    into the load, and the wall stops it (``reseat``)."""
    a = _lever_use(plan50)
    slot = next(u["args"] for u in plan50["design"]["constraints"] if u["template"] == "in_slot")
    for deep in (Perturbation(lever_slide_m=0.05),
                 dataclasses.replace(CORNER, lever_slide_m=0.12, fulcrum_along_m=-0.02)):
        moved, made = applied(Scene(plan50), a, deep)
        assert made.to_wall and 0 < made.lever_slide_m < deep.lever_slide_m
        assert "(to its back wall)" in made.describe()
        sc = Scene(moved)
        V = sc.W(a["lever_face"][0], sc.bodies[a["lever_face"][0]].mesh.convex_hull.vertices)
        deepest = -min(sc.plane_dist(slot["plane"], v) for v in V)
        assert deepest == pytest.approx(plan50["scene"]["objects"]["load"]["lift_depth"],
                                        abs=1e-7)
    short, made = applied(Scene(plan50), a, Perturbation(lever_slide_m=0.005))
    assert not made.to_wall and made.lever_slide_m == 0.005


def test_mirrored_corners_of_a_mirrored_scene_agree(plan50):
    """The 50 kg scene is symmetric about the lever's vertical plane (y = 0): a corner and
    its mirror image (across and both turns negated) must give the same stroke. A sign error
    in how a corner moves the fulcrum or turns the lever breaks this."""
    a = _lever_use(plan50)
    mirror = dataclasses.replace(CORNER, fulcrum_across_m=-CORNER.fulcrum_across_m,
                                 fulcrum_yaw_rad=-CORNER.fulcrum_yaw_rad,
                                 lever_yaw_rad=-CORNER.lever_yaw_rad)
    peaks = [run(lever_setup(Scene(perturbed_plan(plan50, a, c)), a)[0])["peak_hand_force_N"]
             for c in (CORNER, mirror)]
    assert peaks[0] == pytest.approx(peaks[1], rel=1e-9)
    plain = run(lever_setup(Scene(plan50), a)[0])["peak_hand_force_N"]
    assert abs(peaks[0] - plain) > 1.0                  # and the corner does change it


def test_the_friction_range_is_decided_at_its_ends(plan50):
    """The forces depend on the tip's friction alone, which grows with the load's ground's
    coefficient and is cut at plus or minus the tip's, each its worst at an end of the range
    (``friction_corners``): no pair of coefficients inside does worse."""
    a = _lever_use(plan50)
    setup = lever_setup(Scene(perturbed_plan(plan50, a, CORNER)), a)[0]
    lo, hi = 0.3, 0.9
    corners = friction_corners(Tolerance(friction=(lo, hi)), 0.6, 0.6, 0.6, 0.6)
    assert corners == [(lo, lo, lo, lo), (hi, lo, lo, hi), (hi, lo, lo, lo), (lo, lo, lo, hi)]

    def at(mu_tip, mu_pivot):
        q = dataclasses.replace(setup.q, mu_tip=mu_tip, mu_pivot=mu_pivot)
        st = run(dataclasses.replace(setup, q=q))
        return np.array([st["peak_hand_force_N"], st["max_fulcrum_friction_ratio"],
                         st["max_fulcrum_ground_friction_ratio"],
                         -st["min_fulcrum_cop_inside_m"]])
    ends = np.max([at(t, p) for t, _, _, p in corners], axis=0)
    assert abs(at(lo, lo)[0] - at(hi, hi)[0]) > 1.0     # friction matters here
    grid = np.linspace(lo, hi, 4)
    for mu_tip, mu_pivot in itertools.product(grid, grid):
        assert np.all(at(mu_tip, mu_pivot) <= ends + 1e-9), (mu_tip, mu_pivot)


def test_a_plans_box_reads_back_as_a_problems(tmp_path):
    """``friction: null``, as a plan writes a box without a range, is a problem's too."""
    from conftest import EXAMPLES
    from planner.api import load
    p = tmp_path / "p.yaml"
    p.write_text((EXAMPLES / "krang_lever_50kg.yaml").read_text().replace(
        "goal:\n", "tolerance: {position: 0.01, friction: null}\ngoal:\n"))
    assert load(p).tolerance == Tolerance(0.01, 0.05, None)       # yaw: Krang's placement


def test_pose_corners():
    assert len(pose_corners(Tolerance(0.02, 0.05))) == 32
    assert len(pose_corners(Tolerance(0.02, 0.0))) == 8
    assert pose_corners(Tolerance()) == [Perturbation()]


def test_a_design_that_works_only_at_its_pose_is_refused_naming_the_corner(plan50):
    """The 50 kg design's stroke ends where Krang's hand just reaches: 2 cm and 0.05 rad off,
    it cannot follow the lever down to the end. The plan's other checks still pass."""
    plan50["scene"]["tolerance"] = {"position": 0.02, "yaw": 0.05, "friction": None}
    v = analyse(plan50).verification
    t = v["tolerance"]
    assert not v["ok"] and not t["ok"]
    assert all(c["ok"] for c in v["checks"] if ": tolerance: " not in c["name"])
    assert t["pose_corners"] == 32 and t["stroke_runs"] == 32 and not t["unseated"]
    bad = [f for f in t["failures"] if "robot follows the hand point" in f["check"]]
    assert bad and "fulcrum +0.02 m towards the load" in bad[0]["at_text"]
    assert bad[0]["at"]["fulcrum_along_m"] == 0.02
    assert t["worst_peak_hand_force_N"] > plan50["mechanics"]["stroke"]["peak_hand_force_N"]


def test_without_tolerance_the_re_check_is_as_before(plan50):
    v = analyse(plan50).verification
    assert v["ok"] and "tolerance" not in v
    assert not any(": tolerance: " in c["name"] for c in v["checks"])


@pytest.fixture(scope="module")
def tight():
    """The 50 kg problem with a 3 mm / 0.005 rad box, solved once for the module."""
    from conftest import EXAMPLES
    from planner.api import load, solve
    problem = load(EXAMPLES / "krang_lever_50kg.yaml")
    return solve(dataclasses.replace(problem, tolerance=Tolerance(0.003, 0.005)))


# The tests that read ``tight`` on one xdist worker: a module's fixture is set up once per
# worker that runs one of its tests (the 27 s solve was made on both).
@pytest.mark.xdist_group("tolerance_tight")
def test_solve_with_a_tolerance_finds_a_design_that_passes_it(tmp_path, run, plan50, tight):
    """3 mm and 0.005 rad already refuse the design of the plain problem (its stroke ends at
    the edge of Krang's reach); the search goes on to one that works at every corner, and
    the plan says so. ``smplan check`` repeats the corners from the plan alone."""
    from planner.output.plan_file import dumps
    assert tight.exit_code == 0, tight.plan["explanation"]
    plan = tight.plan
    assert plan["scene"]["tolerance"] == {"position": 0.003, "yaw": 0.005, "friction": None}
    t = plan["verification"]["tolerance"]
    assert t["ok"] and t["stroke_runs"] == 32 and t["failures"] == []
    assert plan["design"]["objects"] != plan50["design"]["objects"]
    push = next(step for step in plan["executor"] if step["primitive"] == "push")
    assert push["force_N"] == pytest.approx(t["worst_peak_hand_force_N"])
    assert push["nominal_force_N"] == pytest.approx(plan["mechanics"]["stroke"]["peak_hand_force_N"])
    assert push["force_N"] > push["nominal_force_N"]
    from planner.cli import _summary
    assert "within tolerance (0.003 m, 0.005 rad; 32 corners): peak up to" in _summary(plan)
    (tmp_path / "plan.json").write_text(dumps(plan))
    assert run("check", tmp_path / "plan.json").exit_code == 0
    assert run("validate", tmp_path / "plan.json").exit_code == 0


def test_a_search_device_proves_nothing():
    """A tolerance's margins are search devices: tighter than the design needs. A constant
    one that fails must not end the node as proven infeasible (``Model.dead``, the constant
    certificate), as the same condition untightened does."""
    import casadi as ca

    from conftest import EXAMPLES
    from planner.api import load
    from planner.model.continuous import Model, length_residual
    problem = load(EXAMPLES / "krang_lever_50kg.yaml")
    for device, dead in ((True, None), (False, 0)):
        m = Model(problem)
        m.add(length_residual("c", "a height", ca.SX(1.0), "<=", 0.5, device=device))
        assert m.dead == dead


@pytest.mark.xdist_group("tolerance_tight")
def test_a_tolerance_tightens_the_search_devices_only_under_it(solved, tight):
    """Without ``tolerance`` the lever's models are what they were (no device residuals);
    with one, the bite is held ``position`` (less the contact tolerance) and the tightened
    limits are marked as devices."""
    plain = solved("krang_lever_50kg").search.model
    assert not any(r.device for r in plain.residuals)
    model = tight.search.model
    devices = {r.what for r in model.residuals if r.device}
    assert "hand height where the push ends" in devices
    assert any(w.startswith("hand height at lift-off") for w in devices)
    assert any("short of the slot's back wall" in w for w in devices)
    bite = [r for r in model.residuals if r.what.startswith("lift point's distance") and
            r.op == ">="]
    assert bite and all(r.limit == pytest.approx(0.002) and not r.device for r in bite)
