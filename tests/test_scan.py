"""smplan scene: scans rendered from the examples back to problems that solve like the originals;
the readers, the pieces of recognition and the answers to bad scans.

Renders use trimesh ray casting (Embree through embreex) with a Kinect-like noise model; the
lever and ramp scenes are rendered at 320 x 240 from two camera poses, the stairs at the full
640 x 480 from one.
"""
import re

import numpy as np
import pytest
import trimesh
import yaml

from conftest import EXAMPLES, ROOT
from planner.api import load, solve_file
from planner.scan.cloud import ScanError, lzf_decompress, parse_pose, read_pcd, write_pcd
from planner.scan.fixtures import LOAD_100KG, compare, render_example, write_user_catalog
from planner.scan.pose import R_to_rpy, look_at, rpy_to_R
from planner.scan.render import Camera, render, scene_meshes

# Per example: the resolution factor of its renders and the scene options a user would give.
CASES = {
    "krang_lever_50kg": (0.5, ["--domain", "lever", "--robot", "krang"]),
    "krang_lever_100kg": (0.5, ["--domain", "lever", "--robot", "krang"]),
    "stairs_two_step_window": (1.0, ["--domain", "stairs", "--robot", "krang"]),
    "ramp_platform": (0.5, ["--domain", "ramp", "--density", "470"]),
}
# What each example's recovered objects must match (original name -> catalog entry or None).
MATCHES = {
    "krang_lever_50kg": {"load": None, "block1": "cinder_block", "block2": "cinder_block",
                         "plank_short": "plank_1_7", "plank_long": "plank_2_5"},
    "krang_lever_100kg": {"load": "load_100kg", "block1": "cinder_block", "block2": "cinder_block",
                          "plank_short": "plank_1_7", "plank_long": "plank_2_5"},
    "stairs_two_step_window": {"wall": None, "crate_a": "crate_600x500x300",
                               "crate_b": "crate_600x500x300", "crate_c": "crate_600x500x300"},
    "ramp_platform": {"platform": None, "plank_short": None, "plank_long": None},
}


def _flow(v) -> str:
    return yaml.safe_dump(v, default_flow_style=True).strip()


def _objects_with_comments(text: str) -> dict:
    """Object name -> (its two comment lines, lower-bound flags of its fitted size)."""
    out, comments = {}, []
    for line in text.splitlines():
        if line.startswith("  # "):
            comments.append(line[4:])
        elif line.startswith("  - {name: "):
            name = line.split("name: ")[1].split(",")[0]
            sizes = re.match(r"\w+ ((?:[\d.]+\+? x )*[\d.]+\+?) m fitted", comments[-2])
            flags = [s.endswith("+") for s in sizes.group(1).split(" x ")]
            out[name] = (comments[-2:], flags)
            comments = []
    return out


def recover(run, tmp_path, example: str, load_entry: bool | None = None):
    """Render the example, run `smplan scene` once to see what it names what, then again with
    the original names and what no scan shows (the load's mass and lift, a wall's mass), as a
    user would. load_entry: give the 100 kg load as a catalog entry (default: for the 100 kg
    example). Returns (original problem, recovered file, its text)."""
    scale, opts = CASES[example]
    original = load(EXAMPLES / f"{example}.yaml")
    data = yaml.safe_load((EXAMPLES / f"{example}.yaml").read_text())
    scans = render_example(original, example, tmp_path / "scans", scale=scale)
    # The 100 kg load as a known object, as the seed's loads were (its recognition test checks
    # the match); the solve test runs it fitted too.
    if load_entry is None:
        load_entry = example == "krang_lever_100kg"
    cat = write_user_catalog(tmp_path / "objects", LOAD_100KG if load_entry else None)
    goal = [f"--goal={k}={_flow(v)}" for k, v in data["goal"].items()]
    base = [*scans, *opts, "--catalog", cat]
    first = run("scene", *base, "-o", tmp_path / "first.yaml")
    base += goal
    assert first.exit_code == 0, first.stderr
    rec = yaml.safe_load((tmp_path / "first.yaml").read_text())["objects"]
    sets = []
    taken = set()
    for o in data["objects"]:
        if "pose" not in o:
            continue
        near = min((r for r in rec if r["name"] not in taken),
                   key=lambda r: np.linalg.norm(np.subtract(r["pose"]["xyz"], o["pose"]["xyz"])))
        taken.add(near["name"])
        sets.append(f"--set={near['name']}.name={o['name']}")
        for k in ("lift", "lift_depth", "fixed") + (("mass",) if o.get("fixed") else ()):
            if k in o:
                sets.append(f"--set={near['name']}.{k}={_flow(o[k])}")
    out = tmp_path / f"{example}.yaml"
    res = run("scene", *base, *sets, "-o", out)
    assert res.exit_code == 0, res.stderr
    assert "a valid problem file" in res.stderr
    return original, out, out.read_text()


