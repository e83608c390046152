"""smplan scene's options on a small rendered yard (a box, a cinder block, a standing barrel and
a lying log): the cylinder fit, objects left out, ``--fixed``, the lever's ``--goal overturn``,
dotted ``--goal`` keys, ``--camera`` on the command line, and PLY and STL scans.

One 320 x 240 render (trimesh ray casting, the Kinect-like noise of ``planner/scan/render.py``)
serves every test; each `smplan scene` run on it takes ~0.3 s.
"""
import numpy as np
import pytest
import trimesh
import yaml

from conftest import ROOT
from planner.api import load
from planner.scan.cloud import ScanError, read_pcd, write_pcd
from planner.scan.pose import R_to_quat, R_to_rpy, look_at, rpy_to_R, transform
from planner.scan.render import Camera, render, scene_meshes
from planner.scan.writer import parse_assignments

LOG_YAW = 0.3
YARD = {
    "smplan": 1, "domain": "lever", "robot": "krang",
    "goal": {"overturn": "load", "max_hand_force": 300},
    "objects": [
        # 0.096 m^3, no side of 1 m: not fixed for its size; no catalog entry.
        {"name": "load", "shape": "box", "size": [0.4, 0.4, 0.6], "mass": 30, "fixed": True,
         "pose": {"xyz": [2.0, 0.0, 0.3]}, "lift": [-0.2, 0.0, -0.2]},
        {"name": "block", "from": "cinder_block", "pose": {"xyz": [1.3, 0.45, 0.1]}},
        {"name": "barrel", "shape": "cylinder", "size": [0.4, 0.5], "mass": 20,
         "pose": {"xyz": [1.4, -0.6, 0.25]}},
        # Lying: its axis (z_O) horizontal, at LOG_YAW from the world's x.
        {"name": "log", "shape": "cylinder", "size": [0.3, 1.2], "mass": 20,
         "pose": {"xyz": [2.4, -0.9, 0.15], "rpy": [0.0, np.pi / 2, LOG_YAW]}},
    ]}
EYE, TARGET = (0.0, -0.2, 1.7), (1.7, -0.3, 0.2)


@pytest.fixture(scope="module")
def yard(tmp_path_factory):
    """(the yard's problem, its scan as a PCD with the camera pose, X_WC, the points in the
    camera's optical frame, a folder for the tests' files)."""
    folder = tmp_path_factory.mktemp("yard")
    src = folder / "yard_problem.yaml"
    data = yaml.safe_load(yaml.safe_dump(YARD))      # plain floats for the file
    src.write_text(yaml.safe_dump(data))
    problem = load(src)
    X = look_at(EYE, TARGET)
    r = render(problem, X, np.random.default_rng(0), Camera().scaled(0.5))
    return problem, write_pcd(folder / "yard.pcd", r.points_C, X), X, r.points_C, folder


def _objects(text: str) -> list[dict]:
    return yaml.safe_load(text)["objects"] or []


def _nearest(objects: list[dict], xyz) -> dict:
    return min(objects, key=lambda o: np.linalg.norm(np.subtract(o["pose"]["xyz"], xyz)))


def _comments_of(text: str, name: str) -> list[str]:
    """The two comment lines above an object's entry."""
    lines = text.splitlines()
    k = next(i for i, s in enumerate(lines) if s.startswith(f"  - {{name: {name},"))
    return [s[4:] for s in lines[k - 2:k]]


# --- the cylinder fit ------------------------------------------------------------------------

