"""The whole stroke and the MuJoCo physics check (issue: stroke + simulate)."""
import copy
import math
import json

import numpy as np
import pytest
import yaml

from conftest import EXAMPLES
from planner.api import load
from planner.checks.verify import verify_plan
from planner.physics import stroke
from planner.physics.shared_geometry import tip_over_angle
from planner.physics.simulate import (PUSH_SPEED, SERVO_KD, SERVO_KP, SERVO_LEAD, TIMESTEP,
                                     LeverSim, Servo, Timeout, planned_force, simulate,
                                     simulate_structure)

SOLVED = [p for p in sorted(EXAMPLES.glob("*.yaml"))
          if yaml.safe_load(p.read_text())["expect"] == "solved"
          and yaml.safe_load(p.read_text())["domain"] == "lever"]
LOW = EXAMPLES / "low_fulcrum_stroke_no_design.yaml"


@pytest.fixture(scope="module")
def plans(solved_plan):
    return {p.stem: solved_plan(p.stem) for p in SOLVED}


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
    # And a tenth less does not: the peak is the force the push needs (before the noslip
    # pass the pedestal's push, capped at 85 % of it, got through on MuJoCo's chatter).
    assert not sim.run(0.9 * F).tipped
    zero = sim.run(0.0)
    assert not zero.tipped                         # it is the push that tips it, not settling
    assert not zero.stalled                        # and no push is none to stall


def test_a_stalled_push_presses_with_its_cap_and_does_not_surge_after():
    cap = 40.0
    servo = Servo(cap, push_s=10.0, speed=PUSH_SPEED)
    assert servo.force(0.0, 0.0) < cap                      # it starts from rest
    stalled = [servo.force(0.0, 0.0) for _ in range(int(5.0 / TIMESTEP))]   # 5 s held
    assert stalled[-1] == cap
    # Moving at its speed, it can still press with the whole cap.
    assert servo.force(0.0, PUSH_SPEED) == cap
    # Freed, the hand catches up a target that stayed within a few mm of it: its spring
    # (less the damper at its speed) is at most SERVO_LEAD times the cap, not the 5 s of
    # travel (0.25 m, 5 kN) a target running on the clock would have gathered.
    assert servo.target <= (SERVO_LEAD * cap + SERVO_KD * PUSH_SPEED) / SERVO_KP + 1e-12
    s, forces = 0.0, []
    for _ in range(200):
        forces.append(servo.force(s, PUSH_SPEED))
        s += PUSH_SPEED * TIMESTEP
    assert max(forces) <= cap and servo.target - s <= servo.lead
    # A hand that keeps up gets the target a clock would give, step for step.
    servo = Servo(cap, push_s=0.2, speed=PUSH_SPEED)
    for k in range(400):
        servo.force(k * TIMESTEP * PUSH_SPEED - 1e-4, PUSH_SPEED)
        assert servo.target == min(k * TIMESTEP, 0.2) * PUSH_SPEED
    # It ends at its end, the time it stood given back.
    servo = Servo(cap, push_s=1.0, speed=PUSH_SPEED)
    for _ in range(int(0.5 / TIMESTEP)):
        servo.force(0.0, 0.0)                               # half of it stalled
    for _ in range(int(1.5 / TIMESTEP)):
        servo.force(servo.target, 0.0)
    assert servo.target == 1.0 * PUSH_SPEED and servo.force(servo.target, 0.0) == 0.0


def test_a_push_capped_below_the_step_stalls_and_does_not_creep_through(plans):
    # The 50 kg design needs its planned force where the slot's ceiling takes over; capped at
    # half of it, MuJoCo's soft contacts would let the push creep on; the run calls it
    # stalled, pressing with its cap and standing, and does not tip it.
    plan = plans["krang_lever_50kg"]
    run = LeverSim(plan).run(0.5 * planned_force(plan))
    assert run.stalled and not run.tipped


