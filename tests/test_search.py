"""Algorithm 1 with pruning: determinism, class pruning, the cache, completeness."""
import copy
import json
import re

import casadi as ca
import numpy as np
import pytest

import planner.api as api
from conftest import EXAMPLES, shared
from planner.checks.scene import Scene
from planner.checks.verify_lever import lever_setup
from planner.api import load, solve, solve_file
from planner.core.errors import InputError
from planner.core.status import Status
from planner.model.continuous import Model
from planner.physics.stroke import trace
from planner.search.algorithm import extend
from planner.search.ground import applicable, apply, constants, initial_state
from planner.search.solve import compiled, few_var_runs

EX50 = EXAMPLES / "krang_lever_50kg.yaml"


def _strip_time(plan):
    plan = copy.deepcopy(plan)
    plan["stats"].pop("time_s")
    return plan


def _first_difference(a, b, path="plan"):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            d = _first_difference(a.get(k), b.get(k), f"{path}.{k}")
            if d:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            d = _first_difference(x, y, f"{path}[{i}]")
            if d:
                return d
        return None
    return None if a == b else f"{path}: {a!r} != {b!r}"


def test_same_problem_and_seed_give_the_same_json():
    a, b = solve_file(EX50, seed=3), solve_file(EX50, seed=3)
    pa, pb = _strip_time(a.plan), _strip_time(b.plan)
    assert json.dumps(pa) == json.dumps(pb), _first_difference(pa, pb)


def test_lm_answer_does_not_depend_on_the_heap_layout():
    """scipy's MINPACK returns last-bit-different answers as the heap changes (the cause of an
    intermittent determinism failure); the snapped answer must not."""
    import planner.search.solve as S
    from planner.search.algorithm import plan_search
    caught = []
    real = S._lm

    def spy(comp, x0, fd=False, deadline=None):
        caught.append((comp, x0.copy()))
        return real(comp, x0, fd, deadline)
    S._lm = spy
    try:
        plan_search(load(EX50, seed=3))
    finally:
        S._lm = real
    # The first ten LM calls of each model size (the search makes 113 at this seed: 84 of 6
    # variables, 1 of the whole goal model's 27), each 30 times under churn: every size's
    # conditioning, in a quarter of the time all of them took 60 times (16 s against 61 s).
    rng, keep, per_size = np.random.default_rng(1), [], {}
    for comp, x0 in caught:
        per_size[comp.n] = per_size.get(comp.n, 0) + 1
        if per_size[comp.n] > 10:
            continue
        answers = set()
        for _ in range(30):
            keep.append(np.empty(int(rng.integers(1, 4000)), dtype=np.uint8))   # churn
            if len(keep) > 50:
                keep.pop(int(rng.integers(0, 50)))
            x, E = real(comp, x0.copy())
            answers.add((x.tobytes(), E))
        assert len(answers) == 1


def test_lm_leaves_a_point_that_meets_its_conditions_where_it_is():
    """A run stops once its cost is below ``converged`` (the start's too): driven on to 0
    from a point that already met its conditions, it moved designs along the directions in
    which they are flat (the 50 kg polish, 6-24 cm)."""
    from planner.core.lm import levenberg_marquardt
    from planner.search.solve import CONVERGED_E

    def rj(x):             # one condition on two variables: a line of solutions
        return np.array([x[0] + 2 * x[1] - 1 + 1e-7]), np.array([[1.0, 2.0]])
    x0 = np.array([0.3, 0.35])
    assert np.array_equal(levenberg_marquardt(rj, x0, converged=CONVERGED_E), x0)
    driven = levenberg_marquardt(rj, x0)
    assert rj(driven)[0] @ rj(driven)[0] < rj(x0)[0] @ rj(x0)[0]
    far = levenberg_marquardt(rj, np.array([5.0, -3.0]), converged=CONVERGED_E)
    assert rj(far)[0] @ rj(far)[0] <= CONVERGED_E


