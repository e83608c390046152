"""The kinematics backend: FK and Jacobians agree across numpy/CasADi, push poses re-verify,
and infeasibility from reach or torque is named."""
import copy
import json
import re
import time

import casadi as ca
import numpy as np
import pytest

from conftest import EXAMPLES, ROOT, shared
from planner.checks.verify import verify_plan
from planner.core import budget
from planner.physics.collision import penetrations
from planner.robots import load_robot
from planner.robots.kinematics import hand_point, hand_jacobian
from planner.robots.reach import highest_hand

KRANG = ROOT / "planner" / "robots" / "krang.yaml"


@pytest.mark.parametrize("path", [KRANG, ROOT / "planner" / "robots" / "pedestal_arm.yaml"])
def test_symbolic_and_numeric_kinematics_agree(path):
    chain = load_robot(path).chain
    rng = np.random.default_rng(0)
    n = len(chain.joints)
    b, lean, q = ca.SX.sym("b", 3), ca.SX.sym("l"), ca.SX.sym("q", n)
    p = hand_point(chain, (b[0], b[1], b[2]), lean, [q[i] for i in range(n)])
    f = ca.Function("f", [b, lean, q], [p, ca.jacobian(p, q)])
    for _ in range(5):
        bv, lv = rng.uniform(-1, 1, 3), rng.uniform(-0.3, 0.3)
        qv = rng.uniform(-1, 1, n)
        lv = lv if chain.base.kind == "balancing" else 0.0
        ps, Js = (np.array(v) for v in f(bv, lv, qv))
        assert np.allclose(ps.ravel(), hand_point(chain, tuple(bv), lv, qv), atol=1e-12)
        J = hand_jacobian(chain, tuple(bv), lv, qv)
        assert np.allclose(Js, J, atol=1e-12)
        # and central differences of the numpy hand point
        h = 1e-6
        fd = np.column_stack([(hand_point(chain, tuple(bv), lv, qv + h * e)
                               - hand_point(chain, tuple(bv), lv, qv - h * e)) / (2 * h)
                              for e in np.eye(n)])
        assert np.allclose(fd, J, atol=1e-8)


def test_krang_model_numbers():
    r = load_robot(KRANG)
    assert r.mass_kg == pytest.approx(145.0)
    names = r.chain.names
    assert names[:2] == ["waist", "torso"] and len(names) == 9
    assert {j.name: j.torque_Nm for j in r.chain.joints}["RJ2"] == 216
    assert all(j.braked for j in r.chain.joints if j.name.startswith("RJ"))


@pytest.fixture(scope="module")
def plan100(solved):
    out = solved("krang_lever_100kg")
    assert out.plan["verification"]["ok"]
    return out.plan


def test_push_pose_is_verified(plan100):
    rb = plan100["robot"]
    assert rb["reach_ok"] and rb["torque_ok"] and rb["balance_ok"] and rb["clear_ok"]
    assert abs(rb["balance"]["lean_rad"]) <= rb["balance"]["max_lean_rad"]
    for j, tau in rb["joint_torques_Nm"].items():
        assert abs(tau) <= rb["torque_limits_Nm"][j] * (1 + 1e-6)


def _failed(plan):
    return [c["name"] for c in verify_plan(plan)["checks"] if not c["ok"]]


def test_moved_waist_fails_reach(plan100):
    bad = copy.deepcopy(plan100)
    bad["robot"]["joints"]["waist"] += 0.1
    assert any(": reach: hand at the push point" in n for n in _failed(bad))


def test_understated_torque_fails(plan100):
    bad = copy.deepcopy(plan100)
    bad["robot"]["joint_torques_Nm"]["RJ2"] *= 0.5
    assert any("RJ2 as the plan states" in n for n in _failed(bad))


def test_robot_driven_into_the_load_fails(plan100):
    bad = copy.deepcopy(plan100)
    bad["robot"]["base"]["x"] = 1.9
    assert any(": collision: robot clear" in n for n in _failed(bad))


