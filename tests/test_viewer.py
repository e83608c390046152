"""The viewer (planner/viewer): the scene description of each domain's example plan checked
against the plan's own numbers, the glTF round trip, the self-contained page, the local server,
and the page in a real headless Chromium (Debian's package, driven by Playwright) — scene graph,
pixels, the stroke slider.

Set SMPLAN_VIEWER_SCREENSHOTS=docs to have the browser test write the README's screenshot.
"""
import io
import json
import os
import re
import shutil
import threading
import urllib.error
import urllib.request
import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh

from conftest import EXAMPLES
from planner.checks.scene import Scene
from planner.core.geometry import quat_to_R
from planner.output.plan_file import dumps
from planner.robots import robot_config
from planner.robots.kinematics import frames
from planner.viewer.glb import Y_UP
from planner.viewer.page import MODULES, STATIC, page_html
from planner.viewer.poses import from_pose7
from planner.viewer.scene import describe
from planner.viewer.server import serve

# One example per domain: the structures solve in well under a second, the lever in a few.
EXAMPLE_OF = {"lever": "krang_lever_50kg", "stairs": "stairs_two_step_window",
              "ramp": "ramp_raised_window", "bridge": "bridge_gap"}
# Upper bounds for the browser to reach a state (ms): generous, never a timing assertion.
BROWSER_WAIT_MS = 120_000


@pytest.fixture(scope="module")
def plans(tmp_path_factory, solved_plan):
    """domain -> (plan dict, path of its JSON file), solved once for the run."""
    folder = tmp_path_factory.mktemp("plans")
    out = {}
    for kind, name in EXAMPLE_OF.items():
        plan = solved_plan(name)
        assert plan["status"] == "solved", name
        path = folder / f"{name}.json"
        path.write_text(dumps(plan))
        out[kind] = (json.loads(path.read_text()), path)
    return out


@pytest.fixture(scope="module")
def scenes(plans):
    return {kind: describe(plan) for kind, (plan, _) in plans.items()}


# --- the scene description, against the plan's numbers ---------------------------------------

def _posed(plan: dict, name: str):
    """(R, p) of an object as the plan states it: the design's pose, a fixed object's, or
    where an unused one lies."""
    o = plan["design"]["objects"].get(name) or plan["scene"]["objects"][name]
    o = o if "position" in o else o["initial"]
    return quat_to_R(o["quaternion_wxyz"]), np.array(o["position"])


@pytest.mark.parametrize("kind", list(EXAMPLE_OF))
def test_scene_has_every_object_at_its_plan_pose(plans, scenes, kind):
    plan, d = plans[kind][0], scenes[kind]
    assert d["format"] == "smplan/view@1" and d["kind"] == kind
    assert [o["name"] for o in d["objects"]] == list(plan["scene"]["objects"])
    for o in d["objects"]:
        R, p = from_pose7(o["pose"])
        R_plan, p_plan = _posed(plan, o["name"])
        assert np.allclose(R, R_plan, atol=1e-6) and np.allclose(p, p_plan, atol=1e-6), o["name"]
        spec = plan["scene"]["objects"][o["name"]]
        expect = ("fixed" if spec["fixed"] else
                  "placed" if o["name"] in plan["design"]["objects"] else "unused")
        assert o["state"] == expect
        if spec["shape"] == "box":        # the mesh spans the box's size in its own frame
            V = np.asarray(o["vertices"])
            assert np.allclose(V.max(axis=0) - V.min(axis=0), spec["size"], atol=1e-9)
    assert len(d["marks"]["contacts"]) == len(plan["design"]["contacts"])


