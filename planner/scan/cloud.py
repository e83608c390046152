"""Reading scans: point clouds and meshes in metres, in a camera frame or the world's.

Formats: PCD (ascii, binary, binary_compressed; its VIEWPOINT is the camera pose), PLY, OBJ,
STL, OFF, GLB (what trimesh reads: a mesh is sampled on its surface), XYZ/CSV/TXT (one point a
line, the first three columns). Several scans are merged into one cloud in the world frame,
each through its camera pose ``X_WC``; a scan without a pose is taken to be in the world frame
already (z roughly up).
"""
from __future__ import annotations

import logging
import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from ..core.errors import InputError
from .pose import pose, quat_to_R, rpy_to_R, R_to_quat, transform

log = logging.getLogger(__name__)

TEXT_SUFFIXES = (".xyz", ".csv", ".txt", ".pts")
MESH_SUFFIXES = (".ply", ".obj", ".stl", ".off", ".glb", ".gltf")
MESH_SAMPLES_PER_M2 = 40_000        # a 5 mm grid: a depth camera's density at 2-3 m
MAX_MESH_SAMPLES = 400_000
MAX_SCENE_SPAN_M = 100.0            # a depth camera sees < 10 m; far beyond that is not metres
BORDER_PX = 1.5                     # a point this close to its image's edge may be cut off there


class ScanError(InputError):
    """A scan that cannot be read, or from which no scene can be made."""


@dataclass(frozen=True)
class Cloud:
    """Every scan's points in the world frame, with what is known of where each came from."""
    points_W: np.ndarray        # (n, 3)
    scan_of: np.ndarray         # (n,) int: index into ``files``
    on_border: np.ndarray       # (n,) bool: at the edge of its scan's field of view
    eyes_W: np.ndarray          # (k, 3): camera positions (nan when a scan has no pose)
    files: tuple[str, ...]

    def __len__(self) -> int:
        return len(self.points_W)


def parse_pose(text: str) -> np.ndarray:
    """``x,y,z,roll,pitch,yaw`` (m, rad) or ``x,y,z,qw,qx,qy,qz`` -> X_WC (4x4)."""
    try:
        v = [float(t) for t in text.replace(" ", ",").split(",") if t]
    except ValueError:
        raise ScanError(f"camera pose '{text}': expected numbers x,y,z,roll,pitch,yaw "
                        "or x,y,z,qw,qx,qy,qz", key="--camera") from None
    if len(v) == 6:
        return pose(rpy_to_R(v[3:]), v[:3])
    if len(v) == 7 and np.linalg.norm(v[3:]) > 1e-9:
        return pose(quat_to_R(v[3:]), v[:3])
    raise ScanError(f"camera pose '{text}': expected 6 numbers (x,y,z,roll,pitch,yaw) or 7 "
                    f"(x,y,z,qw,qx,qy,qz), got {len(v)}", key="--camera")


def read_points(path: Path, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray | None]:
    """One scan file -> (points (n, 3) in its own frame, X_WC from the file or None)."""
    name = str(path)
    if not path.is_file():
        raise ScanError("file not found" if not path.exists() else "not a file", file=name)
    if path.stat().st_size == 0:
        raise ScanError("empty file", file=name)
    suffix = path.suffix.lower()
    if suffix == ".pcd":
        pts, X = read_pcd(path)
    elif suffix in TEXT_SUFFIXES:
        pts, X = _read_text(path), None
    elif suffix in MESH_SUFFIXES:
        pts, X = _read_trimesh(path, rng), None
    else:
        raise ScanError(f"unknown scan format '{suffix}'; smplan reads .pcd, "
                        + ", ".join(TEXT_SUFFIXES + MESH_SUFFIXES), file=name)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if len(pts) == 0:
        raise ScanError("no points (every point is missing or not finite)", file=name)
    return pts, X