def test_short_plank_has_a_steep_design(solved):
    # Once "proven infeasible" by restarts that all failed: a steep lever works.
    out = solved("krang_lever_short_plank_steep")
    assert out.exit_code == 0
    assert out.plan["verification"]["ok"]
    assert out.plan["mechanics"]["lever"]["angle_rad"] > 0.4


@shared("weak_arm_torque_bound")
def test_weak_arm_fails_on_torque_without_a_proof(solved):
    out = solved("weak_arm_torque_bound")
    ex = out.plan["explanation"]
    assert out.exit_code == 12
    # The closest design fails on a joint's torque: at lift-off (reachable) or later in the
    # stroke (reachable_along_stroke).
    assert re.match(r"reachable(_along_stroke)?: torque", ex["closest"]["constraint"])
    unproven = [a for a in ex["attempts"] if a["proof"]["certificate"] is None]
    assert unproven and all(a["proof"]["lm_runs"] > 0 for a in unproven)
    assert any(a["proof"]["certificate"] == "bound" for a in ex["attempts"])


def test_show_writes_a_picture(plan100, run, tmp_path):
    p = tmp_path / "plan.json"
    p.write_text(json.dumps(plan100))
    res = run("show", p, "--png", tmp_path / "design.png")
    assert res.exit_code == 0
    assert (tmp_path / "design.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_fcl_reject_sees_interpenetration():
    from planner.api import load
    from planner.model.continuous import Model
    p = load(EXAMPLES / "krang_lever_50kg.yaml")
    m = Model(p)
    m.place_on_ground("block1", "-z")
    m.place_on_ground("block2", "-z")
    assert penetrations(m, np.array([0, 0, 0, 3, 0, 0]), 1e-3) == []
    hit = penetrations(m, np.array([0, 0, 0, 0.2, 0, 0]), 1e-3)
    assert [(a, b) for a, b, _ in hit] == [("block1", "block2")]


def test_bad_robot_files(tmp_path, run):
    text = KRANG.read_text()
    bad = tmp_path / "r.yaml"
    bad.write_text(text.replace("posture: push}", "posture: shove}"))
    res = run("validate", bad)
    assert res.exit_code == 31 and "a braked arm needs a posture" in res.stderr
    bad.write_text(text.replace("home: {waist: 0.2", "home: {wasit: 0.2"))
    res = run("validate", bad)
    assert res.exit_code == 31 and "no joint named wasit" in res.stderr


def test_balance_puts_the_mass_ahead_when_pushing_down_ahead(plan100):
    """A push down ahead of the wheel axis lifts the hand back: the body balances by bringing
    its centre of mass forward, M g a = F h (hand-calculated here from the plan's numbers)."""
    from planner.robots.kinematics import centre_of_mass
    from planner.robots import robot_config
    _, chain, base, lean, q = robot_config(plan100)
    yaw = base[2]
    fwd = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    axis = np.array([base[0], base[1], chain.base.axis_height_m])
    a = (centre_of_mass(chain, base, lean, np.asarray(q)) - axis) @ fwd
    h = (np.array(plan100["mechanics"]["hand_point"]) - axis) @ fwd
    F = plan100["mechanics"]["hand_force_N"]
    assert a * h > 0
    assert chain.mass_kg * 9.81 * a == pytest.approx(F * h, rel=1e-3, abs=0.5)


def test_hand_height_tables_stop_at_the_search_deadline():
    """The reach tables are built inside a node's constraints, where no deadline argument
    reaches: inside a budget scope whose deadline has passed they raise Timeout and cache
    nothing, so the next build (no budget) is whole and the same as one never stopped."""
    chain = copy.deepcopy(load_robot(KRANG).chain)     # a chain of its own: nothing cached
    with budget.until(time.monotonic() - 1.0):
        with pytest.raises(budget.Timeout):
            highest_hand(chain)
    forces, heights = highest_hand(chain)
    again = highest_hand(copy.deepcopy(load_robot(KRANG).chain))
    assert np.array_equal(heights, again[1]) and np.isfinite(heights).all()
