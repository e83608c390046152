// smplan view: draws a scene description (planner/viewer/scene.py, format smplan/view@1) with
// three.js, z up as in the plan, and scrubs through the lever's stroke and the executor's
// steps. Everything it shows was computed in Python from the plan's numbers; this file only
// places it. window.smplanScene is the hook the browser test reads (docs/viewer.md).
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";

const D = JSON.parse(document.getElementById("smplan-scene").textContent);
const BACKGROUND = 0xf2f4f7;
const GROUND = 0xe4e1d9;
const ROBOT = 0x4f81bd;
const PUSH = 0xdc143c;
const $ = (id) => document.getElementById(id);
const V = (a) => new THREE.Vector3(a[0], a[1], a[2]);
const deg = (r) => (r * 180 / Math.PI).toFixed(1);

// --- renderer, camera, lights, ground ---------------------------------------------------
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
renderer.setSize(window.innerWidth, window.innerHeight);
document.body.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(BACKGROUND);

const lo = V(D.bounds[0]), hi = V(D.bounds[1]);
const centre = lo.clone().add(hi).multiplyScalar(0.5);
const radius = Math.max(hi.clone().sub(lo).length() / 2, 0.5);
const camera = new THREE.PerspectiveCamera(40, window.innerWidth / window.innerHeight,
                                           radius / 200, radius * 60);
camera.up.set(0, 0, 1);
const view = new THREE.Vector3(-0.35, -1.0, 0.55).normalize();
camera.position.copy(centre).addScaledVector(view, 0.9 * radius / Math.sin(THREE.MathUtils.degToRad(20)));
const controls = new OrbitControls(camera, renderer.domElement);
controls.target.copy(centre);
controls.update();

const hemi = new THREE.HemisphereLight(0xffffff, 0x8a8a80, 2.2);
hemi.position.set(0, 0, 1);
scene.add(hemi);
const sun = new THREE.DirectionalLight(0xffffff, 1.8);
sun.position.set(centre.x - 2 * radius, centre.y - 3 * radius, centre.z + 5 * radius);
scene.add(sun);

const span = 2 * radius + 2;
const ground = new THREE.Mesh(new THREE.PlaneGeometry(span, span),
                              new THREE.MeshLambertMaterial({ color: GROUND }));
ground.position.set(centre.x, centre.y, -5e-4);
ground.name = "ground";
scene.add(ground);
const grid = new THREE.GridHelper(span, Math.round(span / 0.25), 0xb9b5aa, 0xcfcbc1);
grid.rotation.x = Math.PI / 2;            // GridHelper lies in x-z; the ground is x-y here
grid.position.set(centre.x, centre.y, 0);
scene.add(grid);

// --- helpers ------------------------------------------------------------------------------
function setPose(obj, pose) {               // pose: [x, y, z, qw, qx, qy, qz]
  obj.position.set(pose[0], pose[1], pose[2]);
  obj.quaternion.set(pose[4], pose[5], pose[6], pose[3]);
}

const Y = new THREE.Vector3(0, 1, 0);
function placeAlong(mesh, a, b) {            // a mesh built along y, centred, onto segment a-b
  const d = b.clone().sub(a);
  mesh.position.copy(a).add(b).multiplyScalar(0.5);
  if (d.length() > 1e-9) mesh.quaternion.setFromUnitVectors(Y, d.normalize());
}

function rod(a, b, r, color) {
  const len = V(a).distanceTo(V(b));
  const m = new THREE.Mesh(new THREE.CylinderGeometry(r, r, Math.max(len, 1e-6), 10),
                           new THREE.MeshLambertMaterial({ color }));
  placeAlong(m, V(a), V(b));
  return m;
}

function dot(p, r, color) {
  const m = new THREE.Mesh(new THREE.SphereGeometry(r, 16, 12),
                           new THREE.MeshLambertMaterial({ color }));
  m.position.copy(V(p));
  return m;
}