def merge(paths: list[Path], cameras: list[np.ndarray | None],
          rng: np.random.Generator) -> Cloud:
    """Read every scan and put it in the world frame through its camera pose."""
    parts, scans, borders, eyes = [], [], [], []
    for i, (path, X_arg) in enumerate(zip(paths, cameras)):
        pts_C, X_file = read_points(path, rng)
        X_WC = X_arg if X_arg is not None else X_file
        _check_metres(pts_C, str(path), camera=X_WC is not None)
        if X_WC is None:
            parts.append(pts_C)
            borders.append(np.zeros(len(pts_C), bool))
            eyes.append(np.full(3, np.nan))
        else:
            parts.append(transform(X_WC, pts_C))
            borders.append(_on_border(pts_C))
            eyes.append(X_WC[:3, 3].copy())
        scans.append(np.full(len(pts_C), i))
        log.info("%s: %d points%s", path, len(pts_C), "" if X_WC is None else " (camera pose)")
    cloud = Cloud(np.concatenate(parts), np.concatenate(scans), np.concatenate(borders),
                  np.array(eyes), tuple(str(p) for p in paths))
    _check_metres(cloud.points_W, ", ".join(cloud.files), camera=False)
    return cloud


def _check_metres(pts: np.ndarray, name: str, camera: bool) -> None:
    lo, hi = np.percentile(pts, [1, 99], axis=0)
    span = float(np.max(hi - lo))
    far = float(np.median(np.linalg.norm(pts, axis=1))) if camera else 0.0
    if span > MAX_SCENE_SPAN_M or far > MAX_SCENE_SPAN_M:
        size = max(span, far)
        hint = (" — the points look like millimetres: smplan reads metres (divide by 1000)"
                if size / 1000 < MAX_SCENE_SPAN_M else "")
        raise ScanError(f"the scene spans {size:,.0f} m, more than a depth camera sees "
                        f"({MAX_SCENE_SPAN_M:g} m){hint}", file=name)


def _on_border(pts_C: np.ndarray) -> np.ndarray:
    """Points near the edge of their camera's field of view (optical frame: z forward). The
    field of view is taken from the scan itself, symmetric about the optical axis (the principal
    point at the image's centre): the largest image-plane slope along x and along y. So a top
    edge with no return (a sky, a far wall) is not mistaken for the image's edge."""
    z = pts_C[:, 2]
    ok = z > 1e-6
    out = np.zeros(len(pts_C), bool)
    if ok.sum() < 100:
        return out
    sx, sy = pts_C[ok, 0] / z[ok], pts_C[ok, 1] / z[ok]
    hi_x, hi_y = np.abs(sx).max(), np.abs(sy).max()
    lo_x, lo_y = -hi_x, -hi_y
    # The slope of one pixel: the field of view over the image's width, estimated from the
    # number of points (a 4:3 image with n pixels has sqrt(4n/3) columns).
    px = (hi_x - lo_x) / max(np.sqrt(4 * ok.sum() / 3), 1.0)
    tol = BORDER_PX * px
    out[ok] = (sx < lo_x + tol) | (sx > hi_x - tol) | (sy < lo_y + tol) | (sy > hi_y - tol)
    return out


# --- PCD ------------------------------------------------------------------------------------

_PCD_TYPES = {("F", 4): "f4", ("F", 8): "f8", ("I", 1): "i1", ("I", 2): "i2", ("I", 4): "i4",
              ("I", 8): "i8", ("U", 1): "u1", ("U", 2): "u2", ("U", 4): "u4", ("U", 8): "u8"}


