"""The MuJoCo perturbation trial (benchmarks/perturbation_trials.py, issue 17 item 2): a trial
runs, and MuJoCo is built from the perturbed poses with the trial's friction at each contact."""
import sys

import numpy as np
import pytest

from conftest import ROOT
from planner.checks.tolerance import Perturbation, perturbed_plan
from planner.physics import simulate

sys.path.insert(0, str(ROOT / "benchmarks"))
import perturbation_trials as pt  # noqa: E402

PERT = Perturbation(fulcrum_along_m=0.01, fulcrum_across_m=-0.01, fulcrum_yaw_rad=0.03,
                    lever_slide_m=0.01, lever_yaw_rad=-0.03)
FRICTION = (0.5, 0.55, 0.7)


@pytest.fixture(scope="module")
def plan50(solved_plan):
    return solved_plan("krang_lever_50kg")


def test_draws_are_seeded_and_within_the_box():
    box = pt.boxes(pt.BOXES)[0]
    a = [pt.draw(np.random.default_rng([17, 1]), box) for _ in range(2)]
    assert a[0] == a[1]
    pert, mu = a[0]
    j = pert.json()
    for k in ("fulcrum_along_m", "fulcrum_across_m", "lever_slide_m"):
        assert abs(j[k]) <= box["position"]
    for k in ("fulcrum_yaw_rad", "lever_yaw_rad"):
        assert abs(j[k]) <= box["yaw"]
    assert all(box["friction"][0] <= m <= box["friction"][1] for m in mu)


def test_a_trial_runs_mujoco_on_the_perturbed_poses(plan50, monkeypatch):
    """Two trials (nominal, perturbed), the planned force held, no bisection; the perturbed
    one's MuJoCo model has the fulcrum and the lever where ``perturbed_plan`` put them, the
    hand at the same place on the lever, and the trial's coefficient at each contact."""
    built = []

    class Spy(simulate.LeverSim):
        def __init__(self, plan, contact_friction=None):
            super().__init__(plan, contact_friction)
            built.append(self)
    monkeypatch.setattr(simulate, "LeverSim", Spy)
    F = simulate.planned_force(plan50)
    nominal = pt.trial(plan50, Perturbation(), None, F)
    moved = pt.trial(plan50, PERT, FRICTION, F)
    assert nominal["tipped"] is True and isinstance(moved["tipped"], bool)
    assert moved["model_peak_N"] > 0 and moved["perturbation"] == PERT.json()

    a = pt.lever_use(plan50)
    lever, fulcrum, load = a["lever_face"][0], a["edge"][0], a["load"]
    want = perturbed_plan(plan50, a, PERT)["design"]["objects"]
    sim = built[1]
    for name in (lever, fulcrum):
        np.testing.assert_allclose(sim.model.body(name).pos, want[name]["position"], atol=1e-8)
        np.testing.assert_allclose(sim.model.body(name).quat, want[name]["quaternion_wxyz"],
                                   atol=1e-8)
        assert np.linalg.norm(np.subtract(want[name]["position"], plan50["design"]["objects"][
            name]["position"])) > 5e-3
    np.testing.assert_allclose(sim.hand_L, built[0].hand_L, atol=1e-9)
    pairs = {frozenset((sim.model.geom(g1).name.split("/")[0],
                        sim.model.geom(g2).name.split("/")[0])): float(mu[0])
             for g1, g2, mu in zip(sim.model.pair_geom1, sim.model.pair_geom2,
                                   sim.model.pair_friction)}
    assert pairs == {frozenset((lever, load)): FRICTION[0],
                     frozenset((lever, fulcrum)): FRICTION[1],
                     frozenset((fulcrum, "ground")): FRICTION[2]}
    assert built[0].model.npair == 0                # the nominal trial: the plan's friction