def test_lm_on_residuals_alone_takes_the_same_steps_with_fewer_jacobians():
    """With ``residuals`` (r alone), LM evaluates a trial point without its Jacobian and asks
    for J only where it takes the step: the same run to the last bit (the Rosenbrock valley,
    where many trial steps are refused), fewer Jacobians."""
    from planner.core.lm import levenberg_marquardt
    calls = {"rj": 0, "r": 0}

    def r(x):
        calls["r"] += 1
        return np.array([10 * (x[1] - x[0] ** 2), 1 - x[0]])

    def rj(x):
        calls["rj"] += 1
        return r(x), np.array([[-20 * x[0], 10.0], [-1.0, 0.0]])
    x0 = np.array([-1.2, 1.0])
    plain = levenberg_marquardt(rj, x0)
    with_rj = calls["rj"]
    calls.update(rj=0, r=0)
    split = levenberg_marquardt(rj, x0, residuals=r)
    assert np.array_equal(plain, split)
    assert np.allclose(split, [1.0, 1.0])
    assert calls["rj"] < with_rj


def test_compiled_residuals_alone_are_those_of_the_residuals_and_jacobian(solved):
    """``_Compiled.r`` evaluates r's own Function where (r, J) was not evaluated at x: the
    same numbers to the last bit (the 50 kg goal model: the stroke, the robot's poses), so
    the LM runs and the plans do not depend on which."""
    from planner.search.solve import _Compiled
    model = solved("krang_lever_50kg").search.model
    comp = _Compiled(model)
    rng = np.random.default_rng(3)
    lo, hi = np.array([v.lo for v in model.vars]), np.array([v.hi for v in model.vars])
    for x in rng.uniform(lo, hi, (20, len(lo))):
        alone = comp.r(x)
        comp.J(x)
        assert np.array_equal(alone, comp.r(x), equal_nan=True)


def test_scored_candidates_do_not_depend_on_the_threads(solved, monkeypatch, run, tmp_path):
    """A batch of candidates split over threads scores each row to the same bits as one
    thread does, and as the row's own residuals give (the 50 kg goal model, 700 rows: mapped
    blocks and a remainder one at a time); processes solving at once share the cores out; the
    environment sets the count, and a count that is not a positive integer is bad input (exit
    31) that names it."""
    from planner.core import threads
    from planner.search.solve import _Compiled, candidates
    model = solved("krang_lever_50kg").search.model
    comp = _Compiled(model)
    X = candidates(model, 5, None, 700)
    scores = []
    for n in (1, 2, 3):             # monkeypatch puts the session's count back after
        monkeypatch.setattr(threads, "_eval_threads", n)
        scores.append(comp.batch_E(X))
    assert np.isfinite(scores[0]).sum() > 600
    assert all(np.array_equal(scores[0], e) for e in scores[1:])
    R = np.array([comp.r(x)[: comp.m] for x in X]).T           # (m, rows), as batch_E sums
    with np.errstate(over="ignore", invalid="ignore"):
        own = np.sum(R * R, axis=0)
    own[~np.isfinite(own)] = np.inf
    assert np.array_equal(scores[0], own)
    assert threads.share_of_cores(threads.cores()) == threads.share_of_cores(10 ** 6) == 1
    assert threads.share_of_cores(1) == min(threads.MAX_EVAL_THREADS, threads.cores())
    monkeypatch.setattr(threads, "_eval_threads", None)
    monkeypatch.setenv("SMPLAN_EVAL_THREADS", "3")
    assert threads.eval_threads() == 3
    monkeypatch.setenv("SMPLAN_EVAL_THREADS", "two")
    with pytest.raises(InputError, match="environment: SMPLAN_EVAL_THREADS: must be a positive"):
        threads.eval_threads()
    res = run("solve", EX50, "-o", tmp_path / "plan.json")
    assert res.exit_code == 31 and "SMPLAN_EVAL_THREADS" in res.stderr


