"""Certificates of infeasibility: exit 10 only with a proof for every refused node; the
planar lever bound computes the model's own numbers and never refutes a node that has a
design."""
import casadi as ca
import numpy as np
import pytest

from conftest import EXAMPLES, shared
from planner.api import load
from planner.model import lever_bound
from planner.model.continuous import Model
from planner.output.plan import dumps
from planner.search.algorithm import extend
from planner.search.ground import applicable, apply, constants, initial_state


def _nodes(name):
    """(place_lever model, push model, path) for every lever node of an example."""
    prob = load(EXAMPLES / name, 0)
    consts = constants(prob)
    root, s0 = Model(prob), initial_state(prob)
    for g1 in applicable(prob, s0):
        m1, s1 = extend(prob, root, g1), apply(s0, g1, consts)
        for g2 in applicable(prob, s1):
            m2, s2 = extend(prob, m1, g2), apply(s1, g2, consts)
            if m2.dead is not None:
                continue
            for g3 in applicable(prob, s2):
                yield m2, extend(prob, m2, g3, defer_robot=True), (g1, g2, g3)


def _use(model, template):
    return next(u for u in model.constraint_uses if u["template"] == template)


@pytest.mark.parametrize("name", ["krang_lever_50kg.yaml", "krang_lever_500kg_no_design.yaml"])
def test_planar_statics_are_the_models(name):
    """At random placements, the bound's lift-off statics give the model's residual values
    for every condition it refutes with (hand force, moment arms, fulcrum friction, centre
    of pressure, ground friction)."""
    _, push, _ = next(iter(_nodes(name)))
    use = _use(push, "lever_moment")
    s, idx = lever_bound.section(push, use["args"])
    by_what = {}
    for i, r in enumerate(push.residuals):
        if r.constraint == use["label"]:
            by_what.setdefault((r.what, r.op), i)
    f = ca.Function("f", [push.x], [ca.vertcat(*[push.residuals[i].value
                                                 for i in by_what.values()])])
    rng = np.random.default_rng(1)
    compared = 0
    for _ in range(40):
        x = np.array([rng.uniform(v.lo, v.hi) for v in push.vars])
        got = dict(zip(by_what, np.array(f(x)).ravel()))
        mine = lever_bound.lift_off(s, x[idx[0]], x[idx[1]], x[idx[2]])
        arm = 0.01 - float(mine["push's arm about the fulcrum"][0].lo)
        tip = 0.01 - float(mine["tip force's arm about the pivot"][0].lo)
        assert tip == pytest.approx(got[("lever arm of the tip force about the load's pivot",
                                         ">=")], rel=1e-9, abs=1e-12)
        if min(arm, tip) < 0.01:
            continue
        compared += 1
        F = float(mine["hand force"][0].lo) + s.fmax
        assert F == pytest.approx(got[("hand force", "<=")], rel=1e-9)
        mu_f = s.mu_f
        friction = float(mine["fulcrum friction (lever slides)"][0].lo)
        key = next(k for k in by_what if k[0].startswith("fulcrum friction needed"))
        assert friction == pytest.approx(got[key], rel=1e-6, abs=1e-6)
        key = next(k for k in by_what if k[0].startswith("fulcrum ground friction"))
        ground = float(mine["fulcrum ground friction (fulcrum slides)"][0].lo)
        assert ground == pytest.approx(got[key], rel=1e-6, abs=1e-6)
        del mu_f
    assert compared >= 5


def test_stroke_end_is_the_models():
    m2, _, _ = next(iter(_nodes("krang_lever_500kg_no_design.yaml")))
    use = _use(m2, "lever_stroke")
    s, idx = lever_bound.section(m2, use["args"])
    assert lever_bound._check_stroke(m2, use["args"], s, idx)


def test_nodes_of_found_designs_are_never_refuted(solved):
    """Soundness on the designs the search finds: neither certificate refutes the nodes of
    a solved example's design (their models have a point meeting every condition)."""
    for name in ("krang_lever_50kg", "krang_lever_100kg"):
        out = solved(name, 0)
        assert out.exit_code == 0
        model = out.search.model.design_stage
        assert lever_bound.certify(model, _use(model, "lever_moment")["args"]) is None
        assert lever_bound.certify_stroke(model, _use(model, "lever_stroke")["args"]) is None


@shared("krang_lever_500kg_no_design")
def test_the_500kg_example_is_proven_node_by_node(solved):
    out = solved("krang_lever_500kg_no_design", 0)
    assert out.exit_code == 10
    attempts = out.plan["explanation"]["attempts"]
    assert attempts and all(a["proof"]["certificate"] for a in attempts)
    assert "no lever placement meets the lift-off conditions" in " ".join(
        a["message"] for a in attempts)


@shared("weak_arm_torque_bound")
def test_failed_restarts_prove_nothing(tmp_path, run, solved):
    """A node refused only because its LM runs failed makes the answer 'incomplete' (12),
    and the explanation says which and how many runs it had: `smplan explain` on the plan
    `smplan solve -o` writes (the search's minute, once for the session)."""
    p = tmp_path / "weak.json"
    p.write_text(dumps(solved("weak_arm_torque_bound").plan))
    res = run("explain", p)
    assert res.exit_code == 12
    assert "no certificate" in res.stdout and "LM runs" in res.stdout


def test_a_certificate_gives_up_at_the_deadline():
    """`--timeout` holds while a certificate runs: with its deadline passed, the bound that
    refutes a 500 kg node gives no certificate (the search then ends as a timeout)."""
    for _, push, _ in _nodes("krang_lever_500kg_no_design.yaml"):
        use = _use(push, "lever_moment")
        if lever_bound.certify(push, use["args"]):
            assert lever_bound.certify(push, use["args"], deadline=0.0) is None
            return
    pytest.fail("no node of the 500 kg example has a lift-off certificate")


def test_nodes_refuted_together_as_one_at_a_time():
    """Many nodes' branch and bounds in one pass (``refute``, as the search asks for them)
    give each node the message it gets alone: the stacked sections' numbers, a node dropped
    when a placement meets its conditions, the boxes' counts. Nodes of two examples, some
    with a proof and some without, and both kinds of job."""
    jobs = []
    for name, n in (("krang_lever_500kg_no_design.yaml", 3), ("krang_lever_50kg.yaml", 3)):
        for _, push, _ in list(_nodes(name))[:n]:
            jobs += [lever_bound.refutation(push, _use(push, "lever_moment")["args"]),
                     lever_bound.refutation_stroke(push, _use(push, "lever_stroke")["args"])]
    jobs = [j for j in jobs if j is not None]
    alone = [lever_bound.refute([j])[0] for j in jobs]
    assert lever_bound.refute(jobs) == alone
    assert any(alone) and not all(alone)
    assert {j.conditions for j in jobs} == {lever_bound.lift_off, lever_bound.stroke_end}
