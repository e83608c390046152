"""Stairs, bridges and ramps: the domains, the LP path, the cheap necessary conditions, the
re-check and the MuJoCo standing check (issue: stairs, ramp and bridge domains)."""
import copy
import json

import casadi as ca
import pytest
import yaml

from conftest import EXAMPLES
from planner.api import load, solve, solve_file
from planner.checks.verify import verify_plan
from planner.core.status import Status
from planner.model.continuous import Model, length_residual
from planner.physics.simulate import Timeout, simulate_structure, vehicles
from planner.search.ground import applicable, initial_state
from planner.search.solve import affine_form, solve_linear

STRUCTURES = [p for p in sorted(EXAMPLES.glob("*.yaml"))
              if yaml.safe_load(p.read_text())["domain"] in ("stairs", "ramp", "bridge")]
SOLVED = [p for p in STRUCTURES if yaml.safe_load(p.read_text())["expect"] == "solved"]
SIX = EXAMPLES / "stairs_six_box.yaml"
TWO = EXAMPLES / "stairs_two_step_window.yaml"

RAISED = """
smplan: 1
name: bridge-raised
domain: bridge
objects:
  - {name: dock_a, shape: box, size: [1.0, 2.0, 0.6], mass: 5000, fixed: true,
     pose: {xyz: [0.0, 0.0, 0.3]}}
  - {name: dock_b, shape: box, size: [1.0, 2.0, 0.9], mass: 5000, fixed: true,
     pose: {xyz: [2.5, 0.0, 0.45]}}
  - {name: crate, shape: box, size: [0.6, 0.5, 0.3], mass: 10, pose: {xyz: [0, 2, 0.15]}}
  - {name: plank, shape: box, size: [2.0, 0.14, 0.05], mass: 7, pose: {xyz: [0, 3, 0.025]}}
goal:
  span: {from: dock_a, to: dock_b}
  min_overlap: 0.15
  max_slope: MAX_SLOPE
"""


@pytest.fixture(scope="module")
def plans(solved_plan):
    return {p.stem: solved_plan(p.stem) for p in SOLVED}


def test_there_are_structure_examples():
    domains = {yaml.safe_load(p.read_text())["domain"] for p in SOLVED}
    assert domains == {"stairs", "ramp", "bridge"}
    assert {yaml.safe_load(p.read_text())["domain"] for p in STRUCTURES
            if yaml.safe_load(p.read_text())["expect"] == "infeasible"} >= {"stairs", "bridge"}


@pytest.mark.parametrize("name", [p.stem for p in SOLVED])
def test_every_solved_structure_stands_in_mujoco(plans, name):
    plan = plans[name]
    assert plan["verification"]["ok"]
    rep, _ = simulate_structure(plan)
    assert rep["stood"], rep
    assert rep["vehicles"] == len(plan["structure"]["vehicle_spots"]) >= 1
    assert rep["vehicle_mass_kg"] == 20.0


def test_the_seeds_two_step_stairs(plans):
    st = plans["stairs_two_step_window"]["structure"]
    # One crate as the first step, two stacked as the second (seed 002 §2.1).
    assert [len(s["column"]) for s in st["steps"]] == [2, 1]
    assert st["steps"][0]["height_m"] == pytest.approx(0.6)
    assert all(s["rise_m"] <= 0.32 + 1e-9 for s in st["steps"]) and st["first_rise_m"] <= 0.32
    assert all(s["tread_m"] >= 0.35 - 1e-3 for s in st["steps"])
    assert st["lane_width_m"] >= 0.4 - 1e-3
    # The LP centres the stack: the top crate right over the bottom one.
    top = st["steps"][0]["stability"][0]
    assert top["margin_support_m"] == pytest.approx(0.25, abs=1e-6)


def test_six_box_stairs_uses_all_six_and_the_lp(plans):
    plan = plans["stairs_six_box"]
    assert sorted(len(s["column"]) for s in plan["structure"]["steps"]) == [1, 2, 3]
    s = plan["stats"]
    assert s["lp_solves"] > 0 and s["restarts"] == 0


def test_lp_off_reaches_the_same_verdicts(solved):
    on, off = solved(SIX.stem), solve(load(SIX), variant="no_lp")
    assert on.status is off.status is Status.SOLVED
    assert off.plan["stats"]["lp_solves"] == 0 and off.plan["stats"]["restarts"] > 0
    assert verify_plan(off.plan)["ok"]


def test_same_problem_same_plan():
    a, b = solve_file(SIX).plan, solve_file(SIX).plan
    for p in (a, b):
        p["stats"].pop("time_s")
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


def test_too_high_is_proven_from_the_heights_alone(solved):
    out = solved("stairs_too_high_no_design")
    s = out.plan["stats"]
    assert out.status is Status.INFEASIBLE
    # Every node failed a constant: no LP, no LM.
    assert s["solves"] == s["constant_fails"] > 0 and s["restarts"] == 0 and s["lp_solves"] == 0
    assert out.plan["explanation"]["closest"]["constraint"].startswith("column_reach")