def test_another_seed_gives_a_valid_design(solved):
    a, b = solved("krang_lever_50kg", 0), solve_file(EX50, seed=7)
    assert a.status is b.status is Status.SOLVED
    assert b.plan["verification"]["ok"]
    assert a.plan["stats"]["restart_seeds"] != b.plan["stats"]["restart_seeds"]


def test_identical_blocks_are_one_class():
    p = load(EX50)
    blocks = [o for o in p.objects if o.name.startswith("block")]
    assert blocks[0].class_id == blocks[1].class_id
    first = [str(g) for g in applicable(p, initial_state(p))]
    assert any("f=block1" in g for g in first) and not any("f=block2" in g for g in first)
    # Without pruning both blocks and all six faces of each are tried.
    assert len(list(applicable(p, initial_state(p), prune=False))) == 2 * 6
    assert len(first) == 3


@shared("krang_lever_500kg_no_design")
def test_cache_skips_supersets_of_failed_sets(solved):
    from planner.search.algorithm import plan_search
    p = load(EXAMPLES / "krang_lever_500kg_no_design.yaml")
    with_cache = solved("krang_lever_500kg_no_design").search      # the cache is the default
    assert with_cache.status is Status.INFEASIBLE
    # Every failed node was solved (no two nodes share constraints in this domain), so the
    # cache changes nothing here, but it must not change the verdict either.
    without = plan_search(p, cache=False)
    assert without.status is Status.INFEASIBLE
    assert len(without.attempts) == len(with_cache.attempts)


def test_node_budget_makes_the_answer_incomplete():
    import dataclasses
    p = load(EXAMPLES / "krang_lever_500kg_no_design.yaml")
    p = dataclasses.replace(p, solver=dataclasses.replace(p.solver, max_nodes=2))
    out = solve(p)
    assert out.status is Status.INCOMPLETE and out.exit_code == 12
    assert "node budget" in out.plan["explanation"]["summary"]


def test_timeout_is_a_status():
    out = solve_file(EX50, timeout_s=1e-4)
    assert out.status is Status.TIMEOUT and out.exit_code == 23


@shared("krang_lever_500kg_no_design")
def test_infeasible_explanation_names_what_binds(solved):
    out = solved("krang_lever_500kg_no_design")
    ex = out.plan["explanation"]
    assert out.status is Status.INFEASIBLE
    pushes = [a for a in ex["attempts"] if a["failed_action"].startswith("push")]
    assert pushes and all(a["constraint"].startswith(("lever_moment", "reachable"))
                          for a in pushes)
    assert sum(a["constraint"].startswith("lever_moment") for a in pushes) > len(pushes) / 2
    assert ex["closest"]["seed"] is not None
    # Summed per template, the lever's mechanics (at lift-off and at the stroke's end) bind.
    per = {}
    for k, n in ex["binding_constraints"].items():
        per[k.split(":")[0]] = per.get(k.split(":")[0], 0) + n
    assert max(per, key=per.get) in ("lever_moment", "lever_stroke")


def test_margin_polish_leaves_headroom_and_keeps_the_limits(solved):
    out = solved("krang_lever_100kg")
    m = out.plan["mechanics"]
    target = out.plan["stats"]["margin_target"]
    assert target is not None and m["force_margin"] >= target - 1e-3
    assert out.plan["verification"]["ok"]


def _wedge_model():
    """Two variables whose conditions meet only in a thin strip along x = y beyond x + y =
    1.2."""
    from planner.model.continuous import Model, length_residual
    m = Model(load(EX50))
    x, y = m.new_var("x", -1.0, 1.0), m.new_var("y", -1.0, 1.0)
    m.add(length_residual("strip", "sum", x + y, ">=", 1.2))
    m.add(length_residual("strip", "left", x - y, ">=", -0.005))
    m.add(length_residual("strip", "right", x - y, "<=", 0.005))
    return m


