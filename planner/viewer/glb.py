"""The scene as glTF binary (``smplan show --glb``, ``smplan solve --glb``), through trimesh's
exporter: one node per object, named as in the plan, at its pose (the design's, or where an
unused object lies); one node per robot link, ``robot/<link>``, its capsule in the push pose;
one per test vehicle. glTF's frame is y up (glTF 2.0 §3.4), smplan's z up: every node carries
``Y_UP`` = a turn of -90° about x, (x, y, z) -> (x, z, -y), so a glTF viewer shows the scene
upright and the loaded vertices are the world's through that turn.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

from .poses import from_pose7

Y_UP = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0], [0, -1.0, 0, 0], [0, 0, 0, 1.0]])
CAPSULE_COLOR = "#4f81bd"


def _material(color: str, opacity: float = 1.0):
    rgb = [int(color[i:i + 2], 16) / 255 for i in (1, 3, 5)]
    return trimesh.visual.material.PBRMaterial(
        baseColorFactor=[*rgb, opacity], metallicFactor=0.0, roughnessFactor=0.8,
        alphaMode="BLEND" if opacity < 1 else "OPAQUE", doubleSided=opacity < 1)


def _matrix(pose) -> np.ndarray:
    R, p = from_pose7(pose)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def _capsule(link: dict) -> tuple[trimesh.Trimesh, np.ndarray]:
    """The link's capsule in its own frame (axis z, centred) and its world transform."""
    a, b = np.asarray(link["a"], float), np.asarray(link["b"], float)
    length = float(np.linalg.norm(b - a))
    mesh = trimesh.creation.capsule(height=length, radius=link["radius"], count=[12, 12])
    T = np.eye(4)
    if length > 0:
        T[:3, :3] = trimesh.geometry.align_vectors([0, 0, 1.0], (b - a) / length)[:3, :3]
    T[:3, 3] = (a + b) / 2
    return mesh, T


def glb_scene(desc: dict) -> trimesh.Scene:
    """A trimesh scene of the description's objects, robot links and test vehicles, in
    glTF's y-up frame."""
    scene = trimesh.Scene()
    for o in desc["objects"]:
        mesh = trimesh.Trimesh(np.asarray(o["vertices"]), np.asarray(o["faces"]), process=False)
        mesh.visual = trimesh.visual.TextureVisuals(material=_material(o["color"], o["opacity"]))
        scene.add_geometry(mesh, node_name=o["name"], geom_name=o["name"],
                           transform=Y_UP @ _matrix(o["pose"]))
    for link in (desc.get("robot") or {}).get("links", []):
        mesh, T = _capsule(link)
        mesh.visual = trimesh.visual.TextureVisuals(material=_material(CAPSULE_COLOR))
        name = f"robot/{link['name']}"
        scene.add_geometry(mesh, node_name=name, geom_name=name, transform=Y_UP @ T)
    for box in desc["overlays"]["boxes"]:
        mesh = trimesh.creation.box(extents=box["size"])
        mesh.visual = trimesh.visual.TextureVisuals(material=_material(box["color"]))
        scene.add_geometry(mesh, node_name=box["name"], geom_name=box["name"],
                           transform=Y_UP @ _matrix(box["pose"]))
    return scene


def write_glb(desc: dict, out: Path) -> Path:
    out = Path(out)
    out.write_bytes(glb_scene(desc).export(file_type="glb"))
    return out
