"""The whole stroke and the MuJoCo physics check (issue: stroke + simulate)."""
import copy
import json

import numpy as np
import pytest
import yaml

from conftest import EXAMPLES
from planner.api import load
from planner.checks.verify import verify_plan
from planner.physics import stroke
from planner.physics.shared_geometry import tip_over_angle
from planner.physics.simulate import LeverSim, Timeout, planned_force, simulate

SOLVED = [p for p in sorted(EXAMPLES.glob("*.yaml"))
          if yaml.safe_load(p.read_text())["expect"] == "solved"
          and yaml.safe_load(p.read_text())["domain"] == "lever"]
LOW = EXAMPLES / "low_fulcrum_stroke_no_design.yaml"


@pytest.fixture(scope="module")
def plans(solved):
    return {p.stem: solved(p.stem).plan for p in SOLVED}


def test_solve_turn_finds_the_angle():
    e, v = np.array([0, 0, 1.0]), np.array([1.0, 0, 0])
    m = np.array([0.0, 1.0, 0.0])
    # m · Rot(z, φ) x = sin φ: 0.5 at 30° (and 150°; the one near 0 is asked for).
    assert stroke.solve_turn(e, v, m, 0.5, 0.0) == pytest.approx(np.pi / 6)
    assert stroke.solve_turn(e, v, m, 0.5, 2.5) == pytest.approx(5 * np.pi / 6)
    assert stroke.solve_turn(e, v, m, 1.5, 0.0) is None


def test_tip_over_angle_of_a_box():
    # Centre of mass 0.25 m in from the pivot, 0.4 m up: it passes over at atan(0.25/0.4).
    P, e = np.zeros(3), np.array([0, 1.0, 0])
    assert tip_over_angle(P, e, np.array([-0.25, 0, 0.4])) == pytest.approx(
        np.arctan2(0.25, 0.4))


@pytest.mark.parametrize("name", [p.stem for p in SOLVED])
def test_solved_examples_state_a_complete_stroke(plans, name):
    st = plans[name]["mechanics"]["stroke"]
    assert st["complete"] and st["tilt_reached_rad"] == pytest.approx(st["tilt_needed_rad"])
    assert st["initial_hand_force_N"] == pytest.approx(plans[name]["mechanics"]["hand_force_N"])
    assert 0 < st["peak_hand_force_N"] <= plans[name]["mechanics"]["max_hand_force_N"]
    assert st["peak_hand_force_N"] >= st["initial_hand_force_N"]
    assert st["stroke_m"] > 0 and len(st["samples"]) > 10
    # The push step tells the robot the stroke's peak force and length.
    push = next(s for s in plans[name]["executor"] if s["primitive"] == "push")
    assert push["force_N"] == pytest.approx(st["peak_hand_force_N"])
    assert push["stroke_m"] == pytest.approx(st["stroke_m"])


@pytest.mark.parametrize("name", [p.stem for p in SOLVED])
def test_every_solved_lever_example_tips_in_mujoco(plans, name):
    plan = plans[name]
    sim = LeverSim(plan)
    F = planned_force(plan)
    assert F == plan["mechanics"]["stroke"]["peak_hand_force_N"]
    assert sim.run(F).tipped
    assert not sim.run(0.0).tipped                 # it is the push that tips it, not settling


def test_simulate_finds_a_threshold_near_the_prediction(plans):
    rep, _ = simulate(plans["krang_lever_50kg"])
    thr = rep["simulated_threshold_N"]
    assert rep["tipped_with_planned_force"]
    # Bisection brackets it: the load does not tip just below and does just above.
    sim = LeverSim(plans["krang_lever_50kg"])
    assert sim.run(thr).tipped and not sim.run(0.9 * thr).tipped
    assert 0 < thr <= rep["planned_force_N"]


def test_simulate_command_exit_codes(plans, run, tmp_path):
    p = tmp_path / "plan.json"
    p.write_text(json.dumps(plans["pedestal_arm_lever"]))
    ok = run("simulate", p, "--no-bisect", "--frames", tmp_path / "f.png")
    assert ok.exit_code == 0, ok.stdout
    assert "tipped over" in ok.stdout
    assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    weak = copy.deepcopy(plans["pedestal_arm_lever"])
    weak["mechanics"]["stroke"]["peak_hand_force_N"] *= 0.3         # promise too little
    q = tmp_path / "weak.json"
    q.write_text(json.dumps(weak))
    res = run("simulate", q, "--no-bisect")
    assert res.exit_code == 1 and "did NOT tip" in res.stdout
    bad = tmp_path / "inf.json"
    bad.write_text(json.dumps({**plans["pedestal_arm_lever"], "status": "infeasible"}))
    assert run("simulate", bad).exit_code == 31


def test_simulate_keeps_its_timeout(plans, run, tmp_path):
    """`--timeout` bounds the MuJoCo runs too: a budget gone before the first run's first
    look at the clock ends the command with exit 23 and no report (no timing asserted)."""
    p = tmp_path / "plan.json"
    p.write_text(json.dumps(plans["pedestal_arm_lever"]))
    res = run("simulate", p, "--timeout", "1e-9", "-o", tmp_path / "rep.json")
    assert res.exit_code == 23
    assert "ran out before the simulation ended" in res.stderr
    assert not (tmp_path / "rep.json").exists()
    with pytest.raises(Timeout):
        simulate(plans["pedestal_arm_lever"], deadline=0.0)


def _without_stroke_domain(tmp_path):
    """The lever domain with its stroke constraints cut out: the seed's initial-moment
    planner."""
    from planner.core.resources import domains_dir
    text = (domains_dir() / "lever.yaml").read_text()
    start = text.index("      # The lever can finish the stroke")
    end = text.index("  - name: push")
    text = text[:start] + "\n" + text[end:]
    start = text.index("      # The same through the stroke")
    end = text.index("      - reachable: {lever: $l}")
    text = text[:start] + text[end:]
    start = text.index("      # Where the robot's part of the stroke ends")
    text = text[:start]
    out = tmp_path / "lever_initial_moment.yaml"
    out.write_text(text)
    return out


def test_the_stroke_rejects_what_the_initial_moment_accepts(tmp_path, solved):
    data = yaml.safe_load(LOW.read_text())
    data["domain"] = str(_without_stroke_domain(tmp_path))
    seed_planner = load(LOW, data=data)
    from planner.output.plan import partial_plan
    from planner.search.algorithm import plan_search
    found = plan_search(seed_planner)             # no re-check: the seed's planner
    assert found.status.value == "solved"
    plan = partial_plan(seed_planner, found.model, found.x, found.path)
    checks = {c["name"]: c for c in verify_plan(plan)["checks"]}
    initial = [c for n, c in checks.items() if "lever_moment" in n and "stroke" not in n]
    assert initial and all(c["ok"] for c in initial)       # the initial moment is fine ...
    tilt = next(c for n, c in checks.items() if "stroke: tilt reached" in n)
    assert not tilt["ok"] and "reaches the ground" in tilt["name"]   # ... the stroke is not
    # With the stroke in the design the problem has no design, and the explanation says why.
    out = solved(LOW.stem)
    assert out.exit_code == 10              # proven: every node refused by a certificate
    ex = out.plan["explanation"]
    assert all(a["proof"]["certificate"] for a in ex["attempts"])
    assert ex["binding_constraints"].get("lever_stroke: bound", 0) >= 4