def test_cylinders_standing_and_lying_are_fitted(run, yard):
    """A standing barrel and a lying log come out as cylinders (not boxes) of the right size,
    place and axis; the comment says the box was tried and fitted worse."""
    _, scan, _, _, _ = yard
    res = run("scene", scan, "--density", "300")
    assert res.exit_code == 0, res.stderr
    objs = _objects(res.stdout)
    assert len(objs) == 4 and sum(o.get("shape") == "cylinder" for o in objs) == 2
    for name, want_size, xyz, axis in (
            ("barrel", [0.4, 0.5], [1.4, -0.6, 0.25], [0.0, 0.0, 1.0]),
            ("log", [0.3, 1.2], [2.4, -0.9, 0.15], [np.cos(LOG_YAW), np.sin(LOG_YAW), 0.0])):
        o = _nearest(objs, xyz)
        assert o["shape"] == "cylinder", (name, o)
        assert np.allclose(o["size"], want_size, atol=0.01), (name, o["size"])
        assert np.linalg.norm(np.subtract(o["pose"]["xyz"], xyz)) <= 0.02, (name, o["pose"])
        z_O = rpy_to_R(o["pose"]["rpy"])[:, 2]
        assert abs(z_O @ axis) >= np.cos(np.radians(3.0)), (name, z_O, axis)
        # The mass is the density times the fitted cylinder's volume.
        d, h = o["size"]
        assert o["mass"] == pytest.approx(300 * np.pi * d * d / 4 * h, rel=1e-3)
        how, what = _comments_of(res.stdout, o["name"])
        assert how.startswith("cylinder ") and "(tried: box " in how, how
        box_mm = float(how.split("(tried: box ")[1].split(" mm")[0])
        rms_mm = float(how.split("RMS ")[1].split(" mm")[0])
        assert rms_mm < 0.7 * box_mm, how
        assert "no catalog entry" in what and "movable" in what
    # The box and the cinder block stay boxes.
    assert _nearest(objs, [2.0, 0.0, 0.3])["shape"] == "box"
    assert _nearest(objs, [1.3, 0.45, 0.1])["from"] == "cinder_block"


# --- left out, --fixed -----------------------------------------------------------------------

def test_unknown_objects_without_a_mass_are_left_out_with_a_warning(run, yard):
    _, scan, _, _, _ = yard
    res = run("scene", scan)
    assert res.exit_code == 0, res.stderr
    names = [o["name"] for o in _objects(res.stdout)]
    assert names == ["cinder_block_1"]
    warnings = [s for s in res.stderr.splitlines() if s.strip().startswith("warning:")]
    assert len(warnings) == 3, res.stderr
    assert all("matches no catalog entry" in w and w.endswith("left out") for w in warnings)
    assert {w.split("warning: ")[1].split(" (")[0] for w in warnings} == \
        {"box_1", "cylinder_1", "cylinder_2"}
    # The file keeps them as comments, with their fits.
    assert sum(s.startswith("  # ") and s.endswith("left out")
               for s in res.stdout.splitlines()) == 3
    assert "  # box_1 (box 0.40" in res.stdout
    # A mass given for one keeps it (the names do not change: they were counted).
    res = run("scene", scan, "--set", "cylinder_2.mass=12")
    assert res.exit_code == 0, res.stderr
    objs = {o["name"]: o for o in _objects(res.stdout)}
    assert set(objs) == {"cinder_block_1", "cylinder_2"}
    assert objs["cylinder_2"]["mass"] == 12 and objs["cylinder_2"]["size"][1] > 1.1
    assert res.stderr.count("warning:") == 2


def test_fixed_names_an_object_that_cannot_move(run, yard):
    _, scan, _, _, _ = yard
    plain = _objects(run("scene", scan, "--density", "300").stdout)
    assert not any(o.get("fixed") for o in plain), "nothing in the yard is too big to move"
    res = run("scene", scan, "--density", "300", "--fixed", "cylinder_1",
              "--fixed", "cinder_block_1")
    assert res.exit_code == 0, res.stderr
    objs = {o["name"]: o for o in _objects(res.stdout)}
    assert {n for n, o in objs.items() if o.get("fixed")} == {"cylinder_1", "cinder_block_1"}
    # The same objects, sizes and poses otherwise.
    assert [(o["name"], o["pose"]) for o in plain] == [(o["name"], o["pose"]) for o in
                                                      objs.values()]
    assert "fixed: as given" in _comments_of(res.stdout, "cylinder_1")[1]
    assert objs["cinder_block_1"]["from"] == "cinder_block"
    # A fixed object with no catalog entry and no density is kept; its mass is asked for.
    res = run("scene", scan, "--fixed", "box_1")
    assert res.exit_code == 0, res.stderr
    objs = {o["name"]: o for o in _objects(res.stdout)}
    assert objs["box_1"]["fixed"] is True and "mass" not in objs["box_1"]
    assert "still needs a value: box_1.mass" in res.stderr
    # A name that is not there is an error, not ignored.
    res = run("scene", scan, "--fixed", "cylindr_1")
    assert res.exit_code == 31
    assert "--fixed: no object named 'cylindr_1'" in res.stderr
    assert "did you mean 'cylinder_1'?" in res.stderr