@pytest.mark.parametrize("example", list(CASES))
def test_rendered_example_is_recognised(run, tmp_path, example):
    original, out, text = recover(run, tmp_path, example)
    assert run("validate", out).exit_code == 0
    recovered = load(out)
    assert len(recovered.objects) == len(original.objects), "every object found, no others"
    notes = _objects_with_comments(text)
    by_name = recovered.by_name
    for err in compare(original, recovered):
        assert err.recovered == err.original, f"{err.original} was matched to {err.recovered}"
        rec = by_name[err.recovered]
        (_, how), flags = notes[err.recovered]
        want = MATCHES[example][err.original]
        if want:
            assert f"matched {want} " in how, (err.original, how)
            lower = np.zeros(3, bool)
        else:
            assert "no catalog entry" in how, (err.original, how)
            lower = (np.abs(rec.R_WO) > 0.5) @ np.array(flags, bool)
        orig = original.by_name[err.original]
        assert rec.fixed == orig.fixed, err.original
        ext_o = np.abs(orig.R_WO) @ orig.body.extents_m
        ext_r = np.abs(rec.R_WO) @ rec.body.extents_m
        assert np.all(err.extents_m[~lower] <= 0.01), (err.original, ext_r, ext_o)
        assert np.all(ext_r[lower] <= ext_o[lower] + 0.01), (err.original, ext_r, ext_o)
        if lower.any():        # a wall seen from the front: its front face is where it is
            assert err.near_face_m <= 0.02, (err.original, err.near_face_m)
        else:
            assert err.position_m <= 0.02, (err.original, rec.p_WO, orig.p_WO)
        assert err.yaw_deg <= 3.0, (err.original, err.yaw_deg)


def test_the_wall_is_a_lower_bound(run, tmp_path):
    """One camera sees a wall's front only, cut by the image's edges: its thickness, width and
    height are lower bounds and the file says so."""
    _, _, text = recover(run, tmp_path, "stairs_two_step_window")
    (_, flags) = _objects_with_comments(text)["wall"]
    assert flags == [True, True, True]


@pytest.mark.parametrize("example,load_entry",
                         [(e, None) for e in CASES] + [("krang_lever_100kg", False)],
                         ids=list(CASES) + ["krang_lever_100kg-load_fitted"])
def test_recovered_problem_solves_like_the_original(run, tmp_path, solved, example, load_entry):
    """The test that matters: the scene from the scan, with the original goal, gives the same
    design — roles and actions — and (levers) a peak hand force within 10 % of the original's,
    at the same seed. The 100 kg lever twice: its load from a catalog entry and fitted."""
    _, out, _ = recover(run, tmp_path, example, load_entry)
    want = solved(example, seed=0)
    got = solve_file(out, seed=0)
    assert got.status.value == want.status.value == "solved"
    assert got.plan["design"]["roles"] == want.plan["design"]["roles"]
    # The actions say who does what in a structure (stairs: which crate stands on which).
    assert got.plan["design"]["actions"] == want.plan["design"]["actions"]
    if want.plan.get("mechanics"):
        # The planned force: the stroke's peak, which the margin polish minimises (the
        # lift-off force is not what it holds, and moves along the designs of equal peak).
        f_want = want.plan["mechanics"]["stroke"]["peak_hand_force_N"]
        f_got = got.plan["mechanics"]["stroke"]["peak_hand_force_N"]
        # docs/scan.md quotes this line (python -m pytest -q -s tests/test_scan.py -k solves_like)
        case = example + ("" if load_entry is not False else " (load fitted)")
        print(f"\n{case}: roles {got.plan['design']['roles']}, peak hand force original "
              f"{f_want:.1f} N, recovered {f_got:.1f} N ({100 * (f_got / f_want - 1):+.1f} %)")
        assert abs(f_got - f_want) <= 0.10 * f_want, (f_got, f_want)


