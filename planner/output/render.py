"""Pictures of a plan: a side view (x–z; for a turned stairs or ramp, along its climb) and a
top view (x–y) of the design, with the robot in its push pose, the contacts marked and the
push drawn as an arrow with its force."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial import ConvexHull

from ..checks.scene import Scene
from ..core.geometry import climb_frame
from ..physics.stroke import planned_force
from ..robots import robot_config
from ..robots.kinematics import frames
from .plan_file import force_line

ROLE_COLORS = {"load": "#c0504d", "fulcrum": "#9bbb59", "lever": "#d9a441"}


def _hull2d(pts: np.ndarray) -> np.ndarray:
    try:
        return pts[ConvexHull(pts).vertices]
    except Exception:   # degenerate (flat) projections: draw the points' bounding segment
        return pts[[np.argmin(pts[:, 0]), np.argmax(pts[:, 0])]]


def render(plan: dict, out: Path) -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    sc = Scene(plan)
    roles = {v: k for k, v in plan["design"]["roles"].items()}
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.2), gridspec_kw={"width_ratios": [1.4, 1]})
    use = _reach_use(plan)
    reach = use["args"]["reach"] if use is not None else None
    n = climb_frame(reach)[0] if reach is not None else np.eye(3)[0]
    side = "x" if n[0] == 1.0 else "along the climb"
    # Each view: its title, axis names and (2, 3) projection of world points.
    views = ((f"side ({side}–z)", (side, "z"), np.array([n, [0.0, 0.0, 1.0]])),
             ("top (x–y)", ("x", "y"), np.eye(3)[:2]))
    robot_lines = _robot_segments(plan)
    for ax, (title, names, P) in zip(axes, views):
        for name in sorted(sc.poses):
            V = sc.W(name, sc.bodies[name].mesh.convex_hull.vertices) @ P.T
            poly = _hull2d(V)
            color = ROLE_COLORS.get(roles.get(name, ""), "#aaaaaa")
            ax.fill(poly[:, 0], poly[:, 1], color=color, alpha=0.55, ec="k", lw=0.8)
            c = V.mean(axis=0)
            ax.annotate(f"{name}" + (f"\n({roles[name]})" if name in roles else ""), c,
                        ha="center", va="center", fontsize=7)
        for a, b, r in robot_lines:
            a, b = P @ a, P @ b
            ax.plot([a[0], b[0]], [a[1], b[1]], color="#4f81bd", lw=max(1.5, 60 * r),
                    alpha=0.55, solid_capstyle="round")
        for c in plan["design"]["contacts"]:
            p = P @ np.asarray(c["point"], float)
            ax.plot(p[0], p[1], "o", ms=6, mfc="white", mec="k")
        m = plan.get("mechanics")
        if m:
            H, u = np.array(m["hand_point"]), np.array(m["push_direction"])
            H, tail = P @ H, P @ (H - 0.35 * u)
            ax.annotate("", xy=(H[0], H[1]), xytext=(tail[0], tail[1]),
                        arrowprops=dict(arrowstyle="-|>", color="crimson", lw=2.5))
            ax.annotate(f"{m['hand_force_N']:.0f} N", (tail[0], tail[1]), color="crimson",
                        fontsize=9, ha="left", va="bottom")
            pivot = P @ np.array(m["pivot_point"])
            ax.plot(pivot[0], pivot[1], "^", color="k", ms=7)
        side_view = names[1] == "z"
        if side_view and reach is not None:
            x, h = climb_frame(reach)[2], float(reach["height"])
            what = "sill" if use["template"].startswith("stair") else "edge"
            ax.plot([x - 0.4, x], [h, h], color="crimson", lw=2, ls="--")
            ax.annotate(what, (x - 0.4, h), color="crimson", fontsize=8, va="bottom")
        if side_view:
            ax.axhline(0, color="k", lw=1)
        ax.set_title(title)
        ax.set_aspect("equal")
        ax.grid(True, alpha=0.3)
        ax.set_xlabel(names[0] + " (m)")
        ax.set_ylabel(names[1] + " (m)")
    fig.suptitle(_caption(plan), fontsize=10)
    fig.tight_layout()
    out = Path(out)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def _reach_use(plan: dict) -> dict | None:
    """The first constraint of the design that carries the goal's reach (stairs, ramp)."""
    for u in (plan.get("design") or {}).get("constraints", []):
        reach = u["args"].get("reach") if isinstance(u.get("args"), dict) else None
        if isinstance(reach, dict) and "height" in reach:
            return u
    return None