# --- the lever's load: --goal overturn=NAME ---------------------------------------------------

LIFT = ("--set", "box_1.mass=30", "--set", "box_1.lift=[-0.2,0,-0.2]")


def test_the_load_to_overturn_is_fixed(run, yard):
    """The lever domain's load stands until the lever tips it: a fixed object. A load too small
    to be fixed for its size is made fixed by naming it in --goal overturn, whether by its
    scan name or its new one, with or without a density."""
    _, scan, _, _, folder = yard
    for extra, goal in ((("--density", "300"), "box_1"), ((), "load")):
        out = folder / f"lever_{goal}.yaml"
        res = run("scene", scan, "--robot", "krang", *extra, *LIFT, "--set", "box_1.name=load",
                  "--goal", f"overturn={goal}", "-o", out)
        assert res.exit_code == 0, res.stderr
        assert "a valid problem file" in res.stderr
        problem = load(out)
        assert problem.goal["overturn"] == "load"
        assert problem.by_name["load"].fixed
        assert problem.by_name["load"].mass_kg == 30
        assert [o.name for o in problem.objects if o.fixed] == ["load"]
        assert "fixed: as given" in _comments_of(out.read_text(), "load")[1]
        assert run("validate", out).exit_code == 0


def test_the_load_to_overturn_must_be_there_and_fixed(run, yard):
    _, scan, _, _, _ = yard
    res = run("scene", scan, "--robot", "krang", *LIFT, "--goal", "overturn=bx_1")
    assert res.exit_code == 31
    assert "'overturn=bx_1': no object named 'bx_1'" in res.stderr
    assert "did you mean 'box_1'?" in res.stderr
    res = run("scene", scan, "--robot", "krang", *LIFT, "--goal", "overturn=box_1",
              "--set", "box_1.fixed=false")
    assert res.exit_code == 31 and "is a fixed object" in res.stderr
    # Another domain's goal leaves fixedness alone: the stairs have no load.
    res = run("scene", scan, "--domain", "stairs", "--density", "300",
              "--goal", "reach.height=0.6", "--goal", "reach.at.x=1.0", "--goal", "max_rise=0.3")
    assert res.exit_code == 0, res.stderr
    assert not any(o.get("fixed") for o in _objects(res.stdout))


# --- dotted --goal keys ----------------------------------------------------------------------

def test_parse_assignments_nests_dotted_keys():
    got = parse_assignments(["a.b.c=1", "a.b.d=[1, 2]", "a={e: x}", "f=0.5"], "--goal")
    assert got == {"a": {"b": {"c": 1, "d": [1, 2]}, "e": "x"}, "f": 0.5}
    with pytest.raises(ScanError, match="'a' already has a value"):
        parse_assignments(["a=3", "a.b=1"], "--goal")
    with pytest.raises(ScanError, match="expected KEY=VALUE"):
        parse_assignments(["reach"], "--goal")