def read_pcd(path: Path) -> tuple[np.ndarray, np.ndarray | None]:
    """A PCD file (PCL's format, v0.7) -> (xyz (n, 3), X_WC from VIEWPOINT or None when it is
    the identity, the PCL default)."""
    raw, name = path.read_bytes(), str(path)
    header: dict[str, list[str]] = {}
    pos, line_no = 0, 0
    while "DATA" not in header:
        end = raw.find(b"\n", pos)
        if end < 0:
            raise ScanError("PCD header has no DATA line", file=name, line=max(line_no, 1))
        line_no += 1
        text = raw[pos:end].decode("ascii", "replace").strip()
        pos = end + 1
        if text and not text.startswith("#"):
            key, *vals = text.split()
            header[key.upper()] = vals
    try:
        fields = header["FIELDS"]
        sizes = [int(s) for s in header["SIZE"]]
        types = header["TYPE"]
        counts = [int(c) for c in header.get("COUNT", ["1"] * len(fields))]
        n = int(header["POINTS"][0]) if "POINTS" in header else \
            int(header["WIDTH"][0]) * int(header.get("HEIGHT", ["1"])[0])
        kind = header["DATA"][0].lower()
        dtype = np.dtype([(f, "<" + _PCD_TYPES[(types[i].upper(), sizes[i])],
                           (counts[i],) if counts[i] > 1 else ())
                          for i, f in enumerate(_unique(fields))])
    except (KeyError, IndexError, ValueError) as exc:
        raise ScanError(f"broken PCD header ({type(exc).__name__}: {exc})", file=name,
                        line=line_no) from None
    if not {"x", "y", "z"} <= set(fields):
        raise ScanError(f"PCD has no x y z fields (it has {' '.join(fields)})", file=name,
                        key="FIELDS")
    body = raw[pos:]
    try:
        if kind == "ascii":
            cols = [fields.index(a) for a in "xyz"]
            offsets = np.cumsum([0] + counts)[:-1]
            table = np.loadtxt(body.decode("ascii").splitlines(), ndmin=2)
            pts = table[:, [offsets[c] for c in cols]] if len(table) else np.zeros((0, 3))
        elif kind == "binary":
            data = np.frombuffer(body[:n * dtype.itemsize], dtype=dtype)
            if len(data) < n:
                raise ScanError(f"PCD data ends after {len(data)} of {n} points", file=name)
            pts = np.column_stack([data[a].astype(float) for a in "xyz"])
        elif kind == "binary_compressed":
            pts = _pcd_compressed(body, dtype, n, name)
        else:
            raise ScanError(f"unknown PCD DATA kind '{kind}'", file=name, key="DATA")
    except ValueError as exc:
        raise ScanError(f"broken PCD data: {exc}", file=name) from None
    X = None
    if "VIEWPOINT" in header:
        try:
            v = [float(t) for t in header["VIEWPOINT"]]
        except ValueError:
            v = []
        if len(v) != 7:
            raise ScanError("VIEWPOINT needs 7 numbers (tx ty tz qw qx qy qz)", file=name,
                            key="VIEWPOINT")
        X = pose(quat_to_R(v[3:]), v[:3])
        if np.allclose(X, np.eye(4)):
            X = None
    return np.asarray(pts, float).reshape(-1, 3), X


def _unique(fields: list[str]) -> list[str]:
    """PCL writes padding fields all named '_': numpy needs distinct names."""
    return [f if fields.count(f) == 1 else f"{f}{i}" for i, f in enumerate(fields)]


def _pcd_compressed(body: bytes, dtype: np.dtype, n: int, name: str) -> np.ndarray:
    if len(body) < 8:
        raise ScanError("PCD binary_compressed data is truncated", file=name)
    size_c, size_u = struct.unpack("<II", body[:8])
    if size_u != n * dtype.itemsize:
        raise ScanError(f"PCD binary_compressed holds {size_u} bytes, {n} points need "
                        f"{n * dtype.itemsize}", file=name)
    data = lzf_decompress(body[8:8 + size_c], size_u)
    # Compressed PCD stores each field as one column: all x, then all y, ...
    cols, off = {}, 0
    for fname in dtype.names:
        ft = dtype.fields[fname][0]
        cols[fname] = np.frombuffer(data, dtype=ft.base, count=n * max(1, int(np.prod(ft.shape))),
                                    offset=off)
        off += n * ft.itemsize
    return np.column_stack([cols[a].astype(float) for a in "xyz"])