def test_phase_one_reaches_a_point_meeting_every_condition():
    from planner.search.solve import compiled, phase_one
    comp = compiled(_wedge_model())
    x0 = np.array([0.1, -0.2])
    assert np.sum(comp.r(x0) ** 2) > 1.0
    x = phase_one(comp, x0)
    assert x is not None
    s, _, _ = comp.slack(x)
    assert np.all(s <= 1e-9), s
    assert np.sum(comp.r(x) ** 2) < 1e-12


@pytest.mark.parametrize("seed", [1, 4])
def test_100kg_example_solves_on_the_seeds_that_found_no_design(seed, solved):
    """Both exited 12. Seed 4 ended every LM run of the winning node (plank_short on block1's
    +x-y edge) on the kink between the fulcrum's friction and its centre of pressure;
    ``phase_one`` follows the kink to designs. Seed 1's design was pushed 5 mm out of its
    fulcrum's base by ``push_inside``, leaving the robot's poses too little of feasible_E."""
    o = solved("krang_lever_100kg", seed)
    assert o.status is Status.SOLVED
    assert o.plan["verification"]["ok"]


def test_no_design_offered_to_the_recheck_stops_pushing_before_a_contact_switch(monkeypatch):
    """The pedestal example at seed 0 offered the re-check 8 designs in a row that met every
    design condition and were refused "push needed until the load goes on by itself": the
    hand force fell a few newtons below zero just before a contact switch (the slot's ceiling
    taking over, the lever coming down on the block's face) and jumped back after it, between
    the stroke's fixed samples. With the condition just before each switch, none is."""
    checked, refused = [], []
    analyse = api.analyse

    def recorded(plan, first_failure=False):
        a = analyse(plan, first_failure)
        checked.append(a)
        refused.extend(c["name"] for c in a.verification["checks"] if not c["ok"])
        return a
    monkeypatch.setattr(api, "analyse", recorded)
    o = solve(load(EXAMPLES / "pedestal_arm_lever.yaml", 0))
    assert o.status is Status.SOLVED
    assert checked
    assert not [n for n in refused if "push needed until the load goes on by itself" in n]


def test_no_design_offered_to_the_recheck_slides_on_its_fulcrum_where_the_tip_turns(
        monkeypatch):
    """Where the tip's slide along the load turns, its friction turns with it and the
    fulcrum's friction jumps (the short plank example at seed 0: 0.02 -> 0.61 of its normal
    force between two re-check steps, past mu = 0.6, between the stroke's fixed samples):
    every design its search offered the re-check was refused so, and it ended without one.
    With the conditions just after the turn, none is refused for it."""
    refused = []
    analyse = api.analyse

    def recorded(plan, first_failure=False):
        a = analyse(plan, first_failure)
        refused.extend(c["name"] for c in a.verification["checks"] if not c["ok"])
        return a
    monkeypatch.setattr(api, "analyse", recorded)
    o = solve(load(EXAMPLES / "krang_lever_short_plank_steep.yaml", 0))
    assert o.status is Status.SOLVED
    assert not [n for n in refused if "fulcrum friction needed" in n]


def test_the_conditions_after_the_tips_turn_are_the_rechecks(solved):
    """The design stage's fulcrum friction just after the tip's slide turns is the
    re-check's at its first step after the turn (within 3 % of the normal force: the turn's
    tilt lies between two steps, and the forces change little along one slide)."""
    out = solved("krang_lever_short_plank_steep", 0)
    v = _values(out.search.model, out.search.x)
    turned = [k for k in v if k.startswith("fulcrum friction needed") and "slide on the load" in k]
    assert turned
    plan = out.plan
    sc = Scene(plan)
    args = next(u["args"] for u in plan["design"]["constraints"]
                if u["template"] == "lever_moment")
    setup = lever_setup(sc, args)[0]
    steps = trace(setup)[0]
    slides = np.sign([float(x["st"]["slide"]) for x in steps])
    k = next(i for i in range(1, len(steps)) if slides[i] != slides[i - 1])
    st = steps[k]["st"]
    mu = setup.q.mu_fulcrum
    want = float(st["R_t"] - mu * st["R_n"])
    got = max(v[name] for name in turned)
    assert got == pytest.approx(want, abs=0.03 * float(st["R_n"]))