const labels = new THREE.Group();
labels.name = "labels";
scene.add(labels);
function textTexture(text, color) {         // -> [texture, aspect] of a text on a light card
  const c = document.createElement("canvas");
  const ctx = c.getContext("2d");
  const font = "26px sans-serif";
  ctx.font = font;
  const w = Math.ceil(ctx.measureText(text).width) + 14;
  c.width = w; c.height = 36;
  ctx.font = font;
  ctx.fillStyle = "rgba(255,255,255,0.78)";
  ctx.fillRect(0, 0, w, 36);
  ctx.fillStyle = color || "#1b1b1b";
  ctx.textBaseline = "middle";
  ctx.fillText(text, 7, 19);
  const tex = new THREE.CanvasTexture(c);
  tex.colorSpace = THREE.SRGBColorSpace;
  return [tex, w / 36];
}

const textHeight = 0.04 * radius;
function label(text, color, parent) {
  const [tex, aspect] = textTexture(text, color);
  const s = new THREE.Sprite(new THREE.SpriteMaterial({ map: tex, depthTest: false, transparent: true }));
  s.scale.set(textHeight * aspect, textHeight, 1);
  s.center.set(0.5, 0);
  s.renderOrder = 10;
  (parent || labels).add(s);
  return s;
}

function setLabelText(sprite, text, color) {
  const [tex, aspect] = textTexture(text, color);
  sprite.material.map.dispose();
  sprite.material.map = tex;
  sprite.scale.set(textHeight * aspect, textHeight, 1);
}

// --- objects --------------------------------------------------------------------------------
const objects = {};                         // name -> {group, mesh, rest, label}
for (const o of D.objects) {
  const g = new THREE.BufferGeometry();
  g.setAttribute("position", new THREE.Float32BufferAttribute(o.vertices.flat(), 3));
  g.setIndex(o.faces.flat());
  const flat = g.toNonIndexed();
  flat.computeVertexNormals();
  const mat = new THREE.MeshStandardMaterial({
    color: o.color, roughness: 0.85, metalness: 0.0, transparent: o.opacity < 1,
    opacity: o.opacity, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1 });
  const mesh = new THREE.Mesh(flat, mat);
  const edges = new THREE.LineSegments(new THREE.EdgesGeometry(g, 20),
                                       new THREE.LineBasicMaterial({ color: 0x333333 }));
  const group = new THREE.Group();
  group.name = o.name;
  group.userData = { kind: "object", role: o.role, state: o.state };
  group.add(mesh, edges);
  setPose(group, o.pose);
  scene.add(group);
  objects[o.name] = { group, mesh, rest: o.pose,
                      label: label(o.name + (o.role ? " (" + o.role + ")" : "")) };
}

// --- marks: contacts, edges, centre of mass, pivot ------------------------------------------
const marks = new THREE.Group();
marks.name = "marks";
scene.add(marks);
const markLabels = new THREE.Group();      // shown with the marks: when the design is built
labels.add(markLabels);
const mark = 0.012 * radius;
const restContacts = new THREE.Group();     // where the design touches, at rest
marks.add(restContacts);
for (const c of D.marks.contacts) restContacts.add(dot(c.p, mark, 0x222222));
for (const e of D.marks.edges) {
  marks.add(rod(e.a, e.b, 0.45 * mark, e.color));
  const s = label(e.label, "#000000", markLabels);
  s.position.copy(V(e.a).add(V(e.b)).multiplyScalar(0.5)).add(new THREE.Vector3(0, 0, 2 * mark));
}
const com = D.marks.points.find((p) => p.kind === "com");
const comDot = com ? dot(com.p, 1.6 * mark, 0x111111) : null;
if (comDot) { comDot.name = "com"; marks.add(comDot); }
const comLabel = com ? label("centre of mass", "#1b1b1b", markLabels) : null;
const pivot = D.marks.points.find((p) => p.kind === "pivot");
if (pivot) {
  const pv = dot(pivot.p, 1.4 * mark, 0xc0504d);
  pv.name = "pivot";
  marks.add(pv);                            // labelled by its edge ("pivot edge")
}
const tipDot = dot([0, 0, 0], 1.2 * mark, 0x222222);   // the lever tip's contact in the stroke
tipDot.visible = false;
marks.add(tipDot);

