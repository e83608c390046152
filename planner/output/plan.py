"""Plan JSON ``smplan/plan@1`` built from a search result; ``plan_file`` writes, reads and
schema-checks it. Floats are rounded to 10 significant digits, and magnitudes below 1e-9
(nanometres, nanonewtons: round-off, such as the gap of a contact that holds exactly) are
written as 0, so that the same problem and seed give the same bytes (apart from
``stats.time_s``) whatever noise the last bits carry.
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

from .. import __version__
from ..checks.scene import Scene
from ..checks.verify import Analysis
from ..checks.verify_structure import structure_figures
from ..core.geometry import R_to_quat
from ..core.status import Status
from ..core.tolerances import TOL
from ..inputs.problem import Problem
from ..model.constraints import TEMPLATES, json_arg
from ..model.continuous import scene_box
from ..search.algorithm import SearchResult, roles_of
from ..search.ground import constants
from .executor import build_executor
from .plan_file import FORMAT, round_floats


def scene_block(problem: Problem) -> dict:
    objs = {}
    for o in problem.objects:
        d = {"shape": o.shape, "size": list(o.size), "mass_kg": o.mass_kg, "fixed": o.fixed,
             "com": o.body.com_O.tolist()}
        if o.file is not None:
            d["file"] = str(o.file)
        if o.friction is not None:
            d["friction"] = o.friction
        if o.lift_O is not None:
            d["lift"] = o.lift_O.tolist()
        if o.slot is not None:
            d["lift_depth"] = o.slot.depth_m
        if o.fixed:
            d["position"] = o.p_WO.tolist()
            d["quaternion_wxyz"] = R_to_quat(o.R_WO).tolist()
        elif o.p_WO is not None:
            d["initial"] = {"position": o.p_WO.tolist(),
                            "quaternion_wxyz": R_to_quat(o.R_WO).tolist()}
        objs[o.name] = d
    out = {"gravity": problem.world.gravity_mps2, "friction": problem.world.friction,
           "objects": objs}
    if problem.tolerance.active:
        out["tolerance"] = problem.tolerance.json()
    return out


def _num(model, x, expr) -> np.ndarray:
    f = ca.Function("e", [model.x], [expr if isinstance(expr, ca.SX) else ca.SX(ca.DM(expr))])
    return np.array(f(x)).ravel()


def design_block(problem: Problem, model, x, path) -> dict:
    roles = {**roles_of(path), **constants(problem)}
    role_of = {v: k for k, v in roles.items()}
    objects = {}
    for name, (R, p) in model.poses.items():
        if model.placements[name].kind == "fixed":
            continue
        Rn = _num(model, x, ca.vec(R)).reshape(3, 3, order="F")
        objects[name] = {"position": _num(model, x, p).tolist(),
                         "quaternion_wxyz": R_to_quat(Rn).tolist(),
                         "placement": model.placements[name].kind,
                         "base_face": model.placements[name].face,
                         "support": model.placements[name].support,
                         "turn": model.placements[name].turn,
                         "role": role_of.get(name)}
    contacts = [{**{k: v for k, v in c.items() if k != "point"},
                 "point": _num(model, x, c["point"]).tolist()} for c in model.contacts]
    constraints = [{"template": u["template"], "label": u["label"],
                    "args": {k: json_arg(v) for k, v in u["args"].items()}}
                   for u in model.constraint_uses if not (TEMPLATES[u["template"]].PRUNE
                                                          or TEMPLATES[u["template"]].SEARCH_ONLY)]
    return {"roles": roles,
            "actions": [{"name": ga.action.name, "args": ga.args} for ga in path],
            "objects": objects, "contacts": contacts, "constraints": constraints}


def mechanics_block(model, x) -> dict | None:
    rep = model.reports.get("lever")
    if rep is None:
        return None
    v = {k: _num(model, x, e) for k, e in rep.items()}
    const = model.reports["lever_const"]
    hand = float(v["hand_force_N"][0])
    fmax = const["max_hand_force_N"]
    return {"load_weight_N": const["load_weight_N"], "tip_force_N": float(v["tip_force_N"][0]),
            "tip_normal_force_N": float(v["tip_normal_force_N"][0]),
            "hand_force_N": hand, "hand_point": v["hand_point"].tolist(),
            "push_direction": v["push_direction"].tolist(), "max_hand_force_N": fmax,
            "force_margin": (fmax - hand) / fmax,
            "fulcrum_force_N": float(v["fulcrum_force_N"][0]),
            "fulcrum_friction_ratio": float(v["fulcrum_friction_ratio"][0]),
            # The tip's friction per newton of its normal force at lift-off: below the tip's
            # coefficient where the load's ground cannot hold the pivot (it slides instead).
            "tip_friction_ratio": float(v["tip_friction_ratio"][0]),
            "pivot_point": np.asarray(const["pivot_point"]).tolist(),
            "pivot_axis": np.asarray(const["pivot_axis"]).tolist(),
            "lever": {"load_arm_m": float(v["load_arm_m"][0]),
                      "effort_arm_m": float(v["effort_arm_m"][0]),
                      "angle_rad": float(v["angle_rad"][0]),
                      "hand_offset_m": float(v["hand_offset_m"][0]),
                      "ideal_mechanical_advantage": float(v["effort_arm_m"][0] / v["load_arm_m"][0])}}


def robot_block(problem: Problem, model, x, mech: dict | None) -> dict | None:
    r = problem.robot
    if r is None:
        return None
    out = {"name": r.name, "file": str(r.file), "max_hand_force_N": r.max_hand_force_N}
    rep = model.reports.get("robot") if model is not None else None
    if rep is not None and r.chain is not None:
        chain = r.chain
        base = _num(model, x, rep["base"])
        joints = _num(model, x, rep["joints"])
        torques = _num(model, x, rep["torques"])
        lean = float(_num(model, x, rep["lean"])[0])
        out.update({
            # The yaw is periodic and LM may leave it many turns away (1e8 rad was seen);
            # written unwrapped, 10 digits of it would move the hand by millimetres.
            "base": {"x": float(base[0]), "y": float(base[1]),
                     "yaw": math.remainder(float(base[2]), 2 * math.pi)},
            "base_type": chain.base.kind, "lean_rad": lean,
            "arm_mode": "braked" if any(j.braked for j in chain.joints) else "free",
            "posture": chain.posture or None,
            "joints": {j.name: float(v) for j, v in zip(chain.joints, joints)},
            "joint_limits_rad": {j.name: [j.lower, j.upper] for j in chain.joints},
            "joint_torques_Nm": {j.name: float(v) for j, v in zip(chain.joints, torques)},
            "torque_limits_Nm": {j.name: j.torque_Nm for j in chain.joints},
            "hand_point": _num(model, x, rep["hand"]).tolist()})
        if chain.base.kind == "balancing":
            out["balance"] = {"lean_rad": lean, "max_lean_rad": chain.base.max_lean_rad,
                              "margin_rad": chain.base.max_lean_rad - abs(lean)}
    elif r.reach_band_m is not None and mech is not None:
        z = mech["hand_point"][2]
        out["reach_band"] = {"min_height_m": r.reach_band_m[0],
                             "max_height_m": r.reach_band_m[1], "hand_height_m": z,
                             "ok": bool(r.reach_band_m[0] <= z <= r.reach_band_m[1])}
    return out


def robot_flags(plan: dict) -> None:
    """reach_ok / torque_ok / balance_ok from the independent re-check's robot checks."""
    rb, v = plan.get("robot"), plan.get("verification")
    if not rb or not v or "joints" not in rb:
        return
    for flag, word in (("reach_ok", ": reach:"), ("torque_ok", ": torque:"),
                       ("balance_ok", ": balance:"), ("clear_ok", ": collision:")):
        mine = [c["ok"] for c in v["checks"] if word in c["name"]]
        rb[flag] = bool(mine) and all(mine) if flag != "balance_ok" or mine else True