PUSHED_UP_TO = "push needed just before {}, where it is needed after"


def _values(model, x):
    return dict(zip((r.what for r in model.residuals),
                    np.array(compiled(model).values(np.asarray(x, float))).ravel()))


@pytest.mark.parametrize("name", ["krang_lever_50kg", "krang_lever_100kg"])
def test_the_stroke_samples_are_the_rechecks_steps(solved, name):
    """Each of the design stage's stroke samples is a step of the re-check's stroke, and the
    hand force the node's condition holds there is the re-check's at that step (the
    conditions are written once per lever, fulcrum and load and called for every node that
    shares them, ``constraints.lever._Recorded``: these are this node's)."""
    out = solved(name, 0)
    v = _values(out.search.model, out.search.x)
    steps = np.array(out.plan["mechanics"]["stroke"]["samples"])
    compared = 0
    for what, F in v.items():
        at = re.fullmatch(r"hand force at ([0-9.]+)° of tilt", what)
        if at:
            k = np.argmin(np.abs(steps[:, 0] - np.radians(float(at.group(1)))))
            assert abs(steps[k, 0] - np.radians(float(at.group(1)))) < 1e-3
            assert F == pytest.approx(steps[k, 1], rel=1e-6, abs=1e-6)
            compared += 1
    assert compared == 8


def test_a_lever_on_a_bare_face_has_no_ceilings_switch(tmp_path):
    """Without a slot under the lift point the stroke has no ceiling to switch to: the push
    node builds, with the hand's points where the lever comes down on the fulcrum's face and
    where the push ends, and none for a ceiling's switch."""
    text = EX50.read_text()
    assert "lift_depth: 0.15" in text
    (tmp_path / "bare.yaml").write_text(text.replace("lift_depth: 0.15", "lift_depth: 0"))
    prob = load(tmp_path / "bare.yaml", 0)
    consts = constants(prob)
    m, s = Model(prob), initial_state(prob)
    for k in range(3):
        g = next(iter(applicable(prob, s)))    # a fulcrum placed, a lever on it, the push
        m, s = extend(prob, m, g, defer_robot=k == 2), apply(s, g, consts)
    lever = next(n for (what, n) in m.points if what == "hand_end")
    assert ("hand_pivot", lever) in m.points and ("hand_force_end", lever) in m.quantities
    assert ("hand_switch", lever) not in m.points and "stroke_switch" not in m.reports
    assert any("comes down on the fulcrum's face" in r.what for r in m.residuals)


def test_the_push_just_before_the_ceiling_takes_over_is_the_rechecks(solved):
    """The condition's force before the jump is the stroke's own there: the re-check's last
    two steps on the front edge, carried on to the switch's tilt, give it within 2 %."""
    out = solved("krang_lever_100kg", 0)
    m, x = out.search.model, out.search.x
    pre = _values(m, x)[PUSHED_UP_TO.format("the slot's ceiling takes over")]
    tilt = float(ca.Function("t", [m.x], [m.reports["stroke_switch"]["tilt_rad"]])(x))
    st = out.plan["mechanics"]["stroke"]
    steps = np.array(st["samples"])
    (t0, F0), (t1, F1) = steps[steps[:, 0] < st["ceiling_contact_from_tilt_rad"]][-2:]
    assert t1 <= tilt <= st["ceiling_contact_from_tilt_rad"]
    assert pre == pytest.approx(F1 + (F1 - F0) * (tilt - t1) / (t1 - t0), rel=0.02)