// --- the push: an arrow drawn over everything (the hand is inside the gripper's capsule) ----
const ARROW_AT_LIMIT = 0.8;                 // m: the arrow's length at the force limit
let arrow = null, arrowLabel = null;
if (D.push) {
  const mat = new THREE.MeshBasicMaterial({ color: PUSH, depthTest: false, transparent: true });
  const shaft = new THREE.Mesh(new THREE.CylinderGeometry(1, 1, 1, 12), mat);
  const head = new THREE.Mesh(new THREE.ConeGeometry(1, 1, 16), mat);
  arrow = new THREE.Group();
  arrow.name = "push";
  arrow.add(shaft, head);
  arrow.userData = { shaft, head };
  arrow.renderOrder = 9;
  shaft.renderOrder = head.renderOrder = 9;
  scene.add(arrow);
  arrowLabel = label("", "#b0102c", markLabels);
}
function showPush(point, force) {
  // Along +y in the group's frame, the cone's tip at the origin (the hand), the shaft behind.
  const len = Math.max(0.05, ARROW_AT_LIMIT * Math.max(force, 0) / D.push.max_force_N);
  const headLen = Math.min(0.1, 0.4 * len);
  const { shaft, head } = arrow.userData;
  head.scale.set(0.035, headLen, 0.035);
  head.position.set(0, -headLen / 2, 0);
  shaft.scale.set(0.012, len - headLen, 0.012);
  shaft.position.set(0, -headLen - (len - headLen) / 2, 0);
  const dir = V(D.push.direction).normalize();
  arrow.position.copy(V(point));
  arrow.quaternion.setFromUnitVectors(Y, dir);
  setLabelText(arrowLabel, force > 0 ? force.toFixed(0) + " N" : "no push: the load goes on by itself", "#b0102c");
  arrowLabel.position.copy(V(point)).addScaledVector(dir, -len - 0.02);
}

// --- the robot --------------------------------------------------------------------------------
const robot = new THREE.Group();
robot.name = "robot";
scene.add(robot);
const links = [];
for (const l of (D.robot ? D.robot.links : [])) {
  const len = V(l.a).distanceTo(V(l.b));
  const m = new THREE.Mesh(new THREE.CapsuleGeometry(l.radius, len, 4, 14),
                           new THREE.MeshStandardMaterial({ color: ROBOT, roughness: 0.6,
                                                            transparent: true, opacity: 0.82 }));
  m.name = "robot/" + l.name;
  placeAlong(m, V(l.a), V(l.b));
  robot.add(m);
  links.push(m);
}
function showRobot(segments) {
  segments.forEach((s, i) => placeAlong(links[i], V(s.a), V(s.b)));
}

// --- overlays: treads, lane, sill, ledges, test vehicles ------------------------------------
const overlays = new THREE.Group();
overlays.name = "overlays";
scene.add(overlays);
for (const q of D.overlays.quads) {
  const g = new THREE.BufferGeometry();
  g.setAttribute("position", new THREE.Float32BufferAttribute(q.corners.flat(), 3));
  g.setIndex([0, 1, 2, 0, 2, 3]);
  g.computeVertexNormals();
  overlays.add(new THREE.Mesh(g, new THREE.MeshBasicMaterial({
    color: q.color, transparent: true, opacity: 0.55, side: THREE.DoubleSide, depthWrite: false })));
  const c = q.corners.reduce((s, p) => s.add(V(p)), new THREE.Vector3()).multiplyScalar(0.25);
  label(q.label, "#1d6b3c").position.copy(c);
}
for (const l of D.overlays.lines) {
  for (let i = 0; i + 1 < l.points.length; i++) overlays.add(rod(l.points[i], l.points[i + 1], 0.3 * mark, l.color));
  if (l.label) label(l.label, l.color).position.copy(V(l.points[l.points.length - 1]));
}
const vehicles = [];
const vehicleGroup = new THREE.Group();     // on the structure: shown when it is built
vehicleGroup.name = "vehicles";
overlays.add(vehicleGroup);
for (const b of D.overlays.boxes) {
  const m = new THREE.Mesh(new THREE.BoxGeometry(b.size[0], b.size[1], b.size[2]),
                           new THREE.MeshStandardMaterial({ color: b.color, roughness: 0.7 }));
  m.name = b.name;
  setPose(m, b.pose);
  vehicleGroup.add(m);
  vehicles.push(b.name);
}

