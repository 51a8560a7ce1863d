// The 3D view of an arranged room (synthesis/html_page.py writes it into the page).
// Reads the page's JSON (#furnish-data) and glTF binary (#furnish-glb, base64); draws the floor, the walls
// with their openings cut out, every object's mesh; names an object on hover. Sets
// document.body.dataset.state to "ready" once drawn, "error" (with a message on the page) when it cannot be.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const data = JSON.parse(document.getElementById('furnish-data').textContent);
const canvas = document.getElementById('scene');
const tip = document.getElementById('tip');
const view = document.getElementById('view');

function fail(error) {
  const box = document.getElementById('failure');
  box.hidden = false;
  box.textContent = 'The 3D view could not be drawn: ' + (error && error.message ? error.message : String(error));
  document.body.dataset.state = 'error';
  console.error('furnish page: ' + box.textContent);
}

function listInto(id, lines, none) {
  const ul = document.getElementById(id);
  if (!lines.length) {
    const li = document.createElement('li');
    li.className = 'none';
    li.textContent = none;
    ul.appendChild(li);
  }
  for (const line of lines) {
    const li = document.createElement('li');
    li.textContent = line;
    ul.appendChild(li);
  }
}

function describe(o) {
  const parts = [`#${o.index} ${o.item}`];
  if (o.name && o.name !== o.item) parts.push(`(${o.name})`);
  parts.push(`\u2014 class key ${o.key}, group ${o.group}${o.dominant ? ' (dominant)' : ''}`);
  if (o.fixed) parts.push('\u2014 kept where it stood');
  if (o.trouble) parts.push('\u2014 a problem is about it');
  return parts.join(' ');
}

function fillSide() {
  const r = data.room;
  const doors = data.openings.filter((p) => p.kind === 'door').length;
  document.getElementById('facts').textContent =
    `${r.room_type || 'room'}, ${r.area.toFixed(1)} m\u00b2, ${r.height.toFixed(2)} m high; ${data.objects.length} objects, ` +
    `${doors} doors, ${data.openings.length - doors} windows; seed ${data.seed}`;
  listInto('problems', data.problems, 'none: nothing overlaps, nothing stands out of the room');
  listInto('warnings', data.warnings, 'none');
  const body = document.querySelector('#objects tbody');
  for (const o of data.objects) {
    const tr = document.createElement('tr');
    tr.dataset.index = String(o.index);
    if (o.trouble) tr.className = 'trouble';
    for (const text of [String(o.index), o.item + (o.fixed ? ' (kept)' : ''), o.key, String(o.group) + (o.dominant ? '*' : '')]) {
      const td = document.createElement('td');
      td.textContent = text;
      tr.appendChild(td);
    }
    tr.title = describe(o);
    body.appendChild(tr);
  }
}

// --- the scene -------------------------------------------------------------------------------------------
const renderer = new THREE.WebGLRenderer({ canvas, antialias: true });
renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
const scene = new THREE.Scene();
scene.background = new THREE.Color('#eef1f4');
const camera = new THREE.PerspectiveCamera(45, 1, 0.05, 500);
const controls = new OrbitControls(camera, canvas);
controls.enableDamping = false;
scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8478, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(3, 8, 5);
scene.add(sun);

const pickable = [];          // meshes hovering can name: the objects' and the floor
const meshesOf = new Map();   // object index -> its meshes
let floorColour = null;       // what the floor shows: FLOOR_COLOUR, or 'glTF' when the glTF gives the floor a material

function decodeGlb() {
  const text = document.getElementById('furnish-glb').textContent.trim();
  const bin = atob(text);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  return bytes.buffer;
}

function nodeName(parser, object) {
  for (let o = object; o; o = o.parent) {
    const a = parser.associations.get(o);
    if (a && a.nodes !== undefined) return parser.json.nodes[a.nodes].name || '';
  }
  return '';
}

function ownMaterial(parser, mesh) {
  // whether the glTF gives this mesh a material (colours, textures), not the loader's default one
  const a = parser.associations.get(mesh.material);
  return Boolean(a && a.materials !== undefined) || Boolean(mesh.geometry.getAttribute('color'));
}

function prepareMesh(parser, mesh, colour) {
  const geometry = mesh.geometry;
  const normals = Boolean(geometry.getAttribute('normal'));
  if (!normals) geometry.computeVertexNormals();
  if (!ownMaterial(parser, mesh)) {  // a plain mesh: its category's colour in the plan
    mesh.material = new THREE.MeshLambertMaterial({ color: colour, flatShading: !normals });
  } else if (!normals) {
    mesh.material.flatShading = true;
    mesh.material.needsUpdate = true;
  }
  mesh.material = mesh.material.clone();  // its own: hover tints one object only
}