def test_lever_scene_marks_robot_and_slot(plans, scenes):
    plan, d = plans["lever"][0], scenes["lever"]
    m = plan["mechanics"]
    assert np.allclose(d["push"]["point"], m["hand_point"])
    assert d["push"]["force_N"] == pytest.approx(m["hand_force_N"])
    kinds = {p["kind"]: p for p in d["marks"]["points"]}
    assert np.allclose(kinds["pivot"]["p"], m["pivot_point"])
    sc = Scene(plan)
    load = plan["design"]["roles"]["load"]
    assert np.allclose(kinds["com"]["p"], sc.W1(load, sc.bodies[load].com_O), atol=1e-6)
    assert any(e["label"].startswith("fulcrum edge") for e in d["marks"]["edges"])
    load_obj = next(o for o in d["objects"] if o["name"] == load)
    # The load is the box minus its slot: more than a box's 12 triangles.
    assert len(load_obj["faces"]) > 12
    # The robot: one capsule per link that has one, posed by the plan's joint values.
    _, chain, base, lean, q = robot_config(plan)
    links, fixed = frames(chain, base, lean, np.asarray(q))
    caps = [(link, R, p) for link, R, p in links + fixed if link.capsule is not None]
    assert [x["name"] for x in d["robot"]["links"]] == [link.name for link, _, _ in caps]
    for x, (link, R, p) in zip(d["robot"]["links"], caps):
        assert np.allclose(x["a"], p + R @ link.capsule.p0, atol=1e-6)
        assert x["radius"] == link.capsule.radius


def test_lever_stroke_frames_follow_the_plan(plans, scenes):
    plan, d = plans["lever"][0], scenes["lever"]
    st = plan["mechanics"]["stroke"]
    frames = d["stroke"]["frames"]
    assert len(frames) == len(st["samples"])
    assert [f["tilt_rad"] for f in frames] == [s[0] for s in st["samples"]]
    assert [f["hand_force_N"] for f in frames] == [s[1] for s in st["samples"]]
    assert frames[-1]["turn_rad"] == pytest.approx(st["lever_turn_rad"], abs=1e-9)
    assert np.allclose(frames[0]["hand"], plan["mechanics"]["hand_point"], atol=1e-6)
    load, lever = d["stroke"]["load"], d["stroke"]["lever"]
    sc = Scene(plan)
    R0, _ = sc.poses[load]
    body = sc.bodies[lever]
    P = np.array(plan["mechanics"]["pivot_point"])
    gaps = []
    for f in frames:
        R, p = from_pose7(f["poses"][load])
        # The load turned about its pivot edge by the frame's tilt; the pivot stays put.
        tilt = np.arccos(np.clip((R @ [0, 0, 1.0]) @ (R0 @ [0, 0, 1.0]), -1, 1))
        assert tilt == pytest.approx(f["tilt_rad"], abs=1e-6)
        assert np.allclose(R @ (R0.T @ (P - sc.poses[load][1])) + p, P, atol=1e-6)
        # The lever still touches the load where the stroke says it does: on its top face
        # (as far off it as at lift-off, within the contact tolerance).
        RL, pL = from_pose7(f["poses"][lever])
        if f["contact_kind"] == "edge":
            top = max(body.faces.values(), key=lambda fc: (RL @ fc.normal_O)[2])
            c_O = RL.T @ (np.asarray(f["contact"]) - pL)
            gaps.append(float((c_O - top.center_O) @ top.normal_O))
    assert gaps and max(gaps) - min(gaps) < 1e-6
    assert max(map(abs, gaps)) <= plan["tolerances"]["contact_m"]
    robot = [f for f in frames if f["robot"]]
    assert robot and all(len(f["robot"]) == len(d["robot"]["links"]) for f in robot)
    assert frames[0]["pushing"] and d["stroke"]["complete"]


