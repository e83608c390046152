"""Answers that do not depend on where the scene is: the whole scene moved along the floor and
turned about z (a reach's wall plane with it: its point and its ``facing``) keeps its status,
roles and actions; and a design far from the origin is found: the search's floor box follows
the problem's anchors (fixed objects, the goal's points), and no proof uses it. Every example
moved and turned, in the `slow` sweep."""
import json
import math

import numpy as np
import pytest
import yaml

from conftest import EXAMPLES
from planner.api import load, solve_file
from planner.checks.verify import verify_plan
from planner.core.geometry import quat_to_R

SOLVABLE = ["stairs_two_step_window", "ramp_platform", "bridge_gap", "krang_lever_50kg"]


def moved(data: dict, dx: float, dy: float, yaw: float = 0.0) -> dict:
    """The problem with every pose turned by ``yaw`` about the world's z axis, then moved by
    (dx, dy); the goal's points with it."""
    d = yaml.safe_load(yaml.safe_dump(data))
    c, s = math.cos(yaw), math.sin(yaw)
    for o in d["objects"]:
        if "pose" not in o:
            continue
        x, y, z = o["pose"]["xyz"]
        o["pose"]["xyz"] = [c * x - s * y + dx, s * x + c * y + dy, z]
        if yaw:
            r, p, w = o["pose"].get("rpy", [0.0, 0.0, 0.0])
            o["pose"]["rpy"] = [r, p, w + yaw]
    reach = d["goal"].get("reach")
    if reach is not None:
        # Any point of the wall plane will do: at.y is 0 where it is not given.
        x, y = reach["at"]["x"], reach["at"].get("y", 0.0)
        reach["at"] = {"x": c * x - s * y + dx, "y": s * x + c * y + dy}
        if yaw:
            reach["facing"] = reach.get("facing", 0.0) + yaw
    return d


def _write(tmp_path, name: str, data: dict):
    """The problem written elsewhere, its files (a robot's, a mesh's) still the example's."""
    robot = data.get("robot")
    if isinstance(robot, str) and robot.endswith(".yaml"):
        data["robot"] = str(EXAMPLES / robot)
    for o in data["objects"]:
        if "file" in o:
            o["file"] = str(EXAMPLES / o["file"])
    p = tmp_path / f"{name}.yaml"
    p.write_text(yaml.safe_dump(data, sort_keys=False))
    return p


# Lever examples whose margin polish takes a node's designs to one force, within FORCE_SPREAD
# of each other. The 100 kg one reaches its design's exact optimum
# (``api._exact_design_margin``): 94.3-95.7 N at seeds 0-2, moved, turned and both (247.5 N
# with the tip's full friction, 228.0-247.5 N by seed before the exact optimum). The 50 kg
# ones stop where Krang's reach holds them (``api.largest_margin``): 84.5-84.7 N at seeds 0-2,
# moved, turned and both, yawed likewise. The pedestal's exact optimum fails (SLSQP, on the
# conditions that switch on only at some designs) and its stepped polish takes the search's
# scored starts where the run from the last design fails: 58.7-64.5 N (seeds 0-2, moved,
# turned, both; at seeds 0-3 it was 80.8, 67.0, 65.5 and 110.5 N without them).
FORCE_INVARIANT = {"krang_lever_50kg", "krang_lever_50kg_yawed", "krang_lever_100kg",
                   "pedestal_arm_lever"}
FORCE_SPREAD = 0.08


def _same_force(got, want, name: str) -> None:
    m = got.plan["mechanics"]
    assert m["stroke"]["peak_hand_force_N"] <= m["max_hand_force_N"]
    if name in FORCE_INVARIANT:
        f, f0 = (p.plan["mechanics"]["stroke"]["peak_hand_force_N"] for p in (got, want))
        assert f == pytest.approx(f0, rel=FORCE_SPREAD)


def _same_answer(got, want, name: str):
    """Same status, roles and actions, and, for a lever, forces within FORCE_SPREAD where
    the polish reaches one optimum (FORCE_INVARIANT), else within the goal's limit."""
    assert got.status.value == want.status.value
    if want.status.value != "solved":
        return
    assert got.plan["design"]["roles"] == want.plan["design"]["roles"]
    names = lambda plan: [a["name"] for a in plan["design"]["actions"]]  # noqa: E731
    assert names(got.plan) == names(want.plan)
    if got.plan.get("mechanics"):
        _same_force(got, want, name)


