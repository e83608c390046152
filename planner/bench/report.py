"""What a person wants from a bench run: a summary table, a CSV, plots, and comparisons."""
from __future__ import annotations

import csv
import math
import statistics
from collections import defaultdict
from pathlib import Path


def _pct(xs: list[float], q: float) -> float:
    xs = sorted(xs)
    if not xs:
        return math.nan
    k = (len(xs) - 1) * q
    lo, hi = math.floor(k), math.ceil(k)
    return xs[lo] + (xs[hi] - xs[lo]) * (k - lo)


def summary_rows(records: list[dict]) -> list[dict]:
    groups: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for r in records:
        groups[(r["family"], r["variant"])].append(r)
    rows = []
    for (fam, var), rs in sorted(groups.items()):
        times = [r["time_s"] for r in rs if r.get("time_s") is not None]
        margins = [r["force_margin"] for r in rs if r.get("force_margin") is not None]
        solved = sum(r["status"] == "solved" for r in rs)
        rows.append({"family": fam, "variant": var, "jobs": len(rs), "solved": solved,
                     "success_rate": solved / len(rs),
                     "failed": sum(r["status"] in ("crashed", "killed", "worker_killed",
                                                   "error", "bad_input") for r in rs),
                     "median_time_s": _pct(times, 0.5), "p90_time_s": _pct(times, 0.9),
                     "median_margin": _pct(margins, 0.5) if margins else None,
                     "min_margin": min(margins) if margins else None})
    return rows


def summary_table(records: list[dict]) -> str:
    head = ("family", "variant", "jobs", "solved", "success", "median s", "p90 s",
            "median margin", "min margin", "failed")
    lines = [head]
    for r in summary_rows(records):
        f = lambda v, fmt: "-" if v is None or (isinstance(v, float) and math.isnan(v)) \
            else format(v, fmt)  # noqa: E731
        lines.append((r["family"], r["variant"], str(r["jobs"]), str(r["solved"]),
                      f"{100 * r['success_rate']:.0f} %", f(r["median_time_s"], ".3f"),
                      f(r["p90_time_s"], ".3f"), f(r["median_margin"], ".2f"),
                      f(r["min_margin"], ".2f"), str(r["failed"])))
    w = [max(len(l[i]) for l in lines) for i in range(len(head))]
    out = ["  ".join(c.ljust(w[i]) for i, c in enumerate(l)).rstrip() for l in lines]
    out.insert(1, "  ".join("-" * x for x in w))
    ratio = variant_ratios(records)
    if ratio:
        out.append("")
        out.append("naive / smplan time, geometric mean over jobs run both ways (a naive job "
                   "that hit its timeout counts at the timeout: a lower bound):")
        out.extend(f"  {fam}: {v:.1f}x ({n} jobs)" for fam, (v, n) in sorted(ratio.items()))
    return "\n".join(out)


def variant_ratios(records: list[dict], slow: str = "naive", fast: str = "smplan") -> dict:
    """Per family: geometric mean of slow/fast time over jobs that both variants ran."""
    by: dict[tuple, dict[str, dict]] = defaultdict(dict)
    for r in records:
        key = (r["family"], r["problem"], str(sorted(r["parameters"].items())), r["seed"])
        by[key][r["variant"]] = r
    acc: dict[str, list[float]] = defaultdict(list)
    for key, vs in by.items():
        if slow in vs and fast in vs and vs[slow]["time_s"] and vs[fast]["time_s"]:
            acc[key[0]].append(math.log(vs[slow]["time_s"] / vs[fast]["time_s"]))
    return {f: (math.exp(statistics.mean(v)), len(v)) for f, v in acc.items()}


CSV_FIELDS = ("job_id", "family", "variant", "problem", "seed", "status", "exit_code", "time_s",
              "nodes", "solves", "restarts", "force_margin", "hand_force_N", "n_objects",
              "load_mass_kg", "parameters", "error", "smplan_version", "git_revision")