def test_simulate_finds_a_threshold_near_the_prediction(plans):
    told = []
    rep, _ = simulate(plans["krang_lever_50kg"], progress=told.append)
    thr = rep["simulated_threshold_N"]
    assert rep["tipped_with_planned_force"]
    # The progress line hears of every push before it runs, the planned force's first and
    # the threshold's among them: 10 pushes, 2 before the bisection and 8 in it.
    F = rep["planned_force_N"]
    assert len(told) == 10 and told[0] == f"MuJoCo push 1, capped at {F:.4g} N"
    assert any(t.endswith(f"capped at {thr:.4g} N") for t in told)
    # Bisection brackets it: the load does not tip just below and does just above.
    sim = LeverSim(plans["krang_lever_50kg"])
    assert sim.run(thr).tipped and not sim.run(0.9 * thr).tipped
    assert 0 < thr <= rep["planned_force_N"]
    # The model is sharp here: MuJoCo needs all but a few percent of the prediction (80.2 of
    # 84.5 N before the noslip pass, 83.8 with it).
    assert thr >= 0.97 * rep["planned_force_N"]


class _Step(LeverSim):
    """The bisection alone: a load that tips at ``at`` newtons or more, but for the forces in
    [stall[0], stall[1]) (where it stalls), each run counted."""

    def __init__(self, at, stall=(0.0, 0.0)):      # no MuJoCo model: ``run`` is all it asks
        self.at, self.stall, self.forces = at, stall, []

    def run(self, force_N, **_):
        self.forces.append(force_N)
        tipped = force_N >= self.at and not self.stall[0] <= force_N < self.stall[1]
        return type("Run", (), {"tipped": tipped})()


@pytest.mark.parametrize("at", [0.0, 10.0, 84.0, 84.9, 99.0, 130.0, 260.0, 300.0, 400.0])
def test_threshold_bisection_starts_from_the_runs_it_is_given(at):
    """``LeverSim.threshold`` brackets the threshold between the forces it knows (the plan's
    and 85 % of it, as ``simulate`` gives them) and never runs those again: the threshold
    to 1/1024 of the planned force, or None past 3x."""
    F = 100.0
    sim = _Step(at)
    known = {F: F >= at, 0.85 * F: 0.85 * F >= at}
    thr = sim.threshold(F, known)
    runs = len(sim.forces)
    assert not set(sim.forces) & set(known)
    if at > 3 * F:
        assert thr is None
        return
    assert at <= thr <= at + F / 1024 and sim.run(thr).tipped
    if 0.85 * F < at <= F:
        assert runs == 8      # 15 % of F halved to under 1/1024 of it


def test_threshold_bisection_keeps_above_a_force_that_did_not_tip():
    """Tipping need not be monotonic in the force (sweep seed 13's design tips at 45.3 N,
    stalls at 45.6 N and tips at 45.9 N): where 85 % of the planned force tips and the
    planned force does not, the threshold is the crossing above the planned force, not one
    below a force that failed."""
    F = 100.0
    sim = _Step(80.0, stall=(95.0, 140.0))
    thr = sim.threshold(F, {F: False, 0.85 * F: True})
    assert 140.0 <= thr <= 140.0 + F / 1024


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
    assert "the push stalled there" in res.stdout and "the push stalled" not in ok.stdout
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


def test_the_stroke_rejects_what_the_initial_moment_accepts(tmp_path, solved_plan):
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
    plan = solved_plan(LOW.stem)
    assert plan["status"] == "infeasible"   # proven: every node refused by a certificate
    ex = plan["explanation"]
    assert all(a["proof"]["certificate"] for a in ex["attempts"])
    assert ex["binding_constraints"].get("lever_stroke: bound", 0) >= 4


# --- structures: the test vehicle where the design condition covers it --------------------

def _climb(plan):
    from planner.core.geometry import climb_frame
    reach = next(u["args"]["reach"] for u in plan["design"]["constraints"]
                 if u["template"] == "stair_step")
    return climb_frame(reach)


def _bottom_corners_W(v) -> np.ndarray:
    """(4, 3) the corners of a vehicle box's underside, world frame."""
    from planner.core.geometry import quat_to_R
    sx, sy, sz = v["size"]
    local = np.array([[a * sx / 2, b * sy / 2, -sz / 2] for a in (-1, 1) for b in (-1, 1)])
    return local @ quat_to_R(v["quaternion_wxyz"]).T + np.asarray(v["position"])


def _tread_regions(plan):
    """Each tread's (along, across) rectangle the stairs' vehicle condition covers, recomputed
    from the design's numbers: along the climb from the top box's front edge to its back edge
    or the riser above (``tread_m`` from the front), whichever is nearer; across, the lane."""
    from planner.core.geometry import quat_to_R
    n, w, _ = _climb(plan)
    st = plan["structure"]
    out = []
    for s in st["steps"]:
        o = plan["design"]["objects"][s["top"]]
        size = np.asarray(plan["scene"]["objects"][s["top"]]["size"], float)
        V = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]) * size / 2
        V = V @ quat_to_R(o["quaternion_wxyz"]).T + np.asarray(o["position"])
        top = V[V[:, 2] > V[:, 2].max() - 1e-9]
        front = float((top @ n).min())
        back = min(float((top @ n).max()), front + s["tread_m"])
        out.append(((front, back), tuple(st["lane_m"])))
    return out