def test_executor_frames_go_from_where_objects_lie_to_their_places(plans, scenes):
    plan, d = plans["lever"][0], scenes["lever"]
    frames = d["steps"]["frames"]
    assert d["steps"]["source"] == "executor" and d["steps"]["steps"] == len(plan["executor"])
    for name, pose in frames[0]["poses"].items():
        init = plan["scene"]["objects"][name]["initial"]
        assert np.allclose(pose[:3], init["position"], atol=1e-6)
    placed = {s["object"]: s["pose"] for s in plan["executor"] if s["primitive"] == "place"}
    built = next(f for f in frames if f["stroke"] == 0)       # the push starts: all placed
    for name, pose in placed.items():
        assert np.allclose(built["poses"][name][:3], pose["position"], atol=1e-6)
    assert {f["step"] for f in frames} == set(range(len(plan["executor"]) + 1))
    # An overturn turns the block about its pivot edge on the ground onto the next face.
    sc = Scene(plan)
    for s in (s for s in plan["executor"] if s["primitive"] == "reorient"):
        turning = [f["poses"][s["object"]] for f in frames if f["step"] == s["step"]]
        body = sc.bodies[s["object"]]
        for pose in turning:
            R, p = from_pose7(pose)
            assert (body.vertices_O @ R.T + p)[:, 2].min() == pytest.approx(0.0, abs=1e-6)
        R, _ = from_pose7(turning[-1])
        assert R @ body.faces[s["to_base_face"]].normal_O == pytest.approx([0, 0, -1], abs=1e-6)
    push = [f for f in frames if f["stroke"] is not None]
    assert push[-1]["stroke"] == len(d["stroke"]["frames"]) - 1


@pytest.mark.parametrize("kind", ["stairs", "ramp", "bridge"])
def test_structure_overlays(plans, scenes, kind):
    plan, d = plans[kind][0], scenes[kind]
    st, ov = plan["structure"], d["overlays"]
    assert len(ov["boxes"]) == len(st["vehicle_spots"])     # a test vehicle per tread / plank
    labels = " ".join(x["label"] for x in ov["lines"])
    if kind == "stairs":
        assert len(ov["quads"]) == len(st["steps"]) and "sill" in labels and "lane" in labels
        for q, s in zip(ov["quads"], st["steps"]):
            c = np.asarray(q["corners"])
            assert np.allclose(c[:, 2], s["height_m"], atol=2e-3)
            assert c[:, 0].max() - c[:, 0].min() == pytest.approx(s["tread_m"])
            assert c[:, 1].max() - c[:, 1].min() == pytest.approx(st["lane_width_m"])
    elif kind == "ramp":
        assert "sill" in labels and "support edge" in labels
    else:
        assert labels.count("ledge") == 2
    assert d["stroke"] is None and d["robot"] is None
    # No robot in these plans: the frames place each object in the design's order.
    assert d["steps"]["frames"][-1]["poses"].keys() >= plan["design"]["objects"].keys()


# --- glTF --------------------------------------------------------------------------------------

def _box_bounds(R, p, size):
    half = np.abs(R) @ (np.asarray(size) / 2)
    return np.array([p - half, p + half])


@pytest.mark.parametrize("kind", ["lever", "stairs"])
def test_glb_round_trip_matches_plan_poses(plans, scenes, run, tmp_path, kind):
    plan, path = plans[kind]
    out = tmp_path / "scene.glb"
    res = run("show", path, "--glb", out)
    assert res.exit_code == 0, res.output
    loaded = trimesh.load(out)
    names = set(loaded.graph.nodes_geometry)
    links = {f"robot/{x['name']}" for x in (scenes[kind]["robot"] or {}).get("links", [])}
    vehicles = {b["name"] for b in scenes[kind]["overlays"]["boxes"]}
    assert names == set(plan["scene"]["objects"]) | links | vehicles
    for name, spec in plan["scene"]["objects"].items():
        T, geom = loaded.graph[name]
        V_gltf = trimesh.transform_points(loaded.geometry[geom].vertices, T)
        V = V_gltf @ Y_UP[:3, :3]               # glTF's y up back to the plan's z up
        got = np.array([V.min(axis=0), V.max(axis=0)])
        assert np.allclose(got, _box_bounds(*_posed(plan, name), spec["size"]), atol=1e-5), name
        # y up indeed: the ground (z = 0) is glTF's y = 0 and everything stands above it.
        assert V_gltf[:, 1].min() > -1e-5
    if links:
        T, geom = loaded.graph[sorted(links)[0]]
        assert len(loaded.geometry[geom].vertices) > 0