def partial_plan(problem: Problem, model, x, path) -> dict:
    """The parts of a plan the re-check reads: scene, design, mechanics, robot. The mechanics
    lack their stroke block: the re-check of a candidate design computes the stroke itself
    (``checks.verify.Analysis``), the written plan states that one and ``smplan check``
    compares."""
    mech = mechanics_block(model, x)
    return {"format": FORMAT, "scene": scene_block(problem),
            "design": design_block(problem, model, x, path), "mechanics": mech,
            "robot": robot_block(problem, model, x, mech), "tolerances": TOL.as_dict()}


def build_plan(problem: Problem, result: SearchResult, time_s: float,
               analysis: Analysis | None, problem_file: str) -> dict:
    """The plan JSON of a search's outcome. A solved one comes with the re-check's
    ``analysis`` of the accepted design (its ``partial_plan``, verdict and stroke), which is
    written as it is, not computed again."""
    plan = {"format": FORMAT, "smplan_version": __version__,
            "problem": {"name": problem.name, "file": problem_file, "sha256": problem.sha256},
            "status": result.status.value, "seed": problem.seed,
            "design": None, "mechanics": None, "structure": None, "robot": None,
            "verification": None,
            "executor": [], "scene": scene_block(problem), "tolerances": TOL.as_dict()}
    if result.status is Status.SOLVED:
        part, mech, rb = analysis.plan, analysis.plan["mechanics"], analysis.plan["robot"]
        plan.update({"design": part["design"],
                     "mechanics": None if mech is None else {**mech, "stroke": analysis.stroke},
                     "robot": None if rb is None else dict(rb)})     # robot_flags adds to it
        plan["structure"] = structure_block(problem, plan)
        plan["verification"] = {"residual": result.solve.E, **analysis.verification}
        robot_flags(plan)
        plan["executor"] = build_executor(round_floats(plan))
    s = result.stats
    plan["stats"] = {"time_s": time_s, "nodes_expanded": s.nodes_expanded, "solves": s.solves,
                     "restarts": s.restarts, "cache_hits": s.cache_hits,
                     "lp_solves": s.lp_solves, "constant_fails": s.constant_fails,
                     "bound_refutations": s.bounds, "phase_one_runs": s.phase_one,
                     "margin_target": result.margin_target,
                     "search_box": _search_box(problem),
                     "restart_seeds": s.restart_seeds}
    plan["explanation"] = None if result.status is Status.SOLVED else explanation(result)
    return round_floats(plan)


