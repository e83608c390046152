"""Executor steps: complete for the lever examples, within Krang's limits, re-checked."""
import copy
import dataclasses
import json

import numpy as np
import pytest

from conftest import EXAMPLES
from planner.api import check_plan, load
from planner.checks.verify import analyse
from planner.output.executor import build_executor, overturn_force_curve
from planner.output.plan import build_plan, partial_plan
from planner.output.plan_file import round_floats

LEVER_100KG = EXAMPLES / "krang_lever_100kg.yaml"


@pytest.fixture(scope="module")
def out100(solved):
    return solved(LEVER_100KG.stem)


@pytest.fixture(scope="module")
def plan100(out100):
    return out100.plan


def test_lever_plan_carries_every_primitive(plan100):
    prims = [s["primitive"] for s in plan100["executor"]]
    assert prims == ["reorient", "lift", "carry", "place", "lift", "carry", "place", "push"]
    assert all(s["ok"] for s in plan100["executor"])
    assert [s["step"] for s in plan100["executor"]] == list(range(1, 9))


def test_overturn_matches_the_box_formula():
    # A 0.2 m deep, 0.22 m high 15 kg block pushed at 3/4 height: F(0) = m g (a/2) / (0.75 h).
    th, F, th_star = overturn_force_curve(15, 9.81, 0.1, 0.11, 0.2, 0.165)
    assert F[0] == pytest.approx(15 * 9.81 * 0.1 / 0.165)
    assert th_star == pytest.approx(np.arctan(0.2 / 0.22))
    assert F[-1] == pytest.approx(0, abs=1e-9) and np.all(np.diff(F) < 0)


def test_reorient_names_the_edge_that_stays_put(plan100):
    r = plan100["executor"][0]
    assert (r["from_base_face"], r["to_base_face"], r["pivot_edge"]) == ("+x", "+z", "+x+z")
    # On end, 0.44 m high, tipped over its 0.2 m side onto its broad face, pushed at 3/4 of
    # its height; rel 1e-4: it stands at rpy 1.5708, not exactly pi/2.
    assert r["peak_force_N"] == pytest.approx(15 * 9.81 * 0.10 / (0.75 * 0.44), rel=1e-4)


def test_lift_grip_is_seed_equation_5(plan100):
    lift = plan100["executor"][1]
    assert lift["grip_force_N"] == pytest.approx(15 * 9.81 / (2 * 0.6))


def test_carry_puts_the_centre_of_mass_midway(plan100):
    lever = next(n for n, o in plan100["design"]["objects"].items() if o["role"] == "lever")
    carry = next(s for s in plan100["executor"] if s["primitive"] == "carry"
                 and s["object"] == lever)
    a, b = (np.array(p) for p in carry["hold_points"])
    com = np.array(plan100["scene"]["objects"][lever]["initial"]["position"])
    assert np.allclose((a + b) / 2, com) and np.linalg.norm(b - a) == pytest.approx(0.5646)
    assert carry["equalize"]["trigger"] == 1.0 and carry["equalize"]["settle_time_s"] == 0.1


def test_no_reorient_when_an_equivalent_face_is_down(plan100):
    from planner.core.geometry import R_to_quat, quat_to_R
    plan = copy.deepcopy(plan100)
    o = plan["design"]["objects"]["block1"]
    n = {"x": 0, "y": 1, "z": 2}[o["base_face"][1]]
    flip = np.diag([1.0, 1.0, 1.0])
    flip[(n + 1) % 3, (n + 1) % 3] = flip[n, n] = -1.0        # 180° about a third axis
    R = quat_to_R(o["quaternion_wxyz"]) @ flip                # the opposite face down
    plan["scene"]["objects"]["block1"]["initial"]["quaternion_wxyz"] = R_to_quat(R).tolist()
    assert "reorient" in [s["primitive"] for s in plan100["executor"]]
    assert "reorient" not in [s["primitive"] for s in build_executor(plan)]


def test_check_rebuilds_the_executor(plan100, run, tmp_path):
    bad = copy.deepcopy(plan100)
    bad["executor"][1]["grip_force_N"] *= 0.5
    assert any("executor step 2 lift" in c["name"] and not c["ok"]
               for c in check_plan(bad)["checks"])
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(bad))
    assert run("check", p).exit_code == 1


def test_forces_plot(plan100, run, tmp_path):
    p = tmp_path / "plan.json"
    p.write_text(json.dumps(plan100))
    res = run("show", p, "--forces", tmp_path / "f.png")
    assert res.exit_code == 0 and (tmp_path / "f.png").stat().st_size > 10_000


def test_rebuilding_is_deterministic(plan100):
    bare = {k: v for k, v in plan100.items() if k != "executor"}
    assert json.dumps(build_executor(bare)) == json.dumps(build_executor(copy.deepcopy(bare)))


def test_the_plan_and_the_push_state_the_stroke_the_recheck_computed(out100):
    """The accepted design's analysis is handed on whole: the plan builder writes its stroke
    and the executor's push reads that one, neither computes its own."""
    problem, r = load(LEVER_100KG), out100.search
    a = analyse(partial_plan(problem, r.model, r.x, r.path))
    assert round_floats(a.stroke) == out100.plan["mechanics"]["stroke"]
    assert a.verification["ok"] and out100.plan["verification"]["ok"]
    marked = dataclasses.replace(a, stroke={**a.stroke, "stroke_m": 1.25})
    plan = build_plan(problem, r, 0.0, marked, str(LEVER_100KG))
    assert plan["mechanics"]["stroke"]["stroke_m"] == 1.25
    assert next(s for s in plan["executor"] if s["primitive"] == "push")["stroke_m"] == 1.25
