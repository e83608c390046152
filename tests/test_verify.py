"""The independent re-check rejects designs that are wrong, from the numbers alone."""
import copy
import json

import pytest

from planner.checks.verify import verify_plan


@pytest.fixture(scope="module")
def plan(solved):
    out = solved("krang_lever_50kg")
    assert out.plan["verification"]["ok"]
    return out.plan


def _failed(plan):
    return [c["name"] for c in verify_plan(plan)["checks"] if not c["ok"]]


def test_plan_passes(plan):
    assert _failed(plan) == []


def test_lever_lifted_off_the_fulcrum_fails(plan):
    bad = copy.deepcopy(plan)
    lever = bad["design"]["roles"]["lever"]
    bad["design"]["objects"][lever]["position"][2] += 0.01
    names = _failed(bad)
    assert any("edge_on_face" in n for n in names)


def test_fulcrum_pushed_into_the_load_fails(plan):
    bad = copy.deepcopy(plan)
    f = bad["design"]["roles"]["fulcrum"]
    bad["design"]["objects"][f]["position"][0] = 2.0
    names = _failed(bad)
    assert any(n.startswith("collision[") for n in names)


def test_understated_hand_force_fails(plan):
    bad = copy.deepcopy(plan)
    bad["mechanics"]["hand_force_N"] *= 0.9
    assert any("as the plan states" in n for n in _failed(bad))


def test_lower_force_limit_fails(plan):
    bad = copy.deepcopy(plan)
    use = next(u for u in bad["design"]["constraints"] if u["template"] == "lever_moment")
    use["args"]["max_force"] = bad["mechanics"]["hand_force_N"] * 0.5
    assert any(n.endswith("hand force (N)") for n in _failed(bad))


def test_check_command_exit_codes(plan, run, tmp_path):
    good = tmp_path / "good.json"
    good.write_text(json.dumps(plan))
    assert run("check", good).exit_code == 0
    bad = copy.deepcopy(plan)
    bad["design"]["objects"][bad["design"]["roles"]["lever"]]["position"][2] += 0.05
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(bad))
    res = run("check", p)
    assert res.exit_code == 1 and "FAIL" in res.stdout
