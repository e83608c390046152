"""Random lever and stairs problems for benchmarks and sweeps, generated from a seed.

Candidates are drawn from small menus (a few plank lengths, a few block kinds) so that, as in
found-object scenes, many candidates share a class: search time should then grow polynomially
with the number of candidates, not exponentially.
"""
from __future__ import annotations

import numpy as np

PLANK_LENGTHS = (1.5, 2.0, 2.5, 3.0)
BLOCKS = ("cinder_block", "crate_small", "crate_medium", "triangular_prism")


def random_lever(n_objects: int, gen_seed: int) -> dict:
    """A lever problem (as YAML data) with ``n_objects`` movable candidates (>= 2): at least
    one plank and one block, the rest drawn at random."""
    if n_objects < 2:
        raise ValueError("a lever problem needs at least 2 candidate objects")
    rng = np.random.default_rng([gen_seed, n_objects])
    mass = float(np.round(rng.uniform(30, 150), 1))
    size = [float(np.round(rng.uniform(0.4, 0.7), 2)), float(np.round(rng.uniform(0.4, 0.7), 2)),
            float(np.round(rng.uniform(0.6, 1.0), 2))]
    objects = [{"name": "load", "shape": "box", "size": size, "mass": mass, "fixed": True,
                "pose": {"xyz": [2.0, 0.0, size[2] / 2]},
                "lift": [-size[0] / 2, 0.0, -size[2] / 2 + 0.05]}]
    kinds = ["plank", "block"] + list(rng.choice(["plank", "block"], size=n_objects - 2))
    for i, kind in enumerate(kinds):
        if kind == "plank":
            length = float(rng.choice(PLANK_LENGTHS))
            objects.append({"name": f"plank{i}", "from": "lumber_2x4",
                            "size": [length, 0.089, 0.038], "mass": round(5.0 * length, 3)})
        else:
            objects.append({"name": f"block{i}", "from": str(rng.choice(BLOCKS))})
    return {"smplan": 1, "name": f"random-lever-n{n_objects}-s{gen_seed}", "domain": "lever",
            "robot": "krang", "seed": 0, "objects": objects,
            "goal": {"overturn": "load", "max_hand_force": 300}}


def random_stairs(n_objects: int, gen_seed: int) -> dict:
    """A stairs problem (as YAML data): a wall at x = 2.5 m, a sill 0.4-1.4 m high, and
    ``n_objects`` light boxes of one to three sizes (so classes matter), with random rise,
    tread and lane limits."""
    rng = np.random.default_rng([gen_seed, n_objects, 7])
    n_kinds = int(rng.integers(1, 4))
    kinds = [[round(float(rng.uniform(0.35, 0.8)), 2), round(float(rng.uniform(0.3, 0.6)), 2),
              round(float(rng.uniform(0.15, 0.4)), 2)] for _ in range(n_kinds)]
    objects = [{"name": "wall", "shape": "box", "size": [0.3, 3.0, 3.0], "mass": 2000,
                "fixed": True, "pose": {"xyz": [2.65, 0.0, 1.5]}}]
    for i in range(n_objects):
        k = kinds[int(rng.integers(0, n_kinds))]
        objects.append({"name": f"box{i + 1}", "shape": "box", "size": k,
                        "mass": round(60.0 * k[0] * k[1] * k[2] + 2.0, 2),
                        "pose": {"xyz": [-1.0 + 0.9 * (i % 4), 1.6 + 0.9 * (i // 4), k[2] / 2]}})
    return {"smplan": 1, "name": f"random-stairs-n{n_objects}-s{gen_seed}", "domain": "stairs",
            "seed": 0, "objects": objects,
            "goal": {"reach": {"height": round(float(rng.uniform(0.4, 1.4)), 2),
                               "at": {"x": 2.5}},
                     "max_rise": round(float(rng.uniform(0.2, 0.45)), 2),
                     "min_tread": round(float(rng.uniform(0.2, 0.4)), 2),
                     "min_width": round(float(rng.uniform(0.25, 0.5)), 2)}}


GENERATORS = {"random_lever": random_lever, "random_stairs": random_stairs}
