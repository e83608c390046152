"""Every shipped example reaches the status it declares; solved plans pass `smplan check`."""

import pytest
import yaml

from conftest import EXAMPLES, SHARED, shared
from planner.output.plan_file import dumps

FILES = sorted(EXAMPLES.glob("*.yaml"))


def test_there_are_examples():
    assert len(FILES) >= 3


@pytest.mark.parametrize("path", [pytest.param(p, marks=[shared(p.stem)] if p.stem in SHARED
                                               else []) for p in FILES], ids=lambda p: p.stem)
def test_example_reaches_declared_status(path, run, solved_plan, tmp_path):
    """The example's plan at its own seed, solved once for the run (what `smplan solve
    <example> -o plan.json` computes: the command is ``solve_file`` and ``dumps``; its exit
    codes and -o are tested in test_cli.py and test_viewer.py), as its JSON reads back."""
    expect = yaml.safe_load(path.read_text())["expect"]
    plan = solved_plan(path.stem)
    assert plan["status"] == expect, plan["explanation"]
    out = tmp_path / "plan.json"
    out.write_text(dumps(plan))
    if expect == "solved":
        assert plan["verification"]["ok"]
        if plan["mechanics"]:
            assert plan["mechanics"]["hand_force_N"] <= plan["mechanics"]["max_hand_force_N"]
        else:
            assert plan["structure"]["kind"] in ("stairs", "ramp", "bridge")
        chk = run("check", out)
        assert chk.exit_code == 0, chk.stdout
        assert "all" in chk.stdout and "checks pass" in chk.stdout
        if (plan.get("robot") or {}).get("base"):
            assert abs(plan["robot"]["base"]["yaw"]) <= 3.1416     # written wrapped
    else:
        ex = plan["explanation"]
        assert ex["attempts"] and ex["closest"]["constraint"]
