"""Bad input: one clear line naming file, line and key; exit 31; never a traceback."""
import pytest
import trimesh
import yaml

from conftest import EXAMPLES

GOOD = (EXAMPLES / "krang_lever_50kg.yaml").read_text()
STAIRS = (EXAMPLES / "stairs_two_step_window.yaml").read_text()
REACH = "reach: {height: 0.8, at: {x: 2.0}}"


def _write(tmp_path, text, name="p.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


CASES = [
    ("unknown key", GOOD.replace("seed: 0", "sede: 0"), r"p\.yaml:\d+: sede: unknown key 'sede' \(did you mean 'seed'\?\)"),
    ("wrong type", GOOD.replace("mass: 50", "mass: heavy"), r"p\.yaml:\d+: objects\[0\]\.mass: expected a number"),
    ("zero mass", GOOD.replace("mass: 50", "mass: 0"), r"objects\[0\]\.mass: must be > 0, got 0"),
    ("negative size", GOOD.replace("size: [0.45, 0.5, 0.8]", "size: [0.45, -0.5, 0.8]"),
     r"objects\[0\]\.size\[1\]: must be > 0"),
    ("unknown from", GOOD.replace("from: cinder_block, pose: {xyz: [0.5", "from: cinderblock, pose: {xyz: [0.5"),
     r"objects\[1\]\.from: unknown catalog object 'cinderblock' \(did you mean 'cinder_block'\?\)"),
    ("missing mesh", GOOD.replace("{name: block2, from: cinder_block,", "{name: block2, shape: mesh, file: nope.stl, mass: 3,"),
     r"objects\[2\]\.file: mesh file not found: nope\.stl"),
    ("fixed without pose", GOOD.replace("    pose: {xyz: [2.0, 0.0, 0.4], rpy: [0, 0, 0]}\n", ""),
     r"objects\[0\]: fixed object 'load' needs a pose"),
    ("duplicate names", GOOD.replace("name: block2", "name: block1"), r"objects\[2\]\.name: duplicate object name 'block1'"),
    ("goal names missing object", GOOD.replace("overturn: load", "overturn: lode"),
     r"goal\.overturn: no object named 'lode' \(did you mean 'load'\?\)"),
    ("unknown domain", GOOD.replace("domain: lever", "domain: levr"), r"domain: unknown domain 'levr' \(did you mean 'lever'\?\)"),
    ("unknown robot", GOOD.replace("robot: krang", "robot: krung"), r"robot: unknown robot 'krung' \(did you mean 'krang'\?\)"),
    ("control character in a value", GOOD.replace("domain: lever", 'domain: "lev\\r\\u2028er"'),
     r"domain: unknown domain 'lev\\r\\u2028er'"),
    ("broken yaml", GOOD.replace("goal:\n", "goal: [\n"), r"p\.yaml:\d+: broken YAML"),
    ("no lift point", GOOD.replace("    lift: [-0.225, 0.0, -0.3]\n    lift_depth: 0.15\n", ""), r"objects\.load: object 'load' needs a 'lift' point"),
    ("lift outside the load", GOOD.replace("lift: [-0.225, 0.0, -0.3]", "lift: [-0.5, 0.0, -0.3]"), r"objects\[0\]\.lift: lift point"),
    ("slot without lift", GOOD.replace("    lift: [-0.225, 0.0, -0.3]\n", ""), r"objects\[0\]\.lift_depth: 'lift_depth' needs a 'lift' point"),
    ("negative slot", GOOD.replace("lift_depth: 0.15", "lift_depth: -0.1"), r"objects\[0\]\.lift_depth: must be >= 0"),
    ("slot through the load", GOOD.replace("lift_depth: 0.15", "lift_depth: 0.6"), r"objects\[0\]\.lift_depth: lift_depth 0\.6 m cuts through the load"),
    # Outside the ranges the engine is accurate in: exit 31 with the range, never a search.
    ("huge size", GOOD.replace("size: [2.5, 0.089, 0.038]", "size: [1.0e+308, 0.089, 0.038]"),
     r"objects\[4\]\.size\[0\]: must be within \[0.001, 100\] m"),
    ("tiny size", GOOD.replace("size: [2.5, 0.089, 0.038]", "size: [2.5, 0.089, 1.0e-6]"),
     r"objects\[4\]\.size\[2\]: must be within \[0.001, 100\] m"),
    ("far position", GOOD.replace("xyz: [2.0, 0.0, 0.4]", "xyz: [1.0e+12, 0.0, 0.4]"),
     r"objects\[0\]\.pose\.xyz\[0\]: must be within \[-10000, 10000\] m"),
    ("huge mass", GOOD.replace("mass: 50", "mass: 1.0e+30"), r"objects\[0\]\.mass: must be within"),
    ("endless restarts", GOOD.replace("seed: 0", "seed: 0\nsolver: {restarts: 1000000000}"),
     r"solver\.restarts: must be within \[1, 10000\]"),
    ("huge friction", GOOD.replace("friction: 0.6", "friction: 1.0e+9"), r"world\.friction: must be within"),
    ("huge force limit", GOOD.replace("max_hand_force: 300", "max_hand_force: 1.0e+300"),
     r"goal\.max_hand_force: must be within"),
    ("slot at the floor", GOOD.replace("lift: [-0.225, 0.0, -0.3]", "lift: [-0.225, 0.0, -0.4]"), r"objects\[0\]\.lift_depth: a slot's ceiling"),
    # A turned reach (its at.y and facing) is checked like every other number.
    ("facing not a number", STAIRS.replace(REACH, "reach: {height: 0.8, at: {x: 2.0}, facing: north}"),
     r"p\.yaml:\d+: goal\.reach\.facing: expected a number, got a string 'north'"),
    ("facing not finite", STAIRS.replace(REACH, "reach: {height: 0.8, at: {x: 2.0}, facing: .nan}"),
     r"goal\.reach\.facing: must be finite"),
    ("facing out of range", STAIRS.replace(REACH, "reach: {height: 0.8, at: {x: 2.0}, facing: 1.0e+9}"),
     r"goal\.reach\.facing: must be within \[-1000, 1000\] rad"),
    ("facing misspelt", STAIRS.replace(REACH, "reach: {height: 0.8, at: {x: 2.0}, facng: 0.5}"),
     r"goal\.reach\.facng: unknown key 'facng' \(did you mean 'facing'\?\)"),
    ("reach point far off", STAIRS.replace(REACH, "reach: {height: 0.8, at: {x: 2.0, y: 1.0e+12}, facing: 0.5}"),
     r"goal\.reach\.at\.y: must be within \[-10000, 10000\] m"),
    ("reach point with a height", STAIRS.replace(REACH, "reach: {height: 0.8, at: {x: 2.0, z: 0.8}}"),
     r"goal\.reach\.at\.z: unknown key 'z'"),
    # The lever's tolerance box.
    ("negative tolerance", GOOD.replace("goal:\n", "tolerance: {position: -0.01}\ngoal:\n"),
     r"p\.yaml:\d+: tolerance\.position: must be >= 0"),
    ("tolerance past its range", GOOD.replace("goal:\n", "tolerance: {yaw: 2.0}\ngoal:\n"),
     r"tolerance\.yaw: must be within \[0, 0\.5\] rad"),
    ("friction range reversed", GOOD.replace("goal:\n", "tolerance: {friction: [0.7, 0.5]}\ngoal:\n"),
     r"tolerance\.friction: a range \[low, high\]: 0\.5 is below 0\.7"),
    ("friction range of one", GOOD.replace("goal:\n", "tolerance: {friction: [0.7]}\ngoal:\n"),
     r"tolerance\.friction: expected a list of 2 numbers"),
    ("tolerance misspelt", GOOD.replace("goal:\n", "tolerance: {postion: 0.01}\ngoal:\n"),
     r"tolerance\.postion: unknown key 'postion' \(did you mean 'position'\?\)"),
    ("tolerance without a robot's placement",
     GOOD.replace("robot: krang", "robot: pedestal_arm").replace("goal:\n", "tolerance: {yaw: 0.02}\ngoal:\n"),
     r"tolerance: give 'position': the robot has no 'placement' to take it from"),
    ("tolerance on stairs", STAIRS.replace("goal:\n", "tolerance: {position: 0.01, yaw: 0.01}\ngoal:\n"),
     r"tolerance: a tolerance box applies to lever designs"),
]


@pytest.mark.parametrize("name,text,pattern", CASES, ids=[c[0] for c in CASES])
@pytest.mark.parametrize("command", ["solve", "validate"])
def test_bad_problem(tmp_path, run, name, text, pattern, command):
    import re
    res = run(command, _write(tmp_path, text))
    assert res.exit_code == 31
    assert re.search(pattern, res.stderr), res.stderr
    assert "Traceback" not in res.stderr + res.stdout
    assert len(res.stderr.strip().splitlines()) == 1


def test_binary_file(tmp_path, run):
    p = tmp_path / "p.yaml"
    p.write_bytes(b"\x7fELF\x00\x00\x01binary")
    res = run("solve", p)
    assert res.exit_code == 31 and "p.yaml: binary file" in res.stderr


def test_a_bad_character_after_wide_ones_is_on_its_line(tmp_path, run):
    """A character YAML forbids, after text of two-byte ones, is reported on its line
    (libyaml counts where it is in UTF-8 bytes, the Python loader in characters)."""
    res = run("validate", _write(tmp_path, "name: \u00e9" * 40 + "\nb: 1\nc: \"\x01\"\n"))
    assert res.exit_code == 31 and "p.yaml:3: broken YAML: character #x0001" in res.stderr


@pytest.mark.parametrize("text,message", [
    ("a: &x 1\nb: *y\n", "p.yaml:2: broken YAML: found undefined alias 'y'"),
    ("a: 1\n\tb: 2\n", "p.yaml:2: broken YAML: found character '\\t' that cannot start any token"),
])
def test_broken_yaml_says_what_is_wrong(tmp_path, run, text, message):
    """A broken file's message is the Python loader's, which names what libyaml's leaves
    out (the alias, the character)."""
    res = run("validate", _write(tmp_path, text))
    assert res.exit_code == 31 and message in res.stderr, res.stderr


@pytest.mark.skipif(not getattr(yaml, "__with_libyaml__", False),
                    reason="PyYAML built without libyaml: one loader only")
def test_libyaml_reads_every_shipped_file_as_the_python_loader_does(monkeypatch):
    """The C composer (the default where PyYAML has libyaml) and the pure-Python one give the
    same data and the same line for every key, on every YAML file the project ships."""
    from conftest import ROOT
    from planner.core import yamlio
    files = sorted(p for d in ("planner", "domains", "objects", "examples", "benchmarks")
                   for p in (ROOT / d).rglob("*.yaml"))
    assert len(files) > 20 and yamlio._COMPOSER is yaml.CSafeLoader
    for f in files:
        data, marks = yamlio.load_yaml(f)
        with monkeypatch.context() as m:
            m.setattr(yamlio, "_COMPOSER", yaml.SafeLoader)
            data_py, marks_py = yamlio.load_yaml(f)
        assert data == data_py and marks._lines == marks_py._lines, f


def test_missing_file(tmp_path, run):
    res = run("solve", tmp_path / "absent.yaml")
    assert res.exit_code == 31 and "absent.yaml: file not found" in res.stderr


def test_error_line_numbers_point_at_the_key(tmp_path, run):
    text = GOOD.replace("mass: 50", "mass: -1")
    line = next(i for i, l in enumerate(text.splitlines(), 1) if "mass: -1" in l)
    res = run("validate", _write(tmp_path, text))
    assert f"p.yaml:{line}: objects[0].mass" in res.stderr


def test_bad_domain_file(tmp_path, run):
    from conftest import ROOT
    text = (ROOT / "domains" / "lever.yaml").read_text().replace("com_over_face:", "com_over_fase:")
    d = _write(tmp_path, text, "mydomain.yaml")
    res = run("validate", d)
    assert res.exit_code == 31
    assert "unknown constraint template 'com_over_fase' (did you mean 'com_over_face'?)" in res.stderr
    prob = _write(tmp_path, GOOD.replace("domain: lever", "domain: mydomain.yaml"))
    assert run("solve", prob).exit_code == 31


def test_bad_plan_file(tmp_path, run):
    p = _write(tmp_path, '{"format": "smplan/plan@1"}', "plan.json")
    res = run("check", p)
    assert res.exit_code == 31 and "does not match smplan/plan@1" in res.stderr
    q = _write(tmp_path, "{not json", "bad.json")
    assert run("validate", q).exit_code == 31


def test_robot_without_kinematics_is_bad_input(tmp_path, run):
    robot = tmp_path / "band.yaml"
    robot.write_text("smplan_robot: 1\nmax_hand_force: 300\n"
                     "reach_band: {min_height: 0.4, max_height: 1.2}\n")
    for command in ("solve", "validate"):
        res = run(command, _write(tmp_path, GOOD.replace("robot: krang", "robot: band.yaml")))
        assert res.exit_code == 31 and "robot 'band' has no kinematics" in res.stderr
        res = run(command, _write(tmp_path, GOOD.replace("robot: krang\n", "")))
        assert res.exit_code == 31 and "names no robot" in res.stderr


def test_mesh_outside_the_size_range(tmp_path, run):
    trimesh.creation.box([500.0, 1.0, 1.0]).export(tmp_path / "big.stl")
    text = GOOD.replace("{name: block2, from: cinder_block,", "{name: block2, shape: mesh, file: big.stl, mass: 3,")
    res = run("validate", _write(tmp_path, text))
    assert res.exit_code == 31
    assert "objects[2].file: the mesh's extent must be within [0.001, 100] m" in res.stderr