def structure_block(problem: Problem, plan: dict) -> dict | None:
    """The figures of a stairs, ramp or bridge design, recomputed from the plan's numbers."""
    fig = structure_figures(Scene(plan))
    if fig is not None and "vehicle_mass" in problem.goal:
        fig["vehicle_mass_kg"] = float(problem.goal["vehicle_mass"])
    return fig


def _search_box(problem: Problem) -> dict:
    """Where on the floor the search sampled movable objects (a search device, not a bound on
    designs: no proof uses it)."""
    lo, hi = scene_box(problem)
    return {"x_m": [float(lo[0]), float(hi[0])], "y_m": [float(lo[1]), float(hi[1])]}


def explanation(result: SearchResult) -> dict:
    tried = [a for a in result.attempts if not a.cached]
    # Closest: the attempt that got furthest — its node's other constraints held and only the
    # late ones (the robot's pose, the stroke's end) failed, as deep in the plan as any.
    best = min(tried, key=lambda a: (not a.design_ok, -len(a.path), a.residual), default=None)
    binding: dict[str, int] = {}
    for a in tried:
        binding[a.constraint] = binding.get(a.constraint, 0) + 1
    summary = {
        Status.INFEASIBLE: "every role assignment was tried and each is proven to fail",
        Status.INCOMPLETE: "no design found, and no proof that there is none",
        Status.TIMEOUT: "the time budget ran out before a design was found",
    }[result.status]
    if result.reason:
        summary += f" ({result.reason})"
    return {"summary": summary,
            "binding_constraints": dict(sorted(binding.items(), key=lambda kv: -kv[1])),
            "closest": None if best is None else _attempt(best),
            "attempts": [_attempt(a) for a in result.attempts]}


def _attempt(a) -> dict:
    return {"roles": a.roles, "path": list(a.path), "failed_action": a.action,
            "constraint": a.constraint, "message": a.message,
            "best_residual": a.residual if np.isfinite(a.residual) else None, "seed": a.seed,
            "skipped_by_cache": a.cached, "design_ok": a.design_ok,
            "proof": {"certificate": a.proof, "lm_runs": a.restarts}}