def test_the_100kg_design_reaches_one_optimum_at_every_seed(solved):
    """The polish takes the design to its exact optimum (``exact_margin``: the largest margin
    with every other condition met, not met within LM's tolerance), so seeds that find
    different designs end at one: before, seeds 0, 1, 2 gave 228.0, 236.4 and 247.5 N, the
    lower two missing a fulcrum-pressure condition's aim by up to 0.8 mm. Where the robot's
    poses for the optimum are found from the seed's own (seeds 1 and 2: 94.31 N), one force
    and one lever; at seed 5 they are not and the polish ends 0.35 % above it (94.64 N).
    Which seeds find them is the LM runs' luck: seeds 0-5 gave 94.31, 94.31, 94.31, 94.32,
    95.29 and 94.64 N once the tip could hold the load back where the pivot slides (94.88,
    94.31, 94.31, 94.71, 95.29 and 94.31 N before; 94.64, 94.31, 95.73, 94.44, 94.78 for
    seeds 0-4 before the polish's bisection started at the design's own margin)."""
    a, b = solved("krang_lever_100kg", seed=1), solved("krang_lever_100kg", seed=2)
    fa, fb = (o.plan["mechanics"]["stroke"]["peak_hand_force_N"] for o in (a, b))
    assert fa == pytest.approx(fb, rel=1e-6)
    la, lb = (o.plan["mechanics"]["lever"] for o in (a, b))
    for k in ("load_arm_m", "effort_arm_m", "hand_offset_m"):
        assert la[k] == pytest.approx(lb[k], abs=1e-4)
    f0 = solved("krang_lever_100kg", seed=0).plan["mechanics"]["stroke"]["peak_hand_force_N"]
    assert fa <= f0 <= fa * 1.01


def test_the_pedestal_force_does_not_depend_on_the_seed(solved):
    """The pedestal's search lands in a different design's basin at each seed; the polish
    looks past it with the search's scored starts where its run from the last design fails.
    Without them seed 3 ended at 110.5 N and seed 0 at 80.8 N; with them 60.6 and 61.5 N."""
    f0, f3 = (solved("pedestal_arm_lever", seed=s).plan["mechanics"]["stroke"]
              ["peak_hand_force_N"] for s in (0, 3))
    assert f3 == pytest.approx(f0, rel=FORCE_SPREAD)


def test_stairs_far_along_x_without_the_wall_solves(tmp_path):
    """Issue 14's false proof: the sill 3 m further along x, no wall — the crates' search box
    was 2.5 m around the origin and the LP "proved" every node infeasible within it."""
    data = yaml.safe_load((EXAMPLES / "stairs_two_step_window.yaml").read_text())
    data["objects"] = [o for o in data["objects"] if o["name"] != "wall"]
    data["goal"]["reach"]["at"]["x"] = 5.0
    out = solve_file(_write(tmp_path, "far", data), seed=0)
    assert out.status.value == "solved", out.plan["explanation"]
    box = out.plan["stats"]["search_box"]
    assert box["x_m"][0] <= 5.0 <= box["x_m"][1]
    # The top tread reaches the sill's plane.
    xs = [o["position"][0] for o in out.plan["design"]["objects"].values()]
    assert max(xs) > 4.0


def test_an_lp_proof_does_not_use_the_search_box(tmp_path, monkeypatch):
    """The floor box squeezed to 5 cm around the sill's point: no crate fits in it, yet the
    stairs' linear programs leave the box out and still find the design — a box never makes
    a node "proven infeasible"."""
    monkeypatch.setattr("planner.model.continuous.SCENE_MARGIN_M", 0.05)
    data = yaml.safe_load((EXAMPLES / "stairs_two_step_window.yaml").read_text())
    data["objects"] = [o for o in data["objects"] if o["name"] != "wall"]
    out = solve_file(_write(tmp_path, "squeezed", data), seed=0)
    assert out.plan["stats"]["search_box"]["x_m"] == [1.95, 2.05]
    assert out.status.value == "solved", out.plan["explanation"]


@pytest.mark.parametrize("name", SOLVABLE)
def test_moved_scene_gives_the_same_design(tmp_path, solved, name):
    data = yaml.safe_load((EXAMPLES / f"{name}.yaml").read_text())
    want = solved(name, seed=0)
    got = solve_file(_write(tmp_path, name, moved(data, 37.0, -23.0)), seed=0)
    _same_answer(got, want, name)


def _square_to(plan: dict, u: np.ndarray) -> float:
    """The largest misalignment (1 - |cos|) of a placed box's nearest horizontal body axis
    with the horizontal direction ``u``."""
    worst = 0.0
    for o in plan["design"]["objects"].values():
        R = quat_to_R(o["quaternion_wxyz"])       # columns: the body axes in the world
        worst = max(worst, 1 - max(abs(float(R[:, k] @ u)) for k in range(3)))
    return worst


@pytest.mark.parametrize("name", ["bridge_gap", "krang_lever_50kg", "pedestal_arm_lever",
                                  "stairs_two_step_window", "ramp_platform",
                                  "ramp_raised_window"])