def test_too_wide_bridge_is_proven_from_the_lengths(solved):
    out = solved("bridge_too_wide_no_design")
    assert out.status is Status.INFEASIBLE
    assert out.plan["stats"]["restarts"] == 0
    assert out.plan["explanation"]["closest"]["constraint"].startswith("plank_length")


def test_identical_boxes_are_tried_once():
    p = load(SIX)
    first = list(applicable(p, initial_state(p)))
    assert {ga.args["b"] for ga in first} == {"crate1"}
    # 3 base faces (a box's opposite faces are one) x 2 quarter turns.
    assert len(first) == 6


def test_a_box_used_under_a_stack_does_not_hide_its_classmates():
    p = load(TWO)
    state = initial_state(p)
    # crate_a under the stack: no fact names it any more, but crate_c is still free.
    state = (state - {("free", "crate_a"), ("free", "crate_b")}) | {("idle",), ("stepped",)}
    starts = {ga.args["b"] for ga in applicable(p, state) if ga.action.name == "start_column"}
    assert starts == {"crate_c"}


def _model(lo, hi):
    p = load(TWO)
    m = Model(p)
    x = m.new_var("x", -1.0, 1.0)
    m.add(length_residual("c[a]", "x low", x, ">=", lo))
    m.add(length_residual("c[b]", "x high", x, "<=", hi))
    return m


def test_lp_solves_a_feasible_node_with_slack():
    m = _model(0.2, 0.5)
    out = solve_linear(m, affine_form(m))
    assert out.feasible and out.method == "lp"
    assert 0.2 < out.x[0] < 0.5                       # pushed inside, not on a bound


def test_lp_proves_infeasibility_and_names_the_new_condition():
    m = _model(0.5, 0.2)
    out = solve_linear(m, affine_form(m), inherited=1)
    assert not out.feasible
    assert out.worst.residual.constraint == "c[b]"    # the parent's row is held


def test_nonlinear_nodes_are_not_linear():
    m = _model(0.2, 0.5)
    m.add(length_residual("c[n]", "x squared", m.syms[0] * m.syms[0], "<=", 1.0))
    assert affine_form(m).A is None
    k = Model(load(TWO))
    k.add(length_residual("c[k]", "a constant", ca.SX(2.0), "<=", 1.0))
    assert k.dead == 0                                 # failed as it was added


def test_a_stack_pushed_off_its_support_fails_check_and_falls(plans):
    plan = copy.deepcopy(plans["stairs_two_step_window"])
    top = plan["design"]["objects"]["crate_b"]
    top["position"][0] -= 0.4           # COM 0.1 m beyond crate_a's front edge
    v = verify_plan(plan)
    assert not v["ok"]
    bad = [c["name"] for c in v["checks"] if not c["ok"]]
    assert any("stack_stable[crate_b]" in n for n in bad)
    assert not simulate_structure(plan)[0]["stood"]


def test_the_vehicle_counts_for_stability(plans):
    plan = copy.deepcopy(plans["stairs_two_step_window"])
    # Move the top crate back 0.25 m: its own COM still over crate_a (margin 0), but a 20 kg
    # vehicle at the tread's front corner is not.
    plan["design"]["objects"]["crate_b"]["position"][0] -= 0.24
    v = verify_plan(plan)
    bad = [c["name"] for c in v["checks"] if not c["ok"]]
    assert any("vehicle anywhere on the tread" in n for n in bad), bad
    assert not any(n.startswith("stack_stable[crate_b]") for n in bad)


@pytest.mark.parametrize("slope,action", [(0.1, "place_level_bridge"),
                                          (0.3, "place_sloped_bridge")])
def test_bridge_between_docks_of_different_heights(tmp_path, slope, action):
    f = tmp_path / "raised.yaml"
    f.write_text(RAISED.replace("MAX_SLOPE", str(slope)))
    out = solve_file(f)
    assert out.status is Status.SOLVED
    names = [a["name"] for a in out.plan["design"]["actions"]]
    assert names[-1] == action
    if slope == 0.1:                    # too steep to slope: raised on the crate, then level
        assert names[0] == "raise_near" and out.plan["stats"]["lp_solves"] >= 1
    else:
        assert out.plan["structure"]["slope_rad"] <= 0.3 + 1e-3
    assert out.plan["verification"]["ok"]
    assert simulate_structure(out.plan)[0]["stood"]


def test_ramp_lands_on_the_platform(plans):
    st = plans["ramp_platform"]["structure"]
    assert st["slope_rad"] <= 0.3 + 1e-3 and st["overlap_m"] >= 0.15 - 1e-3
    assert st["foot_x_m"] < st["edge_x_m"]                 # from the ground at smaller x
    assert st["contact_from_foot_m"] >= 1.2                 # past the plank's middle
    assert vehicles(plans["ramp_platform"])[0]["mass"] == 20.0


def test_simulate_cli_on_a_structure(run, plans, tmp_path):
    p = tmp_path / "stairs.json"
    p.write_text(json.dumps(plans["stairs_two_step_window"]))
    png, rep = tmp_path / "frames.png", tmp_path / "rep.json"
    res = run("simulate", p, "--frames", png, "-o", rep)
    assert res.exit_code == 0, res.stdout
    assert "stood still" in res.stdout and png.stat().st_size > 0
    assert json.loads(rep.read_text())["stood"]