def test_dotted_goal_keys_on_the_command_line(run, tmp_path):
    scan = ROOT / "examples" / "scans" / "stairs_a.pcd"
    base = ("scene", scan, "--domain", "stairs", "--density", "110",
            "--set", "box_1.mass=2000", "--goal", "max_rise=0.32", "--goal", "min_tread=0.35",
            "--goal", "min_width=0.4")
    want = {"height": 0.8, "at": {"x": 2.0}}
    for goals in (("reach.height=0.8", "reach.at.x=2.0"),
                  ("reach={height: 0.8}", "reach.at.x=2.0"),
                  ("reach.at.x=2.0", "reach.height=0.8")):
        out = tmp_path / "stairs.yaml"
        res = run(*base, *[a for g in goals for a in ("--goal", g)], "-o", out)
        assert res.exit_code == 0, (goals, res.stderr)
        assert "a valid problem file" in res.stderr
        assert load(out).goal["reach"] == want, goals
    # A turned reach: its point's y and its facing nest the same way.
    out = tmp_path / "turned.yaml"
    res = run(*base, "--goal", "reach.height=0.8", "--goal", "reach.at.x=2.0",
              "--goal", "reach.at.y=0.5", "--goal", "reach.facing=0.3", "-o", out)
    assert res.exit_code == 0, res.stderr
    assert load(out).goal["reach"] == {"height": 0.8, "at": {"x": 2.0, "y": 0.5}, "facing": 0.3}
    res = run(*base, "--goal", "reach=0.8", "--goal", "reach.at.x=2.0")
    assert res.exit_code == 31 and "'reach' already has a value" in res.stderr
    # Half a reach: the loader says which half is missing.
    res = run(*base, "--goal", "reach.at.x=2.0")
    assert res.exit_code == 31 and "goal.reach: missing required key 'height'" in res.stderr
    # No max_rise, which the stairs domain requires: the file is written and says so.
    res = run(*base[:-6], "--goal", "reach.at.x=2.0", "--goal", "reach.height=0.8",
              "-o", tmp_path / "no_rise.yaml")
    assert res.exit_code == 0, res.stderr
    assert "still needs a value: goal.max_rise" in res.stderr
    assert "#   goal.max_rise: " in (tmp_path / "no_rise.yaml").read_text()


# --- --camera on the command line -------------------------------------------------------------

def _poses(objs: list[dict]) -> np.ndarray:
    """Each object's centre and yaw (a standing cylinder's is arbitrary: 0), and its size (a
    catalog match's: 0)."""
    def yaw(o):
        standing = o.get("shape") == "cylinder" and abs(o["pose"]["rpy"][0]) < 0.1
        return 0.0 if standing else o["pose"]["rpy"][2]
    return np.array([[*o["pose"]["xyz"], yaw(o), *(o.get("size") or [0, 0])[:2]]
                     for o in objs])


def test_camera_pose_from_the_command_line(run, yard):
    """A scan in the camera's frame with no pose in the file, its pose given with --camera (as
    x,y,z,qw,qx,qy,qz or x,y,z,roll,pitch,yaw), gives the scene the PCD's VIEWPOINT gives;
    --camera overrides a VIEWPOINT; without any pose there is no level ground."""
    _, scan, X, pts_C, folder = yard
    want = _objects(run("scene", scan, "--density", "300").stdout)
    bare = write_pcd(folder / "bare.pcd", pts_C)                  # VIEWPOINT identity
    wrong = write_pcd(folder / "wrong.pcd", pts_C, look_at((3, 3, 1), (0, 0, 0)))
    q = R_to_quat(X[:3, :3])
    rpy = R_to_rpy(X[:3, :3])
    forms = {"quaternion": ",".join(f"{float(v)!r}" for v in (*X[:3, 3], *q)),
             "rpy": ",".join(f"{float(v)!r}" for v in (*X[:3, 3], *rpy))}
    for form, text in forms.items():
        for src in (bare, wrong):
            res = run("scene", src, "--camera", text, "--density", "300")
            assert res.exit_code == 0, (form, src.name, res.stderr)
            got = _objects(res.stdout)
            assert [o["name"] for o in got] == [o["name"] for o in want], (form, src.name)
            assert np.allclose(_poses(got), _poses(want), atol=1e-3), (form, src.name)
    res = run("scene", bare, "--density", "300")
    assert res.exit_code == 31 and "no ground plane" in res.stderr and "--camera" in res.stderr
    # The camera frame's points, moved by a wrong pose, are not the scene.
    res = run("scene", wrong, "--density", "300")
    assert res.exit_code == 31 or not np.allclose(_poses(_objects(res.stdout)),
                                                  _poses(want), atol=0.05)
    # One pose per scan.
    res = run("scene", bare, scan, "--camera", forms["rpy"])
    assert res.exit_code == 2 and "give one --camera per scan (2)" in res.stderr
    res = run("scene", bare, "--camera", "1,2,3")
    assert res.exit_code == 31 and "expected 6 numbers" in res.stderr