def test_solve_writes_glb(run, tmp_path):
    out = tmp_path / "bridge.glb"
    res = run("solve", EXAMPLES / "bridge_gap.yaml", "-q", "-o", tmp_path / "p.json", "--glb", out)
    assert res.exit_code == 0
    assert {"dock_a", "dock_b", "plank_long"} <= set(trimesh.load(out).graph.nodes_geometry)


# --- the page and the server ---------------------------------------------------------------------

def _embedded(page: str, element_id: str):
    m = re.search(rf'<script type="application/json" id="{element_id}">(.*?)</script>', page,
                  re.S)
    return json.loads(m.group(1))


def test_html_is_self_contained(plans, scenes, run, tmp_path):
    out = tmp_path / "view.html"
    res = run("view", plans["lever"][1], "--html", out)
    assert res.exit_code == 0, res.output
    page = out.read_text(encoding="utf-8")
    # Nothing to fetch: no element loads a resource, no stylesheet imports one.
    assert not re.search(r"<(script|img|link|iframe|source)\b[^>]*\b(src|href)\s*=", page, re.I)
    assert "@import" not in page and not re.search(r"url\(\s*['\"]?https?:", page)
    assert _embedded(page, "smplan-scene") == json.loads(json.dumps(scenes["lever"]))
    modules = _embedded(page, "smplan-modules")
    for name, rel in MODULES.items():
        assert modules[name] == (STATIC / rel).read_text(encoding="utf-8"), name


def test_view_refuses_a_plan_without_design(run, tmp_path):
    res = run("solve", EXAMPLES / "bridge_too_wide_no_design.yaml", "-q", "-o", tmp_path / "p.json")
    assert res.exit_code == 10
    res = run("view", tmp_path / "p.json", "--html", tmp_path / "v.html")
    assert res.exit_code == 31 and "no design to view" in res.stderr


def test_server_serves_the_page_and_refuses_a_taken_port(plans, scenes, run):
    page = page_html(scenes["bridge"])
    server = serve(page, 0)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        assert urllib.request.urlopen(server.url, timeout=30).read().decode() == page
        with pytest.raises(urllib.error.HTTPError) as err:
            urllib.request.urlopen(server.url + "other", timeout=30)
        assert err.value.code == 404
        res = run("view", plans["bridge"][1], "--port", server.server_address[1])
        assert res.exit_code == 31 and "--port" in res.stderr
    finally:
        server.shutdown()
        server.server_close()
        thread.join()


# --- in a real browser --------------------------------------------------------------------

CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                  "--no-first-run", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync",
                  "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]
VIEWPORT = {"width": 1200, "height": 800}


def _skip(reason: str):
    warnings.warn(f"browser test skipped: {reason}")      # shown in pytest's summary
    pytest.skip(reason)


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    """A headless Chromium (Debian's /usr/bin/chromium, never a downloaded one) with a fresh
    profile, WebGL on the CPU (SwiftShader)."""
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        _skip("no chromium binary on this machine (.ci/run installs Debian's chromium)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _skip("playwright is not installed (pip install '.[test]')")
    with sync_playwright() as pw:
        ctx = pw.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium-profile")), executable_path=exe,
            args=CHROMIUM_FLAGS, headless=True, viewport=VIEWPORT)
        yield ctx
        ctx.close()


def _open(browser, url: str):
    page = browser.new_page()
    page.requests = []
    page.errors = []
    page.on("request", lambda r: page.requests.append(r.url))
    page.on("pageerror", lambda e: page.errors.append(str(e)))
    page.goto(url)
    page.wait_for_function("() => window.smplanScene !== undefined && (smplanScene.ready || "
                           "smplanScene.error !== undefined)", timeout=BROWSER_WAIT_MS)
    assert page.evaluate("smplanScene.ready"), page.evaluate("smplanScene.error")
    assert not page.errors, page.errors
    return page


def _pixels(page):
    from PIL import Image
    return np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("RGB"), dtype=int)