# --- the shipped scans -------------------------------------------------------------------------

def test_shipped_scans_are_small():
    scans = sorted((ROOT / "examples" / "scans").glob("*.pcd"))
    assert {p.stem for p in scans} == {"lever_a", "lever_b", "stairs_a"}
    for p in scans:
        assert p.stat().st_size < 800_000, p


def test_shipped_lever_scan_solves(run, tmp_path):
    scans = ROOT / "examples" / "scans"
    cat = write_user_catalog(tmp_path / "objects")
    out = tmp_path / "lever.yaml"
    res = run("scene", scans / "lever_a.pcd", scans / "lever_b.pcd", "--robot", "krang",
              "--catalog", cat, "--set", "box_1.mass=50", "--set", "box_1.lift=[-0.225,0,-0.3]",
              "--set", "box_1.lift_depth=0.15", "--goal", "max_hand_force=300", "-o", out,
              "--png", tmp_path / "lever.png")
    assert res.exit_code == 0, res.stderr
    assert (tmp_path / "lever.png").stat().st_size > 10_000
    text = out.read_text()
    assert "overturn: box_1" in text and text.count("from: cinder_block") == 2
    load_ = load(out).by_name["box_1"]
    # The lift point given on the real load's -x face is put on the fitted face (the slot's
    # mouth), not left a millimetre or two off it.
    assert load_.lift_O[0] == pytest.approx(-load_.size[0] / 2, abs=1e-4)
    got = solve_file(out, seed=0)
    assert got.status.value == "solved"
    assert got.plan["design"]["roles"]["load"] == "box_1"


def test_shipped_stairs_scan_solves(run, tmp_path):
    cat = write_user_catalog(tmp_path / "objects")
    out = tmp_path / "stairs.yaml"
    res = run("scene", ROOT / "examples" / "scans" / "stairs_a.pcd", "--domain", "stairs",
              "--catalog", cat, "--set", "box_1.mass=2000", "--goal",
              "reach={height: 0.8, at: {x: 2.0}}", "--goal", "max_rise=0.32",
              "--goal", "min_tread=0.35", "--goal", "min_width=0.4", "-o", out)
    assert res.exit_code == 0, res.stderr
    assert out.read_text().count("matched crate_600x500x300 ") == 3
    assert solve_file(out, seed=0).status.value == "solved"


def test_missing_values_are_listed(run, tmp_path):
    """No mass, no lift for the load: the file is written, and says what it still needs."""
    scans = ROOT / "examples" / "scans"
    out = tmp_path / "lever.yaml"
    res = run("scene", scans / "lever_a.pcd", scans / "lever_b.pcd", "--robot", "krang",
              "-o", out)
    assert res.exit_code == 0
    assert "still needs a value: box_1.mass, box_1.lift" in res.stderr
    assert "#   box_1.lift:" in out.read_text()
    assert run("validate", out).exit_code == 31


def test_same_scan_and_seed_same_file(run):
    scans = ROOT / "examples" / "scans"
    args = ("scene", scans / "stairs_a.pcd", "--domain", "stairs", "--density", "100")
    a, b = run(*args), run(*args)
    assert a.exit_code == 0 and a.stdout == b.stdout
    assert run(*args, "--seed", "3").stdout.count("- {name:") == a.stdout.count("- {name:")


# --- readers -----------------------------------------------------------------------------------

def test_lzf_known_stream():
    # 'abc' as a literal run, then a back-reference of 6 bytes at distance 3 (overlapping).
    assert lzf_decompress(bytes([2]) + b"abc" + bytes([(4 << 5) | 0, 2]), 9) == b"abcabcabc"
    with pytest.raises(ValueError, match="truncated"):
        lzf_decompress(bytes([5]) + b"ab", 6)


def _pcd_header(kind: str, n: int) -> bytes:
    return (f"VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
            f"WIDTH {n}\nHEIGHT 1\nVIEWPOINT 1 2 3 1 0 0 0\nPOINTS {n}\nDATA {kind}\n").encode()


