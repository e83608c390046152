"""Certificates of infeasibility: exit 10 only with a proof for every refused node; the
planar lever bound computes the model's own numbers and never refutes a node that has a
design."""
import dataclasses

import casadi as ca
import numpy as np
import pytest

from conftest import EXAMPLES, shared
from planner.api import load
from planner.core.interval import Interval, atan2
from planner.model import lever_bound
from planner.model.constraints import TEMPLATES
from planner.model.continuous import Model
from planner.output.plan_file import dumps
from planner.search.algorithm import Attempt, SearchStats, _certify_late, _Failure, extend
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
    compared = cops = 0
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
        if ground <= 0:
            # The centre of pressure (the fulcrum pressed down enough not to slide: the cut
            # of its load leaves it as it is) is the model's distance inside the base's two
            # edges across the plane.
            edges = [v for k, v in got.items() if k[0].startswith("fulcrum centre of pressure")]
            for side in ("near", "far"):
                d = -float(mine[f"fulcrum centre of pressure inside its base ({side})"][0].lo)
                assert min(abs(d - e) for e in edges) <= 1e-9
            cops += 1
    assert compared >= 5 and cops >= 3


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
        assert TEMPLATES["lever_moment"].certify(model, _use(model, "lever_moment")["args"]) is None
        assert TEMPLATES["lever_stroke"].certify(model, _use(model, "lever_stroke")["args"]) is None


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
        if TEMPLATES["lever_moment"].certify(push, use["args"]):
            assert TEMPLATES["lever_moment"].certify(push, use["args"], deadline=0.0) is None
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


def test_stroke_end_without_angles_is_the_turn():
    """``lever_bound._end`` places the turned lever by algebra (where the circle through the
    tip corner about the edge meets the ceiling, the lever's frame turned with it); here by
    the turn's angle, as ``stroke.solve_turn`` does: the root nearest 0 of the tip corner's
    turn onto the ceiling (where the circle misses it, the turn towards it), then every
    corner and the top normal turned by it. At random placements of the 500 kg example's
    stroke nodes, reachable or not."""
    rng = np.random.default_rng(3)
    compared = 0
    for _, push, _ in list(_nodes("krang_lever_500kg_no_design.yaml"))[:6]:
        got = lever_bound.section(push, _use(push, "lever_stroke")["args"])
        if got is None:
            continue
        s = dataclasses.replace(got[0], clearance=0.0)
        lo, hi = (np.array([r[e] for r in s.ranges[:2]]) for e in (0, 1))
        P = lo + rng.random((500, 2)) * (hi - lo)
        x_c, b = Interval(P[:, 0]), Interval(P[:, 1])
        m_h, m_z, C, corners = lever_bound._lever_in_plane(s, x_c, b)
        g, (mt_h, mt_z) = lever_bound._end(s, C, corners[0],
                                           *lever_bound._tip_from_edge(s, x_c, b))
        pt = lambda q: np.array([np.broadcast_to(getattr(q[0], "lo", q[0]), (500,)),  # noqa
                                 np.broadcast_to(getattr(q[1], "lo", q[1]), (500,))])
        Cp, Z = pt(C), [pt(z) for z in corners]
        c, sn = np.cos(s.theta), np.sin(s.theta)
        Pv = np.array(s.P)[:, None]
        A1 = Pv + np.array([[c, -sn], [sn, c]]) @ (np.array([[0.0], [s.z_A]]) - Pv)
        face1 = Pv + np.array([[c, -sn], [sn, c]]) @ (np.array([[s.face_h], [0.0]]) - Pv)
        up, h1 = np.array([[-sn], [c]]), np.array([[c], [sn]])
        v = Z[0] - Cp
        a, bb = (up * v).sum(0), up[1] * v[0] - up[0] * v[1]
        target = (up * (A1 - Cp)).sum(0)
        r = np.sqrt(a ** 2 + bb ** 2 + 1e-18)
        base, half = np.arctan2(bb, a), np.arccos(np.clip(target / r, -1, 1))
        wrap = lambda t: (t + np.pi) % (2 * np.pi) - np.pi                      # noqa: E731
        r1, r2 = wrap(base + half), wrap(base - half)
        clear = np.abs(np.abs(r1) - np.abs(r2)) > 1e-6
        phi = np.where(np.abs(r1) < np.abs(r2), r1, r2)
        R = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
        turned = [Cp + np.einsum("ijk,jk->ik", R, z - Cp) for z in Z]
        m = np.array([np.broadcast_to(m_h.lo, (500,)), np.broadcast_to(m_z.lo, (500,))])
        depth = -(h1 * (turned[0] - face1)).sum(0)
        want = {"lever reaches the load at tip-over": np.abs(target) - r,
                "tip corner inside the slot at tip-over": -depth,
                "tip corner within the slot's depth at tip-over": depth - s.depth,
                **{f"lever corner {i} height at tip-over": -turned[i][1] for i in range(4)}}
        for k, ref in want.items():
            assert np.allclose(g[k].lo[clear], ref[clear], atol=1e-9), k
            assert np.allclose(g[k].hi[clear], ref[clear], atol=1e-9), k
        mt = np.einsum("ijk,jk->ik", R, m)
        assert np.allclose(mt_h.lo[clear], mt[0][clear], atol=1e-9)
        assert np.allclose(mt_z.lo[clear], mt[1][clear], atol=1e-9)
        compared += int(clear.sum())
        assert (np.abs(target) > r).any() and (np.abs(target) < r).any()
    assert compared >= 1000