def test_a_lever_losing_the_load_at_the_tip_over_is_no_switch_onto_the_fulcrum():
    """Near the 100 kg example's design are designs whose lever has no contact about the
    block's edge at the tip-over: they read as coming down on its face between the last two
    samples, at an interpolated tilt that is no switch's (there the push about the edge is a
    few newtons below zero and on the face ~250 N). The condition before the switch holds
    only where its tilt is located (it cost 3 seeds of 18 there)."""
    prob = load(EXAMPLES / "krang_lever_100kg.yaml", 0)
    consts = constants(prob)
    m, s = Model(prob), initial_state(prob)
    labels = ["place_fulcrum(f=block1, base=+y)",
              "place_lever(l=plank_short, f=block1, base=+y, edge=+x-y, tip=+x, bottom=+z)",
              "push(l=plank_short, bottom=+z, tip=+x, f=block1, edge=+x-y)"]
    for k, label in enumerate(labels):
        g = next(g for g in applicable(prob, s) if str(g) == label)
        m, s = extend(prob, m, g, defer_robot=k == 2), apply(s, g, consts)
    assert [v.name for v in m.vars] == [
        "plank_short.contact", "plank_short.bite", "plank_short.hand_offset"]
    v = _values(m, [0.3464, 0.0561, 0.539])
    face = "the lever comes down on the fulcrum's face"
    assert v[f"hand force where {face}"] > 200            # read as on the face
    assert v[PUSHED_UP_TO.format(face)] == 300.0           # the force limit: no condition
    assert v[PUSHED_UP_TO.format("the slot's ceiling takes over")] < 300.0


def test_short_plank_example_solves_where_no_staged_design_was_reachable():
    """Seed 1 exited 12: the design stage's designs put the hand ~0.33 m up, where Krang
    cannot push, and the joint solve of design and poses, started from random poses, found
    none in its runs; started from the poses the robot's parts reached for the design
    (``by_parts``), it finds the steeper design seed 0 finds."""
    o = solve_file(EXAMPLES / "krang_lever_short_plank_steep.yaml", seed=1)
    assert o.status is Status.SOLVED
    assert o.plan["verification"]["ok"]


def test_phase_one_keeps_the_equalities_while_it_raises_the_least_slack():
    """With an equality among the conditions, from a point on it: the least slack rises and
    the equality stays met (SLSQP holds it; a round that left it further off would not
    count)."""

    from planner.search.solve import compiled, phase_one
    m = _wedge_model()
    x, y = m.syms
    z = m.new_var("z", -1.0, 1.0)
    from planner.model.continuous import length_residual
    m.add(length_residual("sphere", "sphere", x * x + y * y + z, "==", 1.2))
    comp = compiled(m)
    x0 = np.array([0.1, -0.2, 1.15])            # on the sphere
    s0, _, eq = comp.slack(x0)
    assert np.max(np.abs(s0[eq])) < 1e-9
    x1 = phase_one(comp, x0)
    assert x1 is not None
    s1, _, _ = comp.slack(x1)
    assert np.min(-s1[~eq]) > np.min(-s0[~eq])
    assert np.max(np.abs(s1[eq])) <= max(np.max(np.abs(s0[eq])), 1e-3)
    assert np.sum(comp.r(x1) ** 2) < np.sum(comp.r(x0) ** 2)


def test_more_restarts_mean_more_runs_on_small_nodes():
    """A node of few variables gets 2 + 2n LM runs up to the default 12 restarts and more in
    proportion past them: a problem's ``solver: {restarts: 96}`` once left every lever
    design stage (n = 3) at the default's 8 runs."""
    assert few_var_runs(3, 12) == 8
    assert few_var_runs(3, 2) == 8          # solve_node caps it at 1 + restarts as well
    assert few_var_runs(3, 96) == 64
    assert few_var_runs(27, 24) == 112