def lzf_decompress(src: bytes, out_len: int) -> bytes:
    """liblzf's format: a control byte < 32 starts a run of ctrl + 1 literal bytes; otherwise
    its top 3 bits (7 = read one more byte) give a copy length - 2 and its low 5 bits with the
    next byte a back-reference distance - 1."""
    out = bytearray(out_len)
    i = o = 0
    try:
        while i < len(src):
            ctrl = src[i]
            i += 1
            if ctrl < 32:
                if i + ctrl + 1 > len(src) or o + ctrl + 1 > out_len:
                    raise IndexError
                out[o:o + ctrl + 1] = src[i:i + ctrl + 1]
                i += ctrl + 1
                o += ctrl + 1
                continue
            length = ctrl >> 5
            if length == 7:
                length += src[i]
                i += 1
            ref = o - ((ctrl & 0x1F) << 8) - src[i] - 1
            i += 1
            length += 2
            if ref < 0:
                raise ValueError("back-reference before the start")
            if o + length > out_len:
                raise ValueError("LZF stream gives more bytes than the header says")
            for k in range(length):         # may overlap its own output: byte by byte
                out[o + k] = out[ref + k]
            o += length
    except IndexError:
        raise ValueError("LZF stream is truncated") from None
    if o != out_len:
        raise ValueError(f"LZF stream gave {o} bytes, expected {out_len}")
    return bytes(out)


def write_pcd(path: Path, points: np.ndarray, X_WC: np.ndarray | None = None) -> Path:
    """Binary PCD of float32 x y z; the camera pose goes into VIEWPOINT."""
    pts = np.ascontiguousarray(points, dtype="<f4")
    vp = "0 0 0 1 0 0 0"
    if X_WC is not None:
        q = R_to_quat(X_WC[:3, :3])
        vp = " ".join(f"{v:.9g}" for v in (*X_WC[:3, 3], *q))
    head = (f"# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\n"
            f"SIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH {len(pts)}\nHEIGHT 1\n"
            f"VIEWPOINT {vp}\nPOINTS {len(pts)}\nDATA binary\n")
    path.write_bytes(head.encode("ascii") + pts.tobytes())
    return path


# --- other formats --------------------------------------------------------------------------

def _read_text(path: Path) -> np.ndarray:
    name = str(path)
    try:
        text = path.read_text()
    except UnicodeDecodeError:
        raise ScanError("not a text file (expected one point a line: x y z)", file=name) from None
    rows = []
    for no, line in enumerate(text.splitlines(), 1):
        s = line.strip()
        if not s or s[0] in "#/%":
            continue
        toks = s.replace(",", " ").replace(";", " ").replace("\t", " ").split()
        try:
            rows.append([float(t) for t in toks[:3]])
        except ValueError:
            if not rows:              # a header line before the first point
                continue
            raise ScanError(f"expected numbers x y z, got '{s[:40]}'", file=name,
                            line=no) from None
        if len(rows[-1]) < 3:
            raise ScanError(f"expected 3 numbers x y z, got {len(rows[-1])}", file=name,
                            line=no)
    return np.array(rows, float).reshape(-1, 3)


def _read_trimesh(path: Path, rng: np.random.Generator) -> np.ndarray:
    try:
        geom = trimesh.load(str(path))
    except Exception as exc:     # trimesh raises many kinds of error for unreadable files
        raise ScanError(f"cannot read {path.suffix} file: {exc}", file=str(path)) from None
    if isinstance(geom, trimesh.Scene):
        geoms = list(geom.dump()) if geom.geometry else []
        geom = trimesh.util.concatenate(geoms) if geoms else None
    if isinstance(geom, trimesh.PointCloud):
        return np.asarray(geom.vertices, float)
    if isinstance(geom, trimesh.Trimesh) and len(geom.faces):
        count = int(min(MAX_MESH_SAMPLES, max(1000, geom.area * MESH_SAMPLES_PER_M2)))
        pts, _ = trimesh.sample.sample_surface(geom, count, seed=rng)
        return np.asarray(pts, float)
    if geom is not None and hasattr(geom, "vertices") and len(geom.vertices):
        return np.asarray(geom.vertices, float)
    raise ScanError("no points or triangles in the file", file=str(path))
