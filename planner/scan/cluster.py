"""Splitting the points above the ground into objects: Euclidean clustering by KD-tree region
growing on a voxel grid.

The points are first reduced to one per voxel (their mean), so the neighbour search costs the
same for a sparse and a dense scan; voxels closer than ``gap_m`` join one cluster (connected
components of the KD-tree's neighbour pairs); every point takes its voxel's label. Objects
closer than ``gap_m`` merge: the fit says so when the merged cluster is not one shape.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class ClusterSettings:
    voxel_m: float = 0.01
    gap_m: float = 0.03             # objects closer than this are one cluster
    min_points: int = 150           # smaller clusters are noise (flying pixels, ground noise)
    min_height_m: float = 0.012     # above the ground noise band (see ``above_ground``)


def above_ground(points_G: np.ndarray, ranges_m: np.ndarray | None, sigma_per_m2: float,
                 settings: ClusterSettings = ClusterSettings()) -> np.ndarray:
    """Which points (levelled, z up) stand clear of the ground's noise: higher than three
    standard deviations of the depth noise at their range, and at least ``min_height_m``."""
    limit = np.full(len(points_G), settings.min_height_m)
    if ranges_m is not None and sigma_per_m2 > 0:
        limit = np.maximum(limit, 3 * sigma_per_m2 * ranges_m ** 2)
    return points_G[:, 2] > limit


def clusters(points: np.ndarray, settings: ClusterSettings = ClusterSettings()) -> list[np.ndarray]:
    """Indices into ``points`` (n, 3) of each cluster, largest first; noise dropped."""
    if len(points) == 0:
        return []
    ijk = np.floor(points / settings.voxel_m).astype(np.int64)
    ijk -= ijk.min(axis=0)
    span = ijk.max(axis=0) + 1
    key = (ijk[:, 0] * span[1] + ijk[:, 1]) * span[2] + ijk[:, 2]     # one integer a voxel
    _, voxel_of, counts = np.unique(key, return_inverse=True, return_counts=True)
    centres = np.zeros((len(counts), 3))
    np.add.at(centres, voxel_of, points)
    centres /= counts[:, None]
    pairs = cKDTree(centres).query_pairs(settings.gap_m, output_type="ndarray")
    m = len(centres)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(m, m))
    _, label = connected_components(graph, directed=False)
    point_label = label[voxel_of]
    size = np.bincount(point_label)
    keep = [c for c in np.argsort(-size, kind="stable") if size[c] >= settings.min_points]
    dropped = int(size.sum() - size[keep].sum())
    if dropped:
        log.info("clusters: %d points in %d clusters below %d points dropped as noise", dropped,
                 int((size < settings.min_points).sum()), settings.min_points)
    order = np.argsort(point_label, kind="stable")
    starts = np.searchsorted(point_label[order], np.arange(len(size) + 1))
    return [order[starts[c]:starts[c + 1]] for c in keep]