def test_turned_scene_gives_the_same_design(tmp_path, solved, name):
    """Turned 0.7 rad. The bridge's level plank lies square to the turned docks: a resting
    object's quarter turns count from its support's yaw (``Model.square_yaw``), not the
    world's axes, along which it could not lie across them (the search took the sloped
    bridge). The stairs' and a raised ramp's boxes on the ground count theirs from the
    reach's facing (``ground_yaw``): they stand square to the turned climb, at the same step
    heights."""
    data = yaml.safe_load((EXAMPLES / f"{name}.yaml").read_text())
    want = solved(name, seed=0)
    got = solve_file(_write(tmp_path, name, moved(data, 0.0, 0.0, yaw=0.7)), seed=0)
    _same_answer(got, want, name)
    if "reach" in data["goal"]:
        u = np.array([math.cos(0.7), math.sin(0.7), 0.0])
        boxes = {k: v for k, v in got.plan["design"]["objects"].items()
                 if got.plan["design"]["roles"].get("ramp") != k
                 and got.plan["design"]["roles"].get("raised_ramp") != k}
        assert _square_to({"design": {"objects": boxes}}, u) < 1e-9
        def heights(plan):
            return [s["height_m"] for s in plan["structure"].get("steps", [])]
        assert heights(got.plan) == pytest.approx(heights(want.plan), abs=1e-9)


def test_a_turned_stairs_is_checked_along_its_climb(tmp_path):
    """The re-check reads the facing: the turned stairs' plan passes it, and the same numbers
    judged as a climb along +x (the facing dropped) do not — the wall plane and the treads
    are then somewhere else."""
    name = "stairs_two_step_window"
    data = yaml.safe_load((EXAMPLES / f"{name}.yaml").read_text())
    got = solve_file(_write(tmp_path, name, moved(data, 0.0, 0.0, yaw=0.7)), seed=0)
    assert got.status.value == "solved"
    assert verify_plan(got.plan)["ok"]
    for use in got.plan["design"]["constraints"]:
        if "reach" in use["args"]:
            del use["args"]["reach"]["facing"]
    failed = {c["name"].split(":")[0] for c in verify_plan(got.plan)["checks"] if not c["ok"]}
    assert any(n.startswith("stair_") for n in failed), failed


@pytest.mark.parametrize("name, yaw", [("bridge_too_wide_no_design", 0.3),
                                       ("bridge_too_wide_no_design", -1.2),
                                       ("stairs_too_high_no_design", 0.7),
                                       ("stairs_too_high_no_design", -2.5),
                                       ("low_fulcrum_stroke_no_design", 0.7)])
def test_turned_proof_stays_a_proof(tmp_path, name, yaw):
    """Turned, every node keeps its certificate. The low-fulcrum lever lost one (a fulcrum
    edge shorter than the plank is wide is a failing constant only when the placement's
    round-off terms do not hide it: ``EdgeOnFace`` states the centred crossing as a
    number)."""
    data = yaml.safe_load((EXAMPLES / f"{name}.yaml").read_text())
    got = solve_file(_write(tmp_path, name, moved(data, 4.0, -3.0, yaw=yaw)), seed=0)
    assert got.status.value == "infeasible"


def test_moved_proof_stays_a_proof(tmp_path):
    """A proof does not depend on where the scene is: the 500 kg lever 37 m out is still
    refuted by its bounds."""
    name = "krang_lever_500kg_no_design"
    data = yaml.safe_load((EXAMPLES / f"{name}.yaml").read_text())
    got = solve_file(_write(tmp_path, name, moved(data, 37.0, -23.0)), seed=0)
    assert got.status.value == "infeasible"


SHIFTS = [(50.0, 0.0, 0.0), (-12.5, 41.0, 0.0), (20.0, -30.0, 2.3)]

@pytest.mark.slow
@pytest.mark.parametrize("name, shift", [
    pytest.param(name, shift, id=f"{name}-shift{i}")
    for name in sorted(p.stem for p in EXAMPLES.glob("*.yaml"))
    for i, shift in enumerate(SHIFTS)])
def test_every_example_moved(tmp_path, solved, name, shift):
    """Moved, and once moved and turned (2.3 rad: no multiple of a quarter turn)."""
    data = yaml.safe_load((EXAMPLES / f"{name}.yaml").read_text())
    want = solved(name, seed=0)
    dx, dy, yaw = shift
    got = solve_file(_write(tmp_path, name, moved(data, dx, dy, yaw=yaw)), seed=0)
    _same_answer(got, want, name)


def _renamed(data: dict, prefix: str) -> tuple[dict, dict]:
    d = yaml.safe_load(yaml.safe_dump(data))
    names = {o["name"]: prefix + o["name"] for o in d["objects"]}
    for o in d["objects"]:
        o["name"] = names[o["name"]]
    for v in d["goal"].values():
        if isinstance(v, dict):
            for k, x in v.items():
                if isinstance(x, str) and x in names:
                    v[k] = names[x]
    d["goal"] = {k: names.get(v, v) if isinstance(v, str) else v for k, v in d["goal"].items()}
    return d, names


