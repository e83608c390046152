"""Lever statics against hand calculations."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from planner.physics.mechanics import LeverInput, lever_statics


def _horizontal(m_M=50.0, a=0.5, lift_x=-0.25, fulcrum_x=-0.6, hand_x=-2.0, m_L=0.0, mu=0.0):
    """A horizontal lever along x under a box of depth a centred at x = 0, pivoting at x=+a/2."""
    return LeverInput(A=np.array([lift_x, 0, 0.05]), n=np.array([0, 0, 1.0]),
                      P=np.array([a / 2, 0, 0]), e_P=np.array([0, 1.0, 0]),
                      c_M=np.array([0, 0, 0.4]), m_M=m_M, C=np.array([fulcrum_x, 0, 0.05]),
                      e_C=np.array([0, 1.0, 0]), G_L=np.array([(hand_x + lift_x) / 2, 0, 0.05]),
                      m_L=m_L, H=np.array([hand_x, 0, 0.05]), u=np.array([0, 0, -1.0]),
                      mu_tip=mu, mu_fulcrum=mu, g=9.81, eps=1e-12)


def test_frictionless_weightless_lever_law():
    s = lever_statics(_horizontal())
    tip = 50 * 9.81 * 0.25 / 0.5               # load moment about the pivot / arm of the tip
    assert s["N_tip"] == pytest.approx(tip)
    assert s["hand_force"] == pytest.approx(tip * 0.35 / 1.4)
    assert s["R_n"] == pytest.approx(tip + s["hand_force"])


def test_lever_weight_on_the_effort_side_helps():
    light = lever_statics(_horizontal())["hand_force"]
    heavy = lever_statics(_horizontal(m_L=10.0))
    # The lever's centre of mass lies beyond the fulcrum on the effort side.
    gx = (-2.0 - 0.25) / 2
    assert heavy["hand_force"] == pytest.approx(light - 10 * 9.81 * (-0.6 - gx) / 1.4)


@settings(max_examples=30, deadline=None)
@given(mu=st.floats(0.05, 0.9), lift_x=st.floats(-0.25, -0.1))
def test_friction_never_lowers_the_needed_force(mu, lift_x):
    base = lever_statics(_horizontal(lift_x=lift_x))["hand_force"]
    with_f = lever_statics(_horizontal(lift_x=lift_x, mu=mu))["hand_force"]
    assert with_f >= base - 1e-9