def test_fulcrum_corner_pivot_keeps_the_tip_in_the_levers_frame():
    """Where the turning lever comes down on a fulcrum corner W first (``_switched``), the tip
    corner relative to W in the turned lever's frame is taken as the edge's frame less
    |W - C| along (W meets the bottom face, as C is on it): the same as the dot products of
    the lever turned by the contact's angle, at random placements of both proofs' nodes."""
    rng = np.random.default_rng(5)
    points = 0
    for name in ("krang_lever_500kg_no_design.yaml", "low_fulcrum_stroke_no_design.yaml"):
        for _, push, _ in list(_nodes(name))[:6]:
            got = lever_bound.section(push, _use(push, "lever_stroke")["args"])
            if got is None:
                continue
            s = got[0]
            lo, hi = (np.array([r[e] for r in s.ranges[:2]]) for e in (0, 1))
            P = lo + rng.random((300, 2)) * (hi - lo)
            x_c, b = Interval(P[:, 0]), Interval(P[:, 1])
            along, across = lever_bound._tip_from_edge(s, x_c, b)
            for w in s.beside_f:
                m_h, m_z, C, corners = lever_bound._lever_in_plane(s, x_c, b)
                phi = atan2(-(m_h * w[0] + m_z * w[1]), m_h * w[1] - m_z * w[0]) - np.pi
                cw, sw = phi.cos().lo, phi.sin().lo
                mh, mz = m_h.lo, m_z.lo
                d_t = np.array([cw * mz + sw * mh, sw * mz - cw * mh])
                m_t = np.array([cw * mh - sw * mz, sw * mh + cw * mz])
                X = np.array([np.broadcast_to(v.lo, (300,)) for v in corners[0]])
                Cp = np.array([P[:, 0], np.full(300, s.z_A + s.dz)])
                turned = Cp + np.einsum("ijk,jk->ik", np.array([[cw, -sw], [sw, cw]]), X - Cp)
                v2 = turned - Cp - np.array(w)[:, None]
                wd = (np.array(w)[:, None] * d_t).sum(0)
                assert np.allclose(np.abs(wd), np.hypot(*w), atol=1e-9)
                assert np.allclose((v2 * d_t).sum(0), along.lo - np.sign(wd) * np.hypot(*w),
                                   atol=1e-9)
                assert np.allclose((v2 * m_t).sum(0), across.lo, atol=1e-9)
                points += 300
    assert points >= 3000


def test_a_node_whose_action_added_no_constraints_is_offered_nothing():
    """An action of a user's domain may add no constraint templates: its failed node has
    no certificate to ask, and asking none is no error."""
    failure = _Failure(frozenset(), None)
    att = Attempt(("act()",), {}, "act()")
    assert _certify_late([(failure, att, None, [])], SearchStats(), None)
    assert failure.proof is None and att.proof is None