@pytest.mark.parametrize("goal,key", [
    ("reach: {height: 0.8}\n  max_rise: 0.3", "reach"),
    ("reach: {height: 0.8, at: {x: 2.0}}", "goal"),
    ("reach: {height: -1, at: {x: 2.0}}\n  max_rise: 0.3", "height"),
])
def test_bad_stairs_goals_are_input_errors(run, tmp_path, goal, key):
    text = TWO.read_text()
    head = text[: text.index("goal:")]
    f = tmp_path / "bad.yaml"
    f.write_text(head + "goal:\n  " + goal + "\n")
    res = run("solve", f)
    assert res.exit_code == 31
    assert key in res.stderr and "bad.yaml" in res.stderr and "Traceback" not in res.stderr


def test_a_span_must_name_fixed_objects(run, tmp_path):
    text = (EXAMPLES / "bridge_gap.yaml").read_text().replace("to: dock_b", "to: plank_long")
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    res = run("solve", f)
    assert res.exit_code == 31 and "fixed object" in res.stderr and "span" in res.stderr


def test_plans_validate_against_the_schema(run, plans, tmp_path):
    for name, plan in plans.items():
        p = tmp_path / f"{name}.json"
        p.write_text(json.dumps(plan))
        assert run("validate", p).exit_code == 0


def test_krang_builds_the_stairs_bottom_up(plans):
    plan = plans["stairs_two_step_window"]
    placed = [s["object"] for s in plan["executor"] if s["primitive"] == "place"]
    assert sorted(placed) == ["crate_a", "crate_b", "crate_c"]
    for i, name in enumerate(placed):
        support = plan["design"]["objects"][name]["support"]
        assert support == "ground" or support in placed[:i]     # its support placed first
    assert all(s["ok"] for s in plan["executor"])


def test_descent_bound():
    from planner.model.constraints.structure import descent
    # Below a 0.9 m step with rises of 0.3 m: steps at >= 0.6 and >= 0.3 m (0.9 m of columns).
    assert descent(0.9, 0.3) == pytest.approx(0.9)
    assert descent(0.3, 0.3) == 0.0 and descent(0.31, 0.3) == pytest.approx(0.01)


RANDOM = [(2 + s % 5, s) for s in (3, 9, 13, 23, 29)]


@pytest.mark.parametrize("n,seed", RANDOM)
def test_random_stairs_lp_and_lm_agree_and_lp_designs_stand(n, seed):
    from planner.bench.generate import random_stairs
    p = load(EXAMPLES / "generated.yaml", data=random_stairs(n, seed))
    lp, lm = solve(p, timeout_s=120), solve(p, timeout_s=120, variant="no_lp")
    # The LP is exact on every node and the search the same: whatever LM finds, it finds.
    if lm.status is Status.SOLVED:
        assert lp.status is Status.SOLVED
    if lp.status is Status.SOLVED:
        assert lp.plan["verification"]["ok"]
        assert simulate_structure(lp.plan)[0]["stood"]
    else:
        assert lp.status is Status.INFEASIBLE and lp.plan["explanation"]["closest"]


def test_ramp_to_a_bare_sill_is_raised_on_boxes(plans, solved):
    plan = plans["ramp_raised_window"]
    st = plan["structure"]
    assert st["support"] == ["crate_a", "crate_b"]
    assert 0.9 - 0.02 <= st["support_top_m"] <= 0.9 + 1e-9
    assert st["slope_rad"] <= 0.45 + 1e-3 and st["overlap_m"] >= 0.15 - 1e-3
    names = [c["name"] for c in plan["verification"]["checks"]]
    assert any("support stands with the plank's load on its edge" in n for n in names)
    # Nothing at the sill to lean on: the plain ramp was refused on that, by a constant.
    out = solved("ramp_raised_window")
    first = out.search.attempts[0]
    assert first.path[-1].startswith("place_ramp") and "front top edge" in first.message


def test_a_bad_placement_in_a_domain_file_is_an_input_error(run, tmp_path):
    from conftest import ROOT
    text = (ROOT / "domains" / "stairs.yaml").read_text()
    bad = text.replace("place: {$b: {on: $s, base: $base, turn: $turn}}",
                       "place: {$b: {on: $s, turn: $turn}}")
    assert bad != text
    (tmp_path / "mystairs.yaml").write_text(bad)
    prob = TWO.read_text().replace("domain: stairs", "domain: mystairs.yaml").replace(
        "robot: krang", "")
    (tmp_path / "p.yaml").write_text(prob)
    res = run("solve", tmp_path / "p.yaml")
    assert res.exit_code == 31
    assert "mystairs.yaml" in res.stderr and "base" in res.stderr
    assert "Traceback" not in res.stderr


def test_a_structure_simulation_stops_at_its_deadline(plans):
    """The structures' MuJoCo run looks at the deadline as the lever's does (`--timeout`)."""
    with pytest.raises(Timeout):
        simulate_structure(plans["bridge_gap"], deadline=0.0)