// --- state: the executor's frame and the stroke's ---------------------------------------------
const stepFrames = D.steps ? D.steps.frames : [];
const strokeFrames = D.stroke ? D.stroke.frames : [];
// The design as planned, at lift-off: the first push frame, else the last frame.
const pushStart = stepFrames.findIndex((f) => f.stroke === 0);
const restStep = pushStart >= 0 ? pushStart : stepFrames.length - 1;
const state = { step: stepFrames.length ? restStep : -1, stroke: 0, force: D.push ? D.push.force_N : 0 };
let renders = 0;

function render() {
  renderer.render(scene, camera);
  renders += 1;
}

function apply() {
  const sf = state.step >= 0 ? stepFrames[state.step] : null;
  const built = !sf || state.step >= restStep;
  for (const [name, o] of Object.entries(objects)) {
    setPose(o.group, sf && sf.poses[name] ? sf.poses[name] : o.rest);
  }
  marks.visible = markLabels.visible = vehicleGroup.visible = built;
  let pushPoint = D.push ? D.push.point : null;
  state.force = D.push ? D.push.force_N : 0;
  const fr = built && strokeFrames.length ? strokeFrames[state.stroke] : null;
  if (fr) {
    for (const [name, pose] of Object.entries(fr.poses)) setPose(objects[name].group, pose);
    if (fr.robot) showRobot(fr.robot);
    pushPoint = fr.hand;
    state.force = fr.pushing ? fr.hand_force_N : 0;
    if (comDot) comDot.position.copy(V(fr.com));
    restContacts.visible = state.stroke === 0;
    tipDot.visible = state.stroke > 0 && fr.contact !== null;
    if (fr.contact) tipDot.position.copy(V(fr.contact));
  } else if (D.robot) {
    showRobot(D.robot.links);
  }
  if (arrow) {
    if (built) showPush(pushPoint, state.force);
    arrow.visible = built && state.force > 0;
  }
  for (const o of Object.values(objects)) {
    o.group.updateMatrixWorld(true);
    const box = new THREE.Box3().setFromObject(o.mesh);
    o.label.position.set((box.min.x + box.max.x) / 2, (box.min.y + box.max.y) / 2, box.max.z + 0.02);
  }
  if (comLabel) comLabel.position.copy(comDot.position).add(new THREE.Vector3(0, 0, 2.2 * mark));
  readouts();
  render();
}

function readouts() {
  if (strokeFrames.length) {
    const fr = strokeFrames[state.stroke];
    $("stroke").value = state.stroke;
    $("stroke-readout").textContent =
      `step ${state.stroke} of ${strokeFrames.length - 1}: load tilted ${deg(fr.tilt_rad)}° of ` +
      `${deg(D.stroke.tilt_needed_rad)}°, lever turned ${deg(fr.turn_rad)}° about the fulcrum ` +
      "edge, " + (fr.pushing ? `hand force ${fr.hand_force_N.toFixed(0)} N of ` +
                               `${D.stroke.max_force_N.toFixed(0)} N`
                             : "no push needed: the load goes on by itself");
  }
  if (stepFrames.length) {
    const sf = stepFrames[state.step];
    $("steps").value = state.step;
    $("steps-readout").textContent = sf.step === 0 ? sf.label :
      `step ${sf.step} of ${D.steps.steps}: ${sf.label}` +
      (D.steps.source === "design order" ? " (no executor steps in the plan: the design's order)" : "");
  }
}