def test_pcd_ascii_binary_and_compressed_agree(tmp_path):
    pts = np.random.default_rng(0).random((50, 3)).astype("<f4")
    rgb = np.arange(50, dtype="<u4")
    rec = np.zeros(50, dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("rgb", "<u4")])
    rec["x"], rec["y"], rec["z"], rec["rgb"] = pts[:, 0], pts[:, 1], pts[:, 2], rgb
    (tmp_path / "b.pcd").write_bytes(_pcd_header("binary", 50) + rec.tobytes())
    text = "\n".join(f"{x!r} {y!r} {z!r} {c}" for (x, y, z), c in zip(pts.tolist(), rgb))
    (tmp_path / "a.pcd").write_bytes(_pcd_header("ascii", 50) + text.encode())
    columns = pts.T.tobytes() + rgb.tobytes()       # compressed PCD: one column per field
    stream = b"".join(bytes([len(c) - 1]) + c for c in
                      (columns[i:i + 32] for i in range(0, len(columns), 32)))
    (tmp_path / "c.pcd").write_bytes(_pcd_header("binary_compressed", 50)
                                     + np.array([len(stream), len(columns)], "<u4").tobytes()
                                     + stream)
    for name in "abc":
        got, X = read_pcd(tmp_path / f"{name}.pcd")
        assert np.allclose(got, pts, atol=1e-7), name
        assert np.allclose(X[:3, 3], [1, 2, 3])


def test_write_pcd_keeps_the_camera_pose(tmp_path):
    X = look_at((1, 2, 1.5), (3, 0, 0))
    pts = np.random.default_rng(1).random((10, 3))
    got, X2 = read_pcd(write_pcd(tmp_path / "s.pcd", pts, X))
    assert np.allclose(got, pts, atol=1e-6) and np.allclose(X2, X, atol=1e-6)


def test_camera_pose_forms():
    X = parse_pose("1,2,3,0.1,-0.2,0.3")
    assert np.allclose(X[:3, 3], [1, 2, 3])
    assert np.allclose(R_to_rpy(X[:3, :3]), [0.1, -0.2, 0.3])
    assert np.allclose(parse_pose("0 0 0 1 0 0 0"), np.eye(4))
    assert np.allclose(rpy_to_R(R_to_rpy(rpy_to_R([0.3, 1.2, -2.0]))), rpy_to_R([0.3, 1.2, -2.0]))
    with pytest.raises(ScanError, match="expected 6 numbers"):
        parse_pose("1,2,3")


def test_csv_and_mesh_scans(run, tmp_path):
    """A world-frame CSV (with a header) and a scene mesh (sampled on its surface) give the
    stairs' crates too."""
    problem = load(EXAMPLES / "stairs_two_step_window.yaml")
    X = look_at((0.8, -0.9, 1.7), (0.8, 1.5, 0.15))
    r = render(problem, X, np.random.default_rng(0), Camera().scaled(0.5))
    pw = r.points_C @ X[:3, :3].T + X[:3, 3]
    csv = tmp_path / "scan.csv"
    csv.write_text("x,y,z\n" + "\n".join(f"{a:.5f},{b:.5f},{c:.5f}" for a, b, c in pw))
    res = run("scene", csv, "--domain", "stairs", "--density", "100")
    assert res.exit_code == 0, res.stderr
    assert _crates(res.stdout) == 3
    meshes, _ = scene_meshes(problem, ground_m=4.0)
    obj = tmp_path / "scene.obj"
    trimesh.util.concatenate(meshes).export(obj)
    res = run("scene", obj, "--domain", "stairs", "--density", "100")
    assert res.exit_code == 0, res.stderr
    assert _crates(res.stdout) == 3


def _crates(text: str) -> int:
    """How many fitted boxes are the stairs' 0.6 x 0.5 x 0.3 m crates, within 1.5 cm (a scan
    with no camera pose has no noise model: a hidden face's edge is not corrected for noise)."""
    sizes = re.findall(r"# box ([\d.]+) x ([\d.]+) x ([\d.]+) m fitted", text)
    return sum(np.allclose(sorted(map(float, s)), [0.3, 0.5, 0.6], atol=0.015) for s in sizes)