# --- PLY and STL scans ------------------------------------------------------------------------

def _sizes(objs: list[dict]) -> list[list[float]]:
    return [sorted(o["size"]) for o in objs if "size" in o]


@pytest.mark.parametrize("encoding", ["binary", "ascii"])
def test_ply_point_cloud(run, yard, encoding):
    """A PLY of vertices only (a point cloud, as a depth camera's driver writes one), in the
    world frame, and the same in the camera's frame with --camera: the yard's four objects."""
    _, scan, X, pts_C, folder = yard
    world = folder / f"world_{encoding}.ply"
    world.write_bytes(trimesh.PointCloud(transform(X, pts_C)).export(file_type="ply",
                                                                     encoding=encoding))
    camera = folder / f"camera_{encoding}.ply"
    camera.write_bytes(trimesh.PointCloud(pts_C).export(file_type="ply", encoding=encoding))
    assert isinstance(trimesh.load(world), trimesh.PointCloud)       # not a mesh: not sampled
    n = len(read_pcd(scan)[0])
    pose = ",".join(f"{float(v)!r}" for v in (*X[:3, 3], *R_to_quat(X[:3, :3])))
    for args in ((world,), (camera, "--camera", pose)):
        res = run("scene", *args, "--density", "300")
        assert res.exit_code == 0, res.stderr
        assert f"{n:,} points" in res.stderr                          # every point, as read
        objs = _objects(res.stdout)
        assert len(objs) == 4, res.stdout
        assert _nearest(objs, [1.3, 0.45, 0.1]).get("from") == "cinder_block"
        assert sorted(o.get("shape", "box") for o in objs) == ["box", "box", "cylinder",
                                                             "cylinder"]
        box = _nearest(objs, [2.0, 0.0, 0.3])
        # No camera pose (the world-frame PLY): no noise model, hidden edges 1-1.5 cm worse.
        assert np.allclose(sorted(box["size"]), [0.4, 0.4, 0.6], atol=0.015), box
        assert np.linalg.norm(np.subtract(box["pose"]["xyz"], [2.0, 0.0, 0.3])) <= 0.02


def test_stl_mesh_scan(run, yard):
    """A scene mesh as STL is sampled on its surface: the yard's objects, cylinders included."""
    problem, _, _, _, folder = yard
    meshes, _ = scene_meshes(problem, ground_m=5.0)
    stl = folder / "yard.stl"
    trimesh.util.concatenate(meshes).export(stl)
    res = run("scene", stl, "--density", "300")
    assert res.exit_code == 0, res.stderr
    objs = _objects(res.stdout)
    assert len(objs) == 4, res.stdout
    assert _nearest(objs, [1.3, 0.45, 0.1]).get("from") == "cinder_block"
    for xyz, shape, size in (([2.0, 0.0, 0.3], "box", [0.4, 0.4, 0.6]),
                             ([1.4, -0.6, 0.25], "cylinder", [0.4, 0.5]),
                             ([2.4, -0.9, 0.15], "cylinder", [0.3, 1.2])):
        o = _nearest(objs, xyz)
        assert o["shape"] == shape, (xyz, o)
        got = sorted(o["size"]) if shape == "box" else o["size"]
        assert np.allclose(got, size, atol=0.015), (xyz, o["size"])
        assert np.linalg.norm(np.subtract(o["pose"]["xyz"], xyz)) <= 0.02, (xyz, o["pose"])
