"""Lever statics against hand calculations."""
import dataclasses

import casadi as ca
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


def _pivot_limited(mu_pivot, mu=0.6):
    return dataclasses.replace(_horizontal(mu=mu), mu_pivot=mu_pivot)


def test_the_tip_keeps_its_full_friction_where_the_ground_holds_the_pivot():
    full = lever_statics(_horizontal(mu=0.6))
    held = lever_statics(_pivot_limited(mu_pivot=5.0))
    assert held["tip_friction"] == 0.6
    assert held["hand_force"] == pytest.approx(full["hand_force"], rel=1e-12)


@pytest.mark.parametrize("mu_pivot", [0.05, 0.1, 0.2])
def test_past_what_the_ground_holds_the_pivot_slides_at_its_limit(mu_pivot):
    """The full friction's drag on the load (0.6 of the tip's normal force, along the lever)
    is more than the ground at the pivot can hold: the tip's friction is then the one that
    puts the pivot exactly at its limit, less than the full, and the force needed less."""
    s = lever_statics(_pivot_limited(mu_pivot))
    full = lever_statics(_horizontal(mu=0.6))
    F = np.asarray(s["F_A"], float)
    ground_normal = 50 * 9.81 - F[2]
    assert 0 < s["tip_friction"] < 0.6
    assert abs(F[0]) == pytest.approx(mu_pivot * ground_normal, rel=1e-9)
    assert s["hand_force"] < full["hand_force"]
    # More friction under the load lets the tip keep more of its own.
    more = lever_statics(_pivot_limited(mu_pivot * 1.5))
    assert more["tip_friction"] > s["tip_friction"]


@pytest.mark.parametrize("mu_pivot", [0.1, 0.2, 0.3])
def test_where_even_a_frictionless_tip_slides_the_pivot_the_tip_holds_the_load_back(mu_pivot):
    """The lever's face at the tip turned 0.6 rad, so that its push alone drives the load
    along the ground harder than the ground under the pivot holds: the tip's friction turns
    against the slide (the tip holds the load back), just enough to put the pivot at its
    limit, and the push needed is less than with a frictionless tip (measured in MuJoCo,
    docs/physics.md)."""
    n = np.array([-np.sin(0.6), 0.0, np.cos(0.6)])
    q = dataclasses.replace(_pivot_limited(mu_pivot), n=n)
    s = lever_statics(q)
    free = lever_statics(dataclasses.replace(q, mu_tip=0.0, mu_pivot=None))
    F_free = np.asarray(free["F_A"], float)
    assert abs(F_free[0]) > mu_pivot * (50 * 9.81 - F_free[2])     # the pivot would slide
    F = np.asarray(s["F_A"], float)
    assert -0.6 < s["tip_friction"] < 0
    assert abs(F[0]) == pytest.approx(mu_pivot * (50 * 9.81 - F[2]), rel=1e-9)
    assert s["hand_force"] < free["hand_force"]
    # Where even the full friction held back leaves it sliding, the tip holds all it can.
    assert lever_statics(dataclasses.replace(q, mu_tip=0.05))["tip_friction"] == -0.05


@settings(max_examples=40, deadline=None)
@given(mu_pivot=st.floats(0.02, 1.0), lift_x=st.floats(-0.25, -0.1), lift_z=st.floats(0.0, 0.3),
       tilt=st.floats(-0.3, 0.3))
def test_the_symbolic_statics_are_the_numeric_ones(mu_pivot, lift_x, lift_z, tilt):
    """The design stage's CasADi expressions and the re-check's numpy ones are one code path
    (``geometry`` dispatches on type): the same tip friction and hand force, either branch."""
    n = np.array([np.sin(tilt), 0.0, np.cos(tilt)])
    q = dataclasses.replace(_pivot_limited(mu_pivot), A=np.array([lift_x, 0, lift_z]), n=n)
    num = lever_statics(q)
    x = ca.SX.sym("x", 3)
    sym = lever_statics(dataclasses.replace(q, A=x))
    f = ca.Function("f", [x], [sym["tip_friction"], sym["hand_force"]])
    beta, F = (float(v) for v in f(q.A))
    assert beta == pytest.approx(float(num["tip_friction"]), rel=1e-9, abs=1e-12)
    assert F == pytest.approx(float(num["hand_force"]), rel=1e-9)