def write_csv(records: list[dict], path: Path) -> None:
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=CSV_FIELDS, extrasaction="ignore")
        w.writeheader()
        for r in records:
            p = r.get("parameters", {})
            w.writerow({**r, "n_objects": p.get("n_objects"), "load_mass_kg": p.get("load_mass_kg"),
                        "parameters": ";".join(f"{k}={v}" for k, v in sorted(p.items())
                                               if k not in ("n_objects", "load_mass_kg"))})


def write_plots(records: list[dict], folder: Path) -> list[Path]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    # Time against the number of candidate objects, per variant, with the median per count.
    fig, ax = plt.subplots(figsize=(6, 4))
    for var in sorted({r["variant"] for r in records}):
        pts = [(r["parameters"].get("n_objects"), r["time_s"]) for r in records
               if r["variant"] == var and r.get("time_s") and r["parameters"].get("n_objects")]
        if not pts:
            continue
        ax.scatter(*zip(*pts), s=10, alpha=0.4)
        by = defaultdict(list)
        for n, t in pts:
            by[n].append(t)
        ns = sorted(by)
        ax.plot(ns, [statistics.median(by[n]) for n in ns], marker="o", label=f"{var} (median)")
    ax.set(xlabel="candidate objects", ylabel="time per problem (s)", yscale="log",
           title="Planning time against scene size")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    out.append(_save(fig, folder / "time_vs_objects.png"))
    # Success rate against load mass.
    fig, ax = plt.subplots(figsize=(6, 4))
    for var in sorted({r["variant"] for r in records}):
        by = defaultdict(list)
        for r in records:
            m = r["parameters"].get("load_mass_kg")
            if r["variant"] == var and m is not None:
                by[round(m / 20) * 20].append(r["status"] == "solved")
        if by:
            ms = sorted(by)
            ax.plot(ms, [100 * sum(by[m]) / len(by[m]) for m in ms], marker="o", label=var)
    ax.set(xlabel="load mass (kg, 20 kg bins)", ylabel="solved (%)", ylim=(-5, 105),
           title="Success rate against load mass")
    ax.grid(True, alpha=0.3)
    ax.legend()
    out.append(_save(fig, folder / "success_vs_mass.png"))
    # Force margins of solved designs.
    fig, ax = plt.subplots(figsize=(6, 4))
    margins = [r["force_margin"] for r in records if r.get("force_margin") is not None]
    ax.hist(margins, bins=20, range=(0, 1), color="tab:green", alpha=0.8)
    ax.set(xlabel="force margin (1 - hand force / limit)", ylabel="designs",
           title=f"Force margins ({len(margins)} solved designs)")
    out.append(_save(fig, folder / "force_margin_hist.png"))
    return out


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt
    plt.close(fig)
    return path


def compare(old: list[dict], new: list[dict]) -> str:
    """Per-family geometric-mean time ratio new/old over jobs in both, and every status that
    changed."""
    o = {(r["job_id"]): r for r in old}
    n = {(r["job_id"]): r for r in new}
    both = sorted(set(o) & set(n))
    acc: dict[str, list[float]] = defaultdict(list)
    changed = []
    for k in both:
        a, b = o[k], n[k]
        if a.get("time_s") and b.get("time_s"):
            acc[(b["family"], b["variant"])].append(math.log(b["time_s"] / a["time_s"]))
        if a["status"] != b["status"]:
            changed.append(f"  {b['family']} {b['variant']} seed {b['seed']} "
                           f"{_params(b)}: {a['status']} -> {b['status']}")
    lines = [f"{len(both)} jobs in both files ({len(set(n) - set(o))} only in the new, "
             f"{len(set(o) - set(n))} only in the old)", "time new/old, geometric mean:"]
    for (fam, var), v in sorted(acc.items()):
        lines.append(f"  {fam} ({var}): {math.exp(statistics.mean(v)):.2f}x over {len(v)} jobs")
    lines.append(f"status changes: {len(changed)}")
    lines.extend(changed)
    return "\n".join(lines)


def _params(r: dict) -> str:
    return ",".join(f"{k}={v}" for k, v in sorted(r["parameters"].items())) or r["problem"]