def _caption(plan: dict) -> str:
    roles = ", ".join(f"{k}: {v}" for k, v in plan["design"]["roles"].items())
    m = plan.get("mechanics") or {}
    rb = plan.get("robot") or {}
    line = f"{plan['problem']['name']} — {plan['status']} — {roles}"
    if m:
        line += (f"\n{force_line(m)}, lever IMA "
                 f"{m['lever']['ideal_mechanical_advantage']:.2f}")
    st = plan.get("structure") or {}
    if st.get("kind") == "stairs":
        line += (f"\n{len(st['steps'])} steps, tops "
                 + ", ".join(f"{s['height_m']:.2f}" for s in st["steps"])
                 + f" m; lane {st['lane_width_m']:.2f} m; least COM margin "
                 f"{100 * st['min_stability_margin_m']:.1f} cm")
        if st.get("min_margin_with_vehicle_m") is not None:
            line += (f", {100 * st['min_margin_with_vehicle_m']:.1f} cm with a "
                     f"{st.get('vehicle_mass_kg', 0):g} kg vehicle on a tread corner")
    elif st.get("kind") == "ramp":
        # The ramp's *_x_m figures are along its climb: world x unless the reach is turned.
        use = _reach_use(plan)
        at = "x = {:.2f} m" if climb_frame(use["args"]["reach"])[0][0] == 1.0 else \
            "{:.2f} m along the climb"
        line += (f"\nramp: slope {st['slope_rad']:.3f} rad, {st['overlap_m']:.2f} m beyond the "
                 f"edge at {at.format(st['edge_x_m'])}, foot at {at.format(st['foot_x_m'])}"
                 + (f", on {' + '.join(st['support'])}" if st.get("support") else ""))
    elif st.get("kind") == "bridge":
        line += (f"\nbridge: gap {st['gap_m']:.2f} m, overlaps {st['overlap_from_m']:.2f} / "
                 f"{st['overlap_to_m']:.2f} m, slope {st['slope_rad']:.3f} rad")
    if "joints" in rb:
        flags = " ".join(f"{k[:-3]} {'ok' if rb.get(k) else 'FAIL'}"
                         for k in ("reach_ok", "torque_ok", "balance_ok", "clear_ok") if k in rb)
        line += f"; {rb['name']}: {flags}"
        if "balance" in rb:
            line += f", lean {rb['balance']['lean_rad']:.2f} rad"
    return line


def _robot_segments(plan: dict):
    rb = plan.get("robot") or {}
    if "joints" not in rb:
        return []
    _, chain, base, lean, q = robot_config(plan)
    links, fixed = frames(chain, base, lean, np.asarray(q, float))
    out = []
    for link, R, p in links + fixed:
        if link.capsule is not None:
            out.append((p + R @ link.capsule.p0, p + R @ link.capsule.p1, link.capsule.radius))
    return out


