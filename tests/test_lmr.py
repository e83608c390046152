"""Lock-Move-Release on a simulated two-support beam (seed 000 §4.2-4.3): noise, contact
friction, loads added during the carry, and a load that cannot be equalized."""
import numpy as np
import pytest

from planner.output.lmr import (LMRParams, LockMoveRelease, State, TwoSupportBeam, com_from_loads,
                         outward_distance, run)


def test_seed_equations():
    # Equal loads put the COM midway; 3:1 loads put it a quarter of the way.
    assert com_from_loads(10, 10, 0.0, 1.0) == pytest.approx(0.5)
    assert com_from_loads(30, 10, 0.0, 1.0) == pytest.approx(0.25)
    assert outward_distance(30, 10, 0.0, 1.0) == pytest.approx(0.5)


@pytest.mark.parametrize("seed", range(5))
def test_offset_centre_of_mass_is_equalized(seed):
    beam = TwoSupportBeam(length_m=2.7, mass_kg=5.0, com_m=1.5, left_m=1.07, right_m=1.63,
                          rng=np.random.default_rng(seed))
    ctrl = LockMoveRelease()
    log = run(beam, ctrl, t_end=60.0)
    L, R = beam.true_loads(60.0)
    assert ctrl.equalized and abs(L - R) < ctrl.params.trigger
    assert ctrl.iterations <= 3
    assert [c["action"] for c in log[:3]] == ["lock", "move", "release"]


def test_load_added_during_the_carry_is_equalized_again():
    beam = TwoSupportBeam(length_m=2.7, mass_kg=5.0, com_m=1.35, left_m=1.07, right_m=1.63,
                          added=[(15.0, 0.6, 2.2), (40.0, 0.5, 0.3)],
                          rng=np.random.default_rng(1))
    ctrl = LockMoveRelease()
    log = run(beam, ctrl, t_end=80.0)
    locks = [c["t"] for c in log if c["action"] == "lock"]
    assert locks and all(t > 15.0 for t in locks)          # balanced until the first load
    assert any(t > 40.0 for t in locks)                      # and again after the second
    L, R = beam.true_loads(80.0)
    assert ctrl.equalized and abs(L - R) < 1.0


def test_unsettled_readings_never_trigger():
    beam = TwoSupportBeam(length_m=2.7, mass_kg=5.0, com_m=1.5, left_m=1.07, right_m=1.63,
                          noise_N=0.5, rng=np.random.default_rng(0))
    ctrl = LockMoveRelease()
    log = run(beam, ctrl, t_end=10.0)
    assert log == [] and ctrl.state is State.EVALUATE


def test_out_of_reach_load_stops_with_a_reason():
    beam = TwoSupportBeam(length_m=2.7, mass_kg=5.0, com_m=1.55, left_m=1.07, right_m=1.63,
                          rng=np.random.default_rng(0))
    ctrl = LockMoveRelease(LMRParams(max_outward_m=0.1))
    log = run(beam, ctrl, t_end=30.0)
    assert ctrl.state is State.STOPPED and "cannot equalize" in ctrl.reason
    assert log[-1]["action"] == "stop"


def test_centre_of_mass_outside_the_arms_stops():
    beam = TwoSupportBeam(length_m=2.7, mass_kg=5.0, com_m=2.0, left_m=1.07, right_m=1.63)
    ctrl = LockMoveRelease()
    run(beam, ctrl, t_end=10.0)
    assert ctrl.state is State.STOPPED and "outside the arms" in ctrl.reason