def test_prism_is_told_from_a_box(run, tmp_path):
    """The prism-or-log example: the triangular prism is fitted as a prism and matched."""
    problem = load(EXAMPLES / "prism_lever_mesh_log.yaml")
    wedge = problem.by_name["wedge"]
    assert wedge.p_WO is None   # movable objects without a pose are not drawn: give one
    data = yaml.safe_load((EXAMPLES / "prism_lever_mesh_log.yaml").read_text())
    for o in data["objects"]:
        if o["name"] == "wedge":
            o["pose"] = {"xyz": [0.8, 0.6, 0.125]}
    src = tmp_path / "prism.yaml"
    src.write_text(yaml.safe_dump(data))
    problem = load(src)
    X = look_at((-0.5, -0.6, 1.6), (1.0, 0.4, 0.2))
    r = render(problem, X, np.random.default_rng(0), Camera().scaled(0.5))
    scan = write_pcd(tmp_path / "p.pcd", r.points_C, X)
    res = run("scene", scan, "--density", "300")
    assert res.exit_code == 0, res.stderr
    assert "matched triangular_prism (built-in)" in res.stdout
    assert "from: triangular_prism" in res.stdout


# --- bad scans: exit 31, one line, no traceback -------------------------------------------------

def _bad(run, *args) -> str:
    res = run("scene", *args)
    assert res.exit_code == 31, (res.exit_code, res.stdout, res.stderr)
    assert "Traceback" not in res.stderr and len(res.stderr.strip().splitlines()) == 1
    return res.stderr


def test_bad_files(run, tmp_path):
    (tmp_path / "empty.pcd").write_bytes(b"")
    assert "empty file" in _bad(run, tmp_path / "empty.pcd")
    assert "file not found" in _bad(run, tmp_path / "none.ply")
    (tmp_path / "junk.ply").write_bytes(b"\x00\x01garbage" * 10)
    assert "cannot read .ply file" in _bad(run, tmp_path / "junk.ply")
    (tmp_path / "scan.abc").write_text("1 2 3\n")
    assert "unknown scan format '.abc'" in _bad(run, tmp_path / "scan.abc")
    (tmp_path / "h.pcd").write_text("VERSION 0.7\nFIELDS x y\n")
    assert "h.pcd:2: PCD header has no DATA line" in _bad(run, tmp_path / "h.pcd")
    (tmp_path / "t.xyz").write_text("0 0 0\n1 1 1\n1 x 2\n")
    assert "t.xyz:3: expected numbers x y z" in _bad(run, tmp_path / "t.xyz")
    assert "no object named 'bxo_1'" in _bad(run, ROOT / "examples" / "scans" / "stairs_a.pcd",
                                               "--set", "bxo_1.mass=3")


def test_millimetres_are_named(run, tmp_path):
    pts, X = read_pcd(ROOT / "examples" / "scans" / "stairs_a.pcd")
    mm = write_pcd(tmp_path / "mm.pcd", pts * 1000)      # and no pose: a world-frame scan
    assert "look like millimetres" in _bad(run, mm)


def test_no_ground_plane(run, tmp_path):
    rng = np.random.default_rng(0)
    wall = np.column_stack([np.full(5000, 2.0), rng.uniform(-1, 1, 5000), rng.uniform(0, 2, 5000)])
    (tmp_path / "wall.xyz").write_text("\n".join(" ".join(map(str, p)) for p in wall))
    assert "no ground plane" in _bad(run, tmp_path / "wall.xyz")


def test_touching_objects_are_reported_with_their_fit(run, tmp_path):
    """Two crates touching in an L: one cluster that no single shape fits."""
    data = {"smplan": 1, "domain": "stairs",
            "goal": {"reach": {"height": 0.8, "at": {"x": 2}}, "max_rise": 0.3,
                     "min_tread": 0.3, "min_width": 0.3},
            "objects": [{"name": "a", "shape": "box", "size": [0.6, 0.3, 0.3], "mass": 5,
                         "pose": {"xyz": [1.0, 0.0, 0.15]}},
                        {"name": "b", "shape": "box", "size": [0.3, 0.6, 0.3], "mass": 5,
                         "pose": {"xyz": [0.85, 0.45, 0.15]}}]}
    src = tmp_path / "l.yaml"
    src.write_text(yaml.safe_dump(data))
    X = look_at((-0.6, -0.8, 1.7), (1.0, 0.3, 0.1))
    r = render(load(src), X, np.random.default_rng(0), Camera().scaled(0.5))
    msg = _bad(run, write_pcd(tmp_path / "l.pcd", r.points_C, X))
    assert "is not one object" in msg and "Its fit: box" in msg