def render_forces(plan: dict, out: Path) -> Path:
    """The predicted force of each executor step against the robot's limit: the overturn
    force over the tilt (as seed 001 fig. 8b), the push force over the load's tilt (the
    whole-stroke model), and grip and arm loads."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    steps = plan.get("executor") or []
    curves = [s for s in steps if s["primitive"] in ("reorient", "push") and "force_curve" in s]
    bars = [s for s in steps if s["primitive"] in ("lift", "carry", "push")]
    ncols = len(curves) + 1
    fig, axes = plt.subplots(1, ncols, figsize=(5 * ncols, 4), squeeze=False)
    for ax, s in zip(axes[0], curves):
        th = np.degrees(s["force_curve"]["tilt_rad"])
        F = s["force_curve"]["force_N"]
        top = max(s["limit_N"], max(F)) * 1.15
        if s["primitive"] == "reorient":
            ax.plot(th, F, color="tab:blue", lw=2, label="push needed (seed 001 eq. 3)")
            ax.set(xlabel="tilt (deg)", ylabel="horizontal push (N)", ylim=(0, top),
                   title=f"step {s['step']}: overturn {s['object']} {s['from_base_face']} → "
                         f"{s['to_base_face']}")
        else:
            ax.plot(th, F, color="tab:blue", lw=2, label="hand force needed (quasi-static)")
            ax.axhline(s["force_N"], color="tab:blue", ls=":", label="planned (the peak)")
            ax.axhline(0, color="k", lw=0.8)
            ax.set(xlabel="load tilt (deg)", ylabel="push on the lever (N)",
                   ylim=(min(0.0, min(F)) * 1.15, top),
                   title=f"step {s['step']}: push {s['object']} over the stroke "
                         f"({s['stroke_m']:.2f} m)")
        ax.axhline(s["limit_N"], color="crimson", ls="--", label="robot limit")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    ax = axes[0][-1]
    labels, vals, lims = [], [], []
    for s in bars:
        v = s.get("grip_force_N", s.get("arm_load_N", s.get("force_N")))
        labels.append(f"{s['step']} {s['primitive']}\n{s['object']}")
        vals.append(v)
        lims.append(s["limit_N"])
    x = np.arange(len(vals))
    ax.bar(x, vals, color=["tab:green" if v <= L else "tab:red" for v, L in zip(vals, lims)])
    ax.scatter(x, lims, marker="_", s=900, color="crimson", label="robot limit", zorder=3)
    ax.set_xticks(x, labels, fontsize=7)
    ax.set(ylabel="force (N)", title="grip, arm load and push per step")
    ax.legend(fontsize=8)
    ax.grid(True, axis="y", alpha=0.3)
    fig.suptitle(f"{plan['problem']['name']}: forces of the executor steps", fontsize=10)
    fig.tight_layout()
    out = Path(out)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def render_sim_frames(plan: dict, frames: list, out: Path, extra: list[dict] = (),
                      title: str | None = None) -> Path:
    """Side views (x–z) of a MuJoCo run, one panel per recorded frame: ``frames`` holds
    (time, {body: (R, p)}) as ``simulate.LeverSim.run`` records them; ``extra``: boxes the
    simulation added (test vehicles), drawn in red."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    sc = Scene(plan)
    roles = {v: k for k, v in plan["design"]["roles"].items()}
    cols = min(4, max(1, len(frames)))
    rows = int(np.ceil(len(frames) / cols)) or 1
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 2.8 * rows), squeeze=False)
    boxes = {e["name"]: np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1)
                                  for sz in (-1, 1)]) * np.asarray(e["size"]) / 2 for e in extra}
    everything = np.vstack([sc.W(n, sc.bodies[n].mesh.convex_hull.vertices) for n in sc.poses])
    lo, hi = everything.min(axis=0) - 0.3, everything.max(axis=0) + 0.3
    for ax in axes.ravel()[len(frames):]:
        ax.axis("off")
    for ax, (t, poses) in zip(axes.ravel(), frames):
        for name, (R, p) in poses.items():
            if name in boxes:
                V = boxes[name] @ R.T + p
                color = "crimson"
            elif name in sc.bodies:
                V = sc.bodies[name].mesh.convex_hull.vertices @ R.T + p
                color = ROLE_COLORS.get(roles.get(name, ""), "#aaa")
            else:
                continue
            poly = _hull2d(V[:, [0, 2]])
            ax.fill(poly[:, 0], poly[:, 1], color=color, alpha=0.6, ec="k", lw=0.6)
        ax.axhline(0, color="k", lw=1)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(-0.05, hi[2] + 0.3)
        ax.set_aspect("equal")
        ax.set_title(f"t = {t:.2f} s", fontsize=9)
        ax.tick_params(labelsize=7)
    if title is None:
        title = (f"{plan['problem']['name']}: MuJoCo, push capped at the planned "
                 f"{planned_force(plan):.0f} N")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    out = Path(out)
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out