function addMeshes(gltf) {
  const parser = gltf.parser;
  const unmatched = [];
  gltf.scene.traverse((m) => {
    if (!m.isMesh) return;
    const name = nodeName(parser, m);
    if (name === 'floor') {
      if (ownMaterial(parser, m)) {
        floorColour = 'glTF';
      } else {
        m.material = new THREE.MeshBasicMaterial({ color: data.floor_colour, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1 });
        floorColour = data.floor_colour;
      }
      m.userData.furnishIndex = -1;
      pickable.push(m);
      return;
    }
    const match = /^(\d+):/.exec(name);
    const index = match ? Number(match[1]) : NaN;
    const o = data.objects[index];
    if (!o) {
      unmatched.push(name);
      return;
    }
    prepareMesh(parser, m, o.colour);
    if (o.trouble) m.material.emissive = new THREE.Color(0x5a0000);
    m.userData.furnishIndex = index;
    m.userData.baseEmissive = m.material.emissive ? m.material.emissive.clone() : null;
    if (!meshesOf.has(index)) meshesOf.set(index, []);
    meshesOf.get(index).push(m);
    pickable.push(m);
  });
  scene.add(gltf.scene);
  if (unmatched.length) console.warn('furnish page: glTF meshes of no object: ' + unmatched.join(', '));
}

function quad(a, b, y0, y1, inward, material) {
  // the wall's rectangle a-b (x, z) from y0 to y1, its front facing `inward` (x, z)
  const p = [[a[0], y0, a[1]], [b[0], y0, b[1]], [b[0], y1, b[1]], [a[0], y1, a[1]]];
  const ux = b[0] - a[0], uz = b[1] - a[1];
  // the winding 0-1-2 faces (p1 - p0) x (p2 - p0) = (-uz h, 0, ux h); turned round when that is not `inward`
  const n = [-uz * (y1 - y0), 0, ux * (y1 - y0)];
  const order = n[0] * inward[0] + n[2] * inward[1] > 0 ? [0, 1, 2, 0, 2, 3] : [0, 2, 1, 0, 3, 2];
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(p.flat(), 3));
  g.setIndex(order);
  g.computeVertexNormals();
  return new THREE.Mesh(g, material);
}

function outline(points, colour) {
  const g = new THREE.BufferGeometry().setFromPoints(points.map((p) => new THREE.Vector3(p[0], p[1], p[2])));
  return new THREE.LineLoop(g, new THREE.LineBasicMaterial({ color: colour }));
}

function addRoom() {
  const r = data.room;
  const wall = new THREE.MeshLambertMaterial({ color: '#f2efe8', side: THREE.FrontSide });
  for (const p of data.panels) scene.add(quad(p.start, p.end, p.bottom, p.top, p.inward, wall));
  const top = r.floor_y + r.height;
  scene.add(outline(r.outline.map((q) => [q[0], r.floor_y + 0.002, q[1]]), '#555555'));
  scene.add(outline(r.outline.map((q) => [q[0], top, q[1]]), '#888888'));
  // a window's glass faces into the room as its wall does: seen through from outside, as the wall is
  const glass = (side) => new THREE.MeshBasicMaterial({ color: '#2e86c1', transparent: true, opacity: 0.25, side, depthWrite: false });
  for (const o of data.openings) {
    const colour = o.kind === 'door' ? '#c0392b' : '#2e86c1';
    const y0 = o.bottom + (o.kind === 'door' ? 0.003 : 0);
    scene.add(outline([[o.start[0], y0, o.start[1]], [o.end[0], y0, o.end[1]], [o.end[0], o.top, o.end[1]], [o.start[0], o.top, o.start[1]]], colour));
    if (o.kind !== 'window') continue;
    const pane = o.inward ? quad(o.start, o.end, o.bottom, o.top, o.inward, glass(THREE.FrontSide))
      : quad(o.start, o.end, o.bottom, o.top, [0, 0], glass(THREE.DoubleSide));
    scene.add(pane);
  }
}