def _differs_from_background(page, img, name: str) -> bool:
    """Whether the pixels around where ``name`` stands differ from the page's background."""
    x, y = page.evaluate(f"smplanScene.screenPoint({json.dumps(name)})")
    bg = np.array([int(page.evaluate("smplanScene.background")[i:i + 2], 16) for i in (1, 3, 5)])
    patch = img[int(y) - 3:int(y) + 4, int(x) - 3:int(x) + 4]
    return patch.size > 0 and float(np.abs(patch - bg).max()) > 40


def _only_local(requests, allowed=()):
    return [u for u in requests
            if not u.startswith(("file:", "blob:", "data:") + tuple(allowed))]


def _screenshot_to_docs(page, name: str) -> None:
    folder = os.environ.get("SMPLAN_VIEWER_SCREENSHOTS")
    if folder:
        page.screenshot(path=str(Path(folder) / name))


def test_browser_lever_html_file(browser, plans, run, tmp_path):
    plan, path = plans["lever"]
    out = tmp_path / "lever.html"
    assert run("view", path, "--html", out).exit_code == 0
    page = _open(browser, out.as_uri())
    hook = page.evaluate("({o: smplanScene.objects, n: smplanScene.nodes(), "
                         "r: smplanScene.robotLinks, k: smplanScene.strokeSteps})")
    assert hook["o"] == hook["n"] == list(plan["scene"]["objects"])
    assert len(hook["r"]) > 0 and hook["k"] == len(plan["mechanics"]["stroke"]["samples"])
    load = plan["design"]["roles"]["load"]
    assert _differs_from_background(page, _pixels(page), load)
    assert page.evaluate("smplanScene.loadTilt()") == pytest.approx(0.0, abs=1e-6)
    before = page.inner_text("#stroke-readout")
    # Move the stroke slider as a user would: focus it, press End (its last step).
    page.focus("#stroke")
    page.keyboard.press("End")
    page.wait_for_function("() => smplanScene.loadTilt() > 0.1", timeout=BROWSER_WAIT_MS)
    tilt = page.evaluate("smplanScene.loadTilt()")
    assert tilt == pytest.approx(plan["mechanics"]["stroke"]["tilt_reached_rad"], abs=1e-4)
    assert page.inner_text("#stroke-readout") != before
    assert _differs_from_background(page, _pixels(page), load)
    # Half way, for the README's picture.
    page.evaluate(f"smplanScene.setStroke({hook['k'] // 2})")
    _screenshot_to_docs(page, "viewer_lever.png")
    assert not _only_local(page.requests) and not page.errors
    page.close()


@pytest.mark.parametrize("kind", ["stairs", "ramp", "bridge"])
def test_browser_structures_served(browser, plans, scenes, kind):
    plan = plans[kind][0]
    server = serve(page_html(scenes[kind]), 0)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        page = _open(browser, server.url)
        hook = page.evaluate("({o: smplanScene.objects, n: smplanScene.nodes(), "
                             "v: smplanScene.vehicles, s: smplanScene.stepFrames})")
        assert hook["o"] == hook["n"] == list(plan["scene"]["objects"])
        assert len(hook["v"]) == len(plan["structure"]["vehicle_spots"])
        placed = list(plan["design"]["objects"])
        assert all(_differs_from_background(page, _pixels(page), n) for n in placed)
        if kind == "stairs":
            _screenshot_to_docs(page, "viewer_stairs.png")
        # The steps slider back to its start: every object where it lay.
        page.focus("#steps")
        page.keyboard.press("Home")
        page.wait_for_function("() => smplanScene.state().step === 0", timeout=BROWSER_WAIT_MS)
        for n in placed:
            lies = plan["scene"]["objects"][n]["initial"]["position"]
            assert np.allclose(page.evaluate(f"smplanScene.position({json.dumps(n)})"), lies,
                               atol=1e-6)
        assert not _only_local(page.requests, (server.url,)) and not page.errors
        page.close()
    finally:
        server.shutdown()
        server.server_close()
        thread.join()