function setStroke(k) {
  state.stroke = Math.max(0, Math.min(strokeFrames.length - 1, k | 0));
  if (stepFrames.length) {           // the stroke is the push: show the design built
    let best = restStep;
    stepFrames.forEach((f, i) => { if (f.stroke !== null && f.stroke <= state.stroke) best = i; });
    state.step = best;
  }
  apply();
}

function setStep(k) {
  state.step = Math.max(0, Math.min(stepFrames.length - 1, k | 0));
  const s = stepFrames[state.step].stroke;
  state.stroke = s === null || s === undefined ? 0 : s;
  apply();
}

// --- controls ---------------------------------------------------------------------------------
function player(button, slider, count, set, ms) {
  let timer = null;
  const stop = () => { clearInterval(timer); timer = null; button.textContent = "play"; };
  button.addEventListener("click", () => {
    if (timer) return stop();
    if (Number(slider.value) >= count - 1) set(0);
    button.textContent = "pause";
    timer = setInterval(() => {
      const k = Number(slider.value) + 1;
      if (k >= count) return stop();
      set(k);
    }, ms);
  });
}

$("title").textContent = D.name;
$("caption").innerHTML = D.caption.map((l) => `<div>${l.replace(/&/g, "&amp;").replace(/</g, "&lt;")}</div>`).join("");
if (strokeFrames.length) {
  $("stroke-ctl").hidden = false;
  $("stroke").max = strokeFrames.length - 1;
  $("stroke").addEventListener("input", (e) => setStroke(Number(e.target.value)));
  player($("stroke-play"), $("stroke"), strokeFrames.length, setStroke, 90);
}
if (stepFrames.length) {
  $("steps-ctl").hidden = false;
  $("steps").max = stepFrames.length - 1;
  $("steps").addEventListener("input", (e) => setStep(Number(e.target.value)));
  player($("steps-play"), $("steps"), stepFrames.length, setStep, 120);
}
$("labels").addEventListener("change", (e) => { labels.visible = e.target.checked; render(); });
controls.addEventListener("change", render);
window.addEventListener("resize", () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
  render();
});

// --- the test hook --------------------------------------------------------------------------
function tiltOf(name) {
  const o = objects[name];
  if (!o) return 0;
  const rest = new THREE.Quaternion(o.rest[4], o.rest[5], o.rest[6], o.rest[3]);
  return new THREE.Vector3(0, 0, 1).applyQuaternion(o.group.quaternion)
    .angleTo(new THREE.Vector3(0, 0, 1).applyQuaternion(rest));
}
const loadName = D.stroke ? D.stroke.load : D.roles.load;
window.smplanScene = {
  ready: false,                             // true once the first frame is drawn
  name: D.name,
  kind: D.kind,
  objects: D.objects.map((o) => o.name),
  // What the scene graph holds (named groups of kind "object"), read back from three.js.
  nodes: () => scene.children.filter((c) => c.userData.kind === "object").map((c) => c.name),
  robotLinks: links.map((m) => m.name),
  vehicles,
  strokeSteps: strokeFrames.length,
  stepFrames: stepFrames.length,
  setStroke, setStep,
  state: () => ({ ...state }),
  renders: () => renders,
  // The load's tilt from its rest orientation (rad), measured on the drawn object.
  loadTilt: () => tiltOf(loadName),
  tiltOf,
  // An object's drawn position (its frame's origin in the world, m).
  position: (name) => objects[name].group.position.toArray(),
  // Where an object's centre falls on the page (CSS pixels from the top left).
  screenPoint: (name) => {
    const node = objects[name] ? objects[name].mesh : scene.getObjectByName(name);
    const c = new THREE.Box3().setFromObject(node).getCenter(new THREE.Vector3()).project(camera);
    const r = renderer.domElement.getBoundingClientRect();
    return [r.left + (c.x + 1) / 2 * r.width, r.top + (1 - c.y) / 2 * r.height];
  },
  background: "#" + new THREE.Color(BACKGROUND).getHexString(),
};
apply();
window.smplanScene.ready = true;
$("status").textContent = "";
document.body.dataset.ready = "1";