function frame() {
  const r = data.room;
  const box = new THREE.Box3();
  for (const q of r.outline) {
    box.expandByPoint(new THREE.Vector3(q[0], r.floor_y, q[1]));
    box.expandByPoint(new THREE.Vector3(q[0], r.floor_y + r.height, q[1]));
  }
  const centre = box.getCenter(new THREE.Vector3());
  const target = new THREE.Vector3(centre.x, r.floor_y + 0.35 * r.height, centre.z);
  let radius = 0;  // of the sphere about the target that holds the room's box
  for (const x of [box.min.x, box.max.x]) for (const y of [box.min.y, box.max.y]) for (const z of [box.min.z, box.max.z]) {
    radius = Math.max(radius, target.distanceTo(new THREE.Vector3(x, y, z)));
  }
  // that sphere just inside the narrower of the two fields of view
  const half = THREE.MathUtils.degToRad(camera.fov / 2);
  const narrow = Math.min(half, Math.atan(Math.tan(half) * camera.aspect));
  const distance = radius / Math.sin(narrow) * 0.9;
  camera.position.copy(target).add(new THREE.Vector3(0, 1.15, 1).normalize().multiplyScalar(distance));
  camera.near = Math.max(0.01, distance / 200);
  camera.far = distance * 20;
  camera.updateProjectionMatrix();
  controls.target.copy(target);
  controls.update();
}

function resize() {
  const w = view.clientWidth, h = view.clientHeight;
  renderer.setSize(w, h, false);
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
  render();
}

function render() {
  renderer.render(scene, camera);
}

// --- hover -----------------------------------------------------------------------------------------------
const raycaster = new THREE.Raycaster();
let lit = null;

function light(index) {
  if (index === lit) return;
  for (const k of [lit, index]) {
    if (k === null || k < 0) continue;
    const on = k === index;
    for (const m of meshesOf.get(k) || []) {
      if (!m.material.emissive) continue;
      if (on) m.material.emissive.set(0x665500);
      else m.material.emissive.copy(m.userData.baseEmissive);
    }
    const row = document.querySelector(`#objects tbody tr[data-index="${k}"]`);
    if (row) row.classList.toggle('lit', on);
  }
  lit = index;
  render();
}

function pick(clientX, clientY) {
  const rect = canvas.getBoundingClientRect();
  const ndc = new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
  raycaster.setFromCamera(ndc, camera);
  const hit = raycaster.intersectObjects(pickable, false)[0];
  return hit ? hit.object.userData.furnishIndex : null;
}

canvas.addEventListener('pointermove', (event) => {
  const k = pick(event.clientX, event.clientY);
  if (k === null) {
    tip.hidden = true;
    light(null);
    return;
  }
  const rect = view.getBoundingClientRect();
  tip.textContent = k < 0 ? `floor of ${data.room.id}` : describe(data.objects[k]);
  tip.style.left = `${event.clientX - rect.left}px`;
  tip.style.top = `${event.clientY - rect.top}px`;
  tip.hidden = false;
  light(k < 0 ? null : k);
});
canvas.addEventListener('pointerleave', () => { tip.hidden = true; light(null); });

function screenOf(index) {
  // where object `index` shows in the page (CSS pixels): the centre of its bounding box's top
  const box = new THREE.Box3();
  for (const m of meshesOf.get(index) || []) box.expandByObject(m);
  if (box.isEmpty()) return null;
  const p = new THREE.Vector3((box.min.x + box.max.x) / 2, box.max.y - 0.01, (box.min.z + box.max.z) / 2).project(camera);
  const rect = canvas.getBoundingClientRect();
  return { x: rect.left + (p.x + 1) / 2 * rect.width, y: rect.top + (1 - p.y) / 2 * rect.height };
}

// --- start -----------------------------------------------------------------------------------------------
async function start() {
  fillSide();
  addRoom();
  const gltf = await new GLTFLoader().parseAsync(decodeGlb(), '');
  addMeshes(gltf);
  resize();  // the canvas's size and the camera's aspect first, then the camera framed on the room
  frame();
  render();
  controls.addEventListener('change', render);
  new ResizeObserver(resize).observe(view);  // the window's size, or the plan made larger
  const plan = document.getElementById('plan');
  plan.addEventListener('click', () => plan.closest('aside').classList.toggle('wide'));
  if (data.objects.some((o) => o.trouble)) document.getElementById('hint').textContent += ' \u00b7 tinted red: a problem is about it';
  window.furnishView = {
    objects: data.objects.map((o) => ({ index: o.index, item: o.item, meshes: (meshesOf.get(o.index) || []).length })),
    panels: data.panels.length,
    floorColour,
    screenOf,
    pick: (x, y) => pick(x, y),
    tip: () => (tip.hidden ? '' : tip.textContent),
    camera: () => camera.position.toArray(),
    target: () => controls.target.toArray(),
  };
  requestAnimationFrame(() => {
    window.furnishView.readyMs = performance.now();  // since the navigation began
    document.body.dataset.state = 'ready';
  });
}

window.addEventListener('error', (event) => fail(event.error || event.message));
window.addEventListener('unhandledrejection', (event) => fail(event.reason));
start().catch(fail);