def _check_corners(plan):
    from planner.physics.placements import placements
    n, w, _ = _climb(plan)
    regions = _tread_regions(plan)
    runs = placements(plan)
    corners = [r for r in runs if r.spot is not None]
    assert runs[0].label == "centre" and len(runs[0].vehicles) == len(regions)
    assert sorted((r.spot, r.label) for r in corners) == sorted(
        (k, c) for k in range(len(regions))
        for c in ("front-left", "front-right", "back-left", "back-right"))
    for r in corners:
        (front, back), (right, left) = regions[r.spot]
        assert left - right >= 0.4 - 1e-6                   # the goal's min_width
        (v,) = r.vehicles
        B = _bottom_corners_W(v)
        a, c = B @ n, B @ w
        # The footprint inside the region ...
        assert a.min() >= front - 1e-9 and a.max() <= back + 1e-9
        assert c.min() >= right - 1e-9 and c.max() <= left + 1e-9
        # ... with its corner on the region's named corner.
        assert (a.min() == pytest.approx(front, abs=1e-9) if r.label.startswith("front")
                else a.max() == pytest.approx(back, abs=1e-9))
        assert (c.max() == pytest.approx(left, abs=1e-9) if r.label.endswith("left")
                else c.min() == pytest.approx(right, abs=1e-9))
        # On the tread, not in it: the underside a hair above the tread's top.
        top = plan["structure"]["steps"][r.spot]["height_m"]
        assert B[:, 2] == pytest.approx(top, abs=1e-3) and (B[:, 2] > top).all()


@pytest.fixture(scope="module")
def stairs(solved_plan, tmp_path_factory):
    """The stairs examples' plans, and the two-step stairs turned 0.7 rad (its climb along
    (cos 0.7, sin 0.7): spots with ``axes``)."""
    from planner.api import solve_file
    out = {n: solved_plan(n) for n in ("stairs_two_step_window", "stairs_six_box")}
    data = yaml.safe_load((EXAMPLES / "stairs_two_step_window.yaml").read_text())
    for o in data["objects"]:
        o["pose"]["rpy"] = [0.0, 0.0, 0.7]
        x, y, z = o["pose"]["xyz"]
        c, s = math.cos(0.7), math.sin(0.7)
        o["pose"]["xyz"] = [c * x - s * y, s * x + c * y, z]
    at = data["goal"]["reach"]["at"]
    data["goal"]["reach"]["at"] = {"x": math.cos(0.7) * at["x"], "y": math.sin(0.7) * at["x"]}
    data["goal"]["reach"]["facing"] = 0.7
    p = tmp_path_factory.mktemp("turned") / "turned.yaml"
    p.write_text(yaml.safe_dump(data))
    got = solve_file(p, seed=0)
    assert got.status.value == "solved"
    out["turned"] = got.plan
    return out


@pytest.mark.parametrize("name", ["stairs_two_step_window", "stairs_six_box", "turned"])
def test_tread_corners_are_where_the_vehicle_condition_covers(stairs, name):
    plan = stairs[name]
    if name == "turned":
        assert all("axes" in s for s in plan["structure"]["vehicle_spots"])
    _check_corners(plan)


def test_a_turned_spot_puts_its_corners_along_and_across_the_climb():
    """A hand-made spot turned 0.7 rad: the corners are along its axes, not the world's."""
    from planner.physics.placements import VEHICLE_SIZE, vehicle_at
    n = np.array([math.cos(0.7), math.sin(0.7), 0.0])
    w = np.array([-n[1], n[0], 0.0])
    spot = {"point": [1.0, 2.0, 0.5], "depth_m": 0.6, "width_m": 0.3,
            "axes": [n.tolist(), w.tolist(), [0.0, 0.0, 1.0]]}
    v = vehicle_at(spot, "v", 20.0, along=-1, across=1)          # front-left
    sy = 0.8 * 0.3                                              # shrunk to the narrow lane
    assert v["size"] == pytest.approx([VEHICLE_SIZE[0], sy, VEHICLE_SIZE[2]])
    B = _bottom_corners_W(v) - np.array([1.0, 2.0, 0.5])
    assert (B @ n).min() == pytest.approx(-0.3) and (B @ n).max() == pytest.approx(-0.05)
    assert (B @ w).max() == pytest.approx(0.15) and (B @ w).min() == pytest.approx(0.15 - sy)