def _named_back(plan: dict, prefix: str) -> str:
    """The plan's design and mechanics as JSON, the prefix taken off every name."""
    return json.dumps({k: plan.get(k) for k in ("design", "mechanics", "structure")},
                      sort_keys=True).replace(prefix, "")


@pytest.mark.parametrize("name", SOLVABLE + ["krang_lever_100kg"])
def test_renamed_and_reordered_objects_give_the_same_plan(tmp_path, solved, name):
    """Names and the file's order are labels: the search meets the objects in a canonical
    order and seeds its restarts by their places in it (``Problem.tokens``), so a renamed or
    reordered problem gets the same design, number for number, its names changed with it.
    Before, names seeded the restarts: the 50 kg design's force moved by 0.3 % renamed, the
    100 kg one's from 247.5 to 228.0 N, and the short plank renamed ``zz_`` ended
    "incomplete" at seed 0."""
    data = yaml.safe_load((EXAMPLES / f"{name}.yaml").read_text())
    want = solved(name, seed=0)
    renamed, _ = _renamed(data, "zz_")
    reordered = yaml.safe_load(yaml.safe_dump(data))
    reordered["objects"] = reordered["objects"][::-1]
    for variant, prefix in ((renamed, "zz_"), (reordered, "")):
        got = solve_file(_write(tmp_path, name, variant), seed=0)
        assert got.status.value == want.status.value == "solved"
        assert _named_back(got.plan, prefix) == _named_back(want.plan, prefix)


@pytest.mark.parametrize("name", ["krang_lever_100kg", "krang_lever_50kg_yawed",
                                  "stairs_six_box", "bridge_gap"])
@pytest.mark.parametrize("shift", [(20.0, -30.0, 2.3), (0.0, 0.0, 0.7), (-12.5, 41.0, -1.9)])
def test_objects_are_met_in_one_order_however_the_scene_stands(tmp_path, name, shift):
    """Same-class objects are ordered by their poses seen from the goal's frame (the load,
    the reach, the span), so a moved or turned scene is searched in the untransformed one's
    order (before, the world's: the 100 kg example turned 2.3 rad took the other cinder
    block as its fulcrum)."""
    data = yaml.safe_load((EXAMPLES / f"{name}.yaml").read_text())
    want = [o.name for o in load(_write(tmp_path, name, data), 0).objects]
    dx, dy, yaw = shift
    got = [o.name for o in load(_write(tmp_path, name, moved(data, dx, dy, yaw=yaw)), 0).objects]
    assert got == want


@pytest.mark.parametrize("rpy, want", [
    ([0.0, 0.0, 0.0], 0.0), ([0.0, 0.0, 0.3], 0.3), ([0.0, 0.0, -0.3], math.pi / 2 - 0.3),
    ([math.pi / 2, 0.0, 0.3], 0.3), ([0.0, 0.0, math.pi / 2], 0.0)])
def test_quarter_turns_count_from_the_supports_yaw(rpy, want):
    """A fixed box lying on any face, turned by a yaw: the turns of what rests on it count
    from that yaw, modulo a quarter turn (exactly 0 when it is square to the world)."""
    from planner.api import load
    from planner.model.continuous import Model
    data = yaml.safe_load((EXAMPLES / "bridge_gap.yaml").read_text())
    data["objects"][0]["pose"]["rpy"] = rpy
    data["objects"][0]["size"] = [1.0, 1.0, 1.0]       # any face down keeps the top level
    data["objects"][0]["pose"]["xyz"][2] = 0.5
    m = Model(load(EXAMPLES / "bridge_gap.yaml", data=data))
    assert m.square_yaw("dock_a") == pytest.approx(want, abs=1e-12)
    assert m.square_yaw("ground") == 0.0


@pytest.mark.parametrize("facing, want", [(None, 0.0), (0.0, 0.0), (0.3, 0.3),
                                          (-0.3, math.pi / 2 - 0.3), (math.pi / 2, 0.0),
                                          (2.3, 2.3 - math.pi / 2)])
def test_quarter_turns_on_the_ground_count_from_the_climb(facing, want):
    """Boxes on the ground stand square to a turned reach: their quarter turns count from its
    facing, modulo a quarter turn (exactly 0 along a world axis)."""
    from planner.api import load
    from planner.model.continuous import Model
    data = yaml.safe_load((EXAMPLES / "stairs_two_step_window.yaml").read_text())
    if facing is not None:
        data["goal"]["reach"]["facing"] = facing
    m = Model(load(EXAMPLES / "stairs_two_step_window.yaml", data=data))
    assert m.square_yaw("ground") == pytest.approx(want, abs=1e-12)