def test_ramp_vehicles_go_from_the_foot_to_the_edge(solved):
    """A ramp: one run at the stretch's middle, one with the vehicle's lower end at the
    plank's foot, one with its upper end over the edge the plank leans on."""
    from planner.physics.placements import placements
    plan = solved("ramp_platform").plan
    st = plan["structure"]
    runs = placements(plan)
    assert [(r.label, r.spot) for r in runs] == [("centre", None), ("start", 0), ("end", 0)]
    c, s = np.cos(st["slope_rad"]), np.sin(st["slope_rad"])

    def from_foot(v):                # along the plank from its foot (on the ground, z = 0)
        p = np.asarray(v["position"])
        return (p[0] - st["foot_x_m"]) * c + p[2] * s

    (lo,), (hi,) = runs[1].vehicles, runs[2].vehicles
    half = lo["size"][0] / 2
    assert from_foot(lo) == pytest.approx(half, abs=1e-6)
    assert from_foot(hi) == pytest.approx(st["contact_from_foot_m"] - half, abs=1e-6)
    assert from_foot(runs[0].vehicles[0]) == pytest.approx(st["contact_from_foot_m"] / 2,
                                                           abs=1e-6)


def test_two_step_stairs_stand_at_every_tread_corner_in_mujoco(stairs):
    rep, _ = simulate_structure(stairs["stairs_two_step_window"])
    assert len(rep["runs"]) == 1 + 4 * 2 and rep["runs_stood"] == 9 and rep["stood"]
    assert all(len(r["vehicle_boxes"]) == 1 for r in rep["runs"][1:])
    assert rep["max_displacement_m"] == max(r["max_displacement_m"] for r in rep["runs"])
    assert rep["max_displacement_m"] < 1e-3            # the vehicle settling, no more


def test_a_stairs_that_falls_only_at_a_corner_is_reported_falling(stairs, run, tmp_path):
    """The two-step stairs' top crate moved 0.24 m towards the front, off the centre of the
    crate under it, and the lower step's crate moved 1 m away (it would catch the overhang).
    Alone, or with the 20 kg vehicle at the tread's centre, the top crate's centre of mass
    stays 6 cm inside the front edge of the crate under it; with the vehicle at a front
    corner, the two together lie 5.7 cm beyond it. The re-check refuses it, and MuJoCo
    tips it, but only in the front corners' runs."""
    from planner.checks.scene import Scene
    from planner.checks.verify_structure import structure_figures
    plan = copy.deepcopy(stairs["stairs_two_step_window"])
    (top, _), (low, _) = [(s["top"], s) for s in plan["structure"]["steps"]]
    plan["design"]["objects"][top]["position"][0] -= 0.24
    plan["design"]["objects"][low]["position"][0] -= 1.0
    mass = plan["structure"]["vehicle_mass_kg"]
    plan["structure"] = {**structure_figures(Scene(plan)), "vehicle_mass_kg": mass}
    assert not verify_plan(plan)["ok"]
    told = []
    rep, _ = simulate_structure(plan, progress=told.append)
    assert not rep["stood"]
    assert rep["runs"][0]["placement"] == "centre" and rep["runs"][0]["stood"]
    n = len(rep["runs"])
    assert told == [f"MuJoCo run {i + 1} of {n}: {r['placement']}" for i, r in
                    enumerate(rep["runs"])]
    fell = {(r["spot"], r["placement"]) for r in rep["runs"] if not r["stood"]}
    assert fell == {(0, "front-left"), (0, "front-right")}
    worst = rep["runs"][rep["worst_run"]]
    assert (worst["spot"], worst["placement"]) in fell
    assert rep["max_displacement_m"] == worst["max_displacement_m"] > 0.05   # it fell
    p = tmp_path / "plan.json"
    p.write_text(json.dumps(plan))
    res = run("simulate", p)
    assert res.exit_code == 1 and "did NOT stand still" in res.stdout
    assert f"at tread 0 ({top}) front-left" in res.stdout
