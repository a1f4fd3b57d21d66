// The 3-D view (three.js, loaded as a classic script before the modules): the tissue coloured by
// displacement, the blocks coloured by their fluents, the AP rings, the ROI, the two tools, the
// grasped nodes and the running action's target.

import { $, S, redraw, lastAtOrBefore } from './state.js';

const COLORS = { psm1: 0x4d8dff, psm2: 0x34c77b, fixed: 0xef4f4f, roi: 0xf5c542, failed: 0x7a828e, none: 0x6a7380 };
let renderer, scene, camera, orbit;
export const T = { geometry: null, rest: null, index: null, n: 0, bounds: null, tiles: [], rings: [], roi: null, tools: [],
            grasped: null, target: null, shownSurface: null, lastKey: '' };

export function setupScene() {
  const canvas = $('scene');
  try {
    renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    $('action-name').textContent = `no 3-D view: this browser has no WebGL (${e.message}); the rest of the console works`;
    return false;
  }
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setClearColor(0x0a0d12);
  scene = new THREE.Scene();
  camera = new THREE.PerspectiveCamera(40, 1, 1, 5000);
  camera.up.set(0, 0, 1);
  camera.position.set(-150, -175, 150);
  orbit = new THREE.OrbitControls(camera, canvas);
  orbit.target.set(0, 0, 5);
  orbit.update();
  // The view is drawn when something changed (a frame, the camera), not 60 times a second: a
  // console left open beside the robot should not load the machine that runs the loop.
  orbit.addEventListener('change', () => { redraw.needsRender = true; });
  scene.add(new THREE.AmbientLight(0xffffff, 0.55));
  const sun = new THREE.DirectionalLight(0xffffff, 0.75);
  sun.position.set(-80, -120, 300);
  scene.add(sun);
  const rim = new THREE.DirectionalLight(0x99bbff, 0.25);
  rim.position.set(120, 160, 80);
  scene.add(rim);
  // The support (z = 0): a dark plate with a 10 mm grid.
  const plate = new THREE.Mesh(new THREE.PlaneGeometry(240, 260), new THREE.MeshLambertMaterial({ color: 0x1a2029 }));
  plate.position.z = -0.3;
  scene.add(plate);
  const grid = new THREE.GridHelper(240, 24, 0x2c3440, 0x222933);
  grid.rotation.x = Math.PI / 2;
  grid.position.z = -0.2;
  scene.add(grid);
  for (const arm of ['psm1', 'psm2']) T.tools.push(makeTool(arm));
  const graspedGeometry = new THREE.BufferGeometry();
  graspedGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * 256), 3));
  graspedGeometry.setDrawRange(0, 0);
  T.grasped = new THREE.Points(graspedGeometry, new THREE.PointsMaterial({ color: 0xfff2a8, size: 6, sizeAttenuation: false,
    depthTest: false, transparent: true }));
  T.grasped.renderOrder = 10;
  scene.add(T.grasped);
  T.target = new THREE.Mesh(new THREE.TorusGeometry(3, 0.5, 8, 24), new THREE.MeshBasicMaterial({ color: 0xffffff,
    transparent: true, opacity: 0.8, depthTest: false }));
  T.target.renderOrder = 9;
  T.target.visible = false;
  scene.add(T.target);
  window.addEventListener('resize', resize);
  resize();
  return true;
}

export function resize() {
  const canvas = $('scene');
  const width = canvas.clientWidth, height = canvas.clientHeight;
  if (renderer) {
    renderer.setSize(width, height, false);
    camera.aspect = width / Math.max(1, height);
    camera.updateProjectionMatrix();
    redraw.needsRender = true;
  }
  for (const id of ['force-chart', 'vis-chart', 'timeline']) {
    const c = $(id);
    c.width = c.clientWidth * (window.devicePixelRatio || 1);
    c.height = c.clientHeight * (window.devicePixelRatio || 1);
  }
  redraw.dirty = true;
}

function label(text, color) {
  const c = document.createElement('canvas');
  c.width = 128; c.height = 48;
  const g = c.getContext('2d');
  g.font = 'bold 30px sans-serif';
  g.fillStyle = color;
  g.textAlign = 'center';
  g.fillText(text, 64, 34);
  const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: new THREE.CanvasTexture(c), depthTest: false }));
  sprite.scale.set(20, 7.5, 1);
  sprite.renderOrder = 12;
  return sprite;
}

function makeTool(arm) {
  const color = COLORS[arm];
  const group = new THREE.Group();
  const metal = new THREE.MeshPhongMaterial({ color: 0xb8c0cc, shininess: 60 });
  const tinted = new THREE.MeshPhongMaterial({ color, shininess: 40 });
  const shaft = new THREE.Mesh(new THREE.CylinderGeometry(2.6, 2.6, 110, 16), metal);
  const collar = new THREE.Mesh(new THREE.CylinderGeometry(2.9, 2.9, 8, 16), tinted);
  const jaws = [0, 1].map(() => new THREE.Mesh(new THREE.BoxGeometry(1.2, 10, 1.6), tinted));
  const tip = new THREE.Mesh(new THREE.SphereGeometry(1.3, 12, 8), new THREE.MeshBasicMaterial({ color: 0xffffff }));
  const name = label(arm.toUpperCase(), arm === 'psm1' ? '#7fb0ff' : '#6fe0a4');
  group.add(shaft, collar, tip, name, ...jaws);
  scene.add(group);
  return { arm, group, shaft, collar, jaws, tip, name };
}

// Tool pose: the tip at `tip`, the shaft rising towards the arm's side of the table (PSM1 on +y,
// PSM2 on −y, §III-A), the jaws hinged 10 mm up the shaft and opened by jaw_deg.
function placeTool(tool, tip, jawDeg) {
  const side = tool.arm === 'psm1' ? 1 : -1;
  const axis = new THREE.Vector3(0, 0.55 * side, 1).normalize();
  const up = new THREE.Vector3(0, 1, 0);
  const hinge = tip.clone().addScaledVector(axis, 10);
  tool.tip.position.copy(tip);
  tool.shaft.position.copy(hinge.clone().addScaledVector(axis, 55 + 4));
  tool.shaft.quaternion.setFromUnitVectors(up, axis);
  tool.collar.position.copy(hinge.clone().addScaledVector(axis, 4));
  tool.collar.quaternion.setFromUnitVectors(up, axis);
  tool.name.position.copy(hinge.clone().addScaledVector(axis, 70));
  const normal = new THREE.Vector3(1, 0, 0);  // the jaws open in the plane of the shaft and x
  const half = THREE.MathUtils ? THREE.MathUtils.degToRad(jawDeg / 2) : THREE.Math.degToRad(jawDeg / 2);
  tool.jaws.forEach((jaw, k) => {
    const direction = axis.clone().negate().applyAxisAngle(new THREE.Vector3().crossVectors(axis, normal).normalize(),
      (k ? 1 : -1) * half);
    jaw.position.copy(hinge.clone().addScaledVector(direction, 5));
    jaw.quaternion.setFromUnitVectors(up, direction);
  });
}

// Barycentric location of a rest-frame x–y point on the rest top surface.
function locate(x, y) {
  const r = T.rest, idx = T.index;
  let best = null, bestOut = Infinity;
  for (let t = 0; t < idx.length; t += 3) {
    const a = 3 * idx[t], b = 3 * idx[t + 1], c = 3 * idx[t + 2];
    const x1 = r[a], y1 = r[a + 1], x2 = r[b], y2 = r[b + 1], x3 = r[c], y3 = r[c + 1];
    const det = (y2 - y3) * (x1 - x3) + (x3 - x2) * (y1 - y3);
    if (Math.abs(det) < 1e-12) continue;
    const l1 = ((y2 - y3) * (x - x3) + (x3 - x2) * (y - y3)) / det;
    const l2 = ((y3 - y1) * (x - x3) + (x1 - x3) * (y - y3)) / det;
    const l3 = 1 - l1 - l2;
    const out = Math.max(0, -l1) + Math.max(0, -l2) + Math.max(0, -l3);
    if (out < bestOut) { bestOut = out; best = [idx[t], idx[t + 1], idx[t + 2], l1, l2, l3]; if (out === 0) break; }
  }
  return best;
}

function surfacePoint(loc, positions, lift, out) {
  const [a, b, c, l1, l2, l3] = loc;
  out[0] = l1 * positions[3 * a] + l2 * positions[3 * b] + l3 * positions[3 * c];
  out[1] = l1 * positions[3 * a + 1] + l2 * positions[3 * b + 1] + l3 * positions[3 * c + 1];
  out[2] = l1 * positions[3 * a + 2] + l2 * positions[3 * b + 2] + l3 * positions[3 * c + 2] + lift;
  return out;
}

export function buildTissue(mesh) {
  if (!renderer) return;
  const rest = new Float32Array(mesh.vertices_mm);
  const index = new Uint32Array(mesh.triangles);
  T.rest = rest; T.index = index; T.n = rest.length / 3;
  let xmin = Infinity, xmax = -Infinity, ymin = Infinity, ymax = -Infinity;
  for (let v = 0; v < T.n; ++v) {
    xmin = Math.min(xmin, rest[3 * v]); xmax = Math.max(xmax, rest[3 * v]);
    ymin = Math.min(ymin, rest[3 * v + 1]); ymax = Math.max(ymax, rest[3 * v + 1]);
  }
  T.bounds = { xmin, xmax, ymin, ymax };
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(rest), 3));
  geometry.setAttribute('color', new THREE.BufferAttribute(new Float32Array(rest.length), 3));
  geometry.setIndex(new THREE.BufferAttribute(index, 1));
  geometry.computeVertexNormals();
  T.geometry = geometry;
  const material = new THREE.MeshPhongMaterial({ vertexColors: THREE.VertexColors, side: THREE.DoubleSide, shininess: 25,
    transparent: true, opacity: 0.93 });
  const tissue = new THREE.Mesh(geometry, material);
  scene.add(tissue);
  const wire = new THREE.LineSegments(new THREE.WireframeGeometry(geometry),
    new THREE.LineBasicMaterial({ color: 0x000000, transparent: true, opacity: 0.12 }));
  scene.add(wire);
  buildOverlays();
}

// Blocks (N × N over the rest x–y extent, i along x, j along y), AP rings and the ROI marker. Each
// follows the tissue: its points are fixed barycentric positions on the rest surface.
export function buildOverlays() {
  if (!T.geometry || !S.start) return;
  if (T.tiles.length) return;
  const N = S.start.grid, B = T.bounds, K = 4, inset = 0.07;
  const wx = (B.xmax - B.xmin) / N, wy = (B.ymax - B.ymin) / N;
  for (let j = 1; j <= N; ++j) {
    for (let i = 1; i <= N; ++i) {
      const locs = [];
      for (let b = 0; b <= K; ++b) {
        for (let a = 0; a <= K; ++a) {
          const x = B.xmin + (i - 1 + inset + (1 - 2 * inset) * a / K) * wx;
          const y = B.ymin + (j - 1 + inset + (1 - 2 * inset) * b / K) * wy;
          locs.push(locate(x, y));
        }
      }
      const indices = [];
      for (let b = 0; b < K; ++b) for (let a = 0; a < K; ++a) {
        const p = b * (K + 1) + a;
        indices.push(p, p + 1, p + K + 2, p, p + K + 2, p + K + 1);
      }
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * locs.length), 3));
      geometry.setIndex(indices);
      const fill = new THREE.Mesh(geometry, new THREE.MeshBasicMaterial({ color: COLORS.none, transparent: true,
        opacity: 0.0, depthWrite: false, side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: -2 }));
      const border = [];
      for (let a = 0; a <= K; ++a) border.push(a);
      for (let b = 1; b <= K; ++b) border.push(b * (K + 1) + K);
      for (let a = K - 1; a >= 0; --a) border.push(K * (K + 1) + a);
      for (let b = K - 1; b >= 1; --b) border.push(b * (K + 1));
      const outlineGeometry = new THREE.BufferGeometry();
      outlineGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * border.length), 3));
      const outline = new THREE.LineLoop(outlineGeometry, new THREE.LineBasicMaterial({ color: COLORS.none,
        transparent: true, opacity: 0.5 }));
      scene.add(fill, outline);
      T.tiles.push({ i, j, locs, fill, outline, border });
    }
  }
  for (const ap of S.start.attachments) {
    const locs = [];
    for (let k = 0; k < 40; ++k) {
      const angle = 2 * Math.PI * k / 40;
      locs.push(locate(ap.centre_mm[0] + ap.radius_mm * Math.cos(angle), ap.centre_mm[1] + ap.radius_mm * Math.sin(angle)));
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * locs.length), 3));
    const ring = new THREE.LineLoop(geometry, new THREE.LineBasicMaterial({ color: COLORS.fixed }));
    const disc = new THREE.Mesh(new THREE.CircleGeometry(ap.radius_mm, 32), new THREE.MeshBasicMaterial({
      color: COLORS.fixed, transparent: true, opacity: 0.55 }));
    disc.position.set(ap.centre_mm[0], ap.centre_mm[1], 0.05);
    scene.add(ring, disc);
    T.rings.push({ locs, ring });
  }
  const roi = new THREE.Group();
  const ringMaterial = new THREE.MeshBasicMaterial({ color: COLORS.roi, depthTest: false, transparent: true });
  roi.add(new THREE.Mesh(new THREE.RingGeometry(4, 5.5, 40), ringMaterial));
  roi.add(new THREE.Mesh(new THREE.CircleGeometry(1.5, 20), ringMaterial));
  roi.position.set(S.start.roi_mm[0], S.start.roi_mm[1], 0.1);
  roi.renderOrder = 11;
  roi.children.forEach((c) => { c.renderOrder = 11; });
  scene.add(roi);
  T.roi = roi;
}

// Turbo-like colour ramp (the legend's gradient) for t in [0, 1].
const RAMP = [[0.19, 0.07, 0.23], [0.27, 0.38, 0.84], [0.21, 0.67, 0.98], [0.10, 0.89, 0.71], [0.45, 1.0, 0.37],
  [0.78, 0.94, 0.20], [0.98, 0.73, 0.22], [0.96, 0.41, 0.09], [0.78, 0.16, 0.01]];
function ramp(t, out, k) {
  const x = Math.min(1, Math.max(0, t)) * (RAMP.length - 1), a = Math.floor(x), b = Math.min(RAMP.length - 1, a + 1);
  const f = x - a;
  for (let c = 0; c < 3; ++c) out[k + c] = RAMP[a][c] * (1 - f) + RAMP[b][c] * f;
}

function blockFluentColor(facts) {
  if (!facts) return [COLORS.none, 0.0, 0.35];
  if (facts.failed) return [COLORS.failed, 0.55, 0.9];
  if (facts.fixed) return [COLORS.fixed, 0.5, 0.9];
  if (facts.above_roi) return [COLORS.roi, 0.5, 0.95];
  if (facts.reachable_by === 'psm1') return [COLORS.psm1, 0.32, 0.8];
  if (facts.reachable_by === 'psm2') return [COLORS.psm2, 0.32, 0.8];
  return [COLORS.none, 0.0, 0.45];
}

export function updateScene(k) {
  if (!renderer || !T.geometry) return;
  redraw.needsRender = true;
  const tick = k >= 0 ? S.ticks[k] : null;
  const tickNo = tick ? tick.tick : 0;
  const frame = lastAtOrBefore(S.surfaces, (s) => s.tick, tickNo) || S.surfaces[0];
  const plan = lastAtOrBefore(S.plans, (p) => p.tickIndex, k + 1);
  const grasp = lastAtOrBefore(S.grasps, (g) => g.tick, tickNo);
  const key = `${frame ? S.surfaces.indexOf(frame) : -1}/${plan ? S.plans.indexOf(plan) : -1}`;
  const positions = T.geometry.attributes.position.array;
  if (frame && frame !== T.shownSurface) {
    const q = S.mesh.quantum_mm;
    let maxDisplacement = 0;
    for (let v = 0; v < 3 * T.n; ++v) positions[v] = frame.data[v] * q;
    const colors = T.geometry.attributes.color.array;
    const d = new Float32Array(T.n);
    for (let v = 0; v < T.n; ++v) {
      const dx = positions[3 * v] - T.rest[3 * v], dy = positions[3 * v + 1] - T.rest[3 * v + 1];
      const dz = positions[3 * v + 2] - T.rest[3 * v + 2];
      d[v] = Math.sqrt(dx * dx + dy * dy + dz * dz);
      maxDisplacement = Math.max(maxDisplacement, d[v]);
    }
    // Fixed (the supervisor's choice) or following the largest displacement in 10 mm steps.
    const scale = S.fixedScaleMm || Math.max(10, Math.ceil(maxDisplacement / 10) * 10);
    $('ramp-max').textContent = `${scale} mm`;
    for (let v = 0; v < T.n; ++v) ramp(d[v] / scale, colors, 3 * v);
    T.geometry.attributes.position.needsUpdate = true;
    T.geometry.attributes.color.needsUpdate = true;
    T.geometry.computeVertexNormals();
    T.shownSurface = frame;
  }
  if (key !== T.lastKey) {
    const p = [0, 0, 0];
    const facts = new Map();
    if (plan && plan.blocks) for (const b of plan.blocks) facts.set(`${b.block[0]},${b.block[1]}`, b);
    const chosen = new Set();
    if (plan) for (const a of plan.actions) if (a.block && (a.name === 'grasp' || a.name === 'reach')) chosen.add(`${a.block[0]},${a.block[1]}`);
    for (const tile of T.tiles) {
      const f = facts.get(`${tile.i},${tile.j}`);
      const [color, opacity, lineOpacity] = blockFluentColor(f);
      tile.fill.material.color.setHex(color);
      tile.fill.material.opacity = opacity;
      const isChosen = chosen.has(`${tile.i},${tile.j}`);
      tile.outline.material.color.setHex(isChosen ? 0xffffff : color);
      tile.outline.material.opacity = isChosen ? 1 : lineOpacity;
      const fp = tile.fill.geometry.attributes.position.array;
      tile.locs.forEach((loc, m) => { surfacePoint(loc, positions, 0.35, p); fp[3 * m] = p[0]; fp[3 * m + 1] = p[1]; fp[3 * m + 2] = p[2]; });
      tile.fill.geometry.attributes.position.needsUpdate = true;
      tile.fill.geometry.computeBoundingSphere();
      const op = tile.outline.geometry.attributes.position.array;
      tile.border.forEach((m, n) => { op[3 * n] = fp[3 * m]; op[3 * n + 1] = fp[3 * m + 1]; op[3 * n + 2] = fp[3 * m + 2] + 0.05; });
      tile.outline.geometry.attributes.position.needsUpdate = true;
      tile.outline.geometry.computeBoundingSphere();
    }
    for (const ring of T.rings) {
      const rp = ring.ring.geometry.attributes.position.array;
      ring.locs.forEach((loc, m) => { surfacePoint(loc, positions, 0.5, p); rp[3 * m] = p[0]; rp[3 * m + 1] = p[1]; rp[3 * m + 2] = p[2]; });
      ring.ring.geometry.attributes.position.needsUpdate = true;
      ring.ring.geometry.computeBoundingSphere();
    }
    T.lastKey = key;
  }
  if (T.roi) {
    const visible = tick ? tick.visibility >= S.start.visibility_threshold : false;
    T.roi.children.forEach((c) => c.material.color.setHex(visible ? 0x5dffa0 : COLORS.roi));
  }
  // Tools.
  T.tools.forEach((tool, a) => {
    const tip = tick ? new THREE.Vector3(...tick.tip_mm[a]) : new THREE.Vector3(a ? 0 : 0, a ? -70 : 70, 60);
    placeTool(tool, tip, tick ? tick.jaw_deg[a] : 60);
  });
  // Grasped vertices.
  const gp = T.grasped.geometry.attributes.position.array;
  let count = 0;
  if (grasp) for (const list of grasp.grasped) for (const v of list) {
    if (count >= 256) break;
    gp[3 * count] = positions[3 * v]; gp[3 * count + 1] = positions[3 * v + 1]; gp[3 * count + 2] = positions[3 * v + 2] + 0.3;
    ++count;
  }
  T.grasped.geometry.setDrawRange(0, count);
  T.grasped.geometry.attributes.position.needsUpdate = true;
  // Target of the running action.
  const started = lastAtOrBefore(S.actions, (e) => e.tickIndex, k + 1);
  if (started && started.type === 'action_start' && ['reach', 'pull', 'move'].includes(started.action.name)) {
    T.target.visible = true;
    T.target.position.set(...started.target_mm);
    T.target.material.color.setHex(COLORS[started.action.arm]);
  } else T.target.visible = false;
}

/// Draws the 3-D view now (when the browser has WebGL).
export function renderNow() {
  if (renderer) renderer.render(scene, camera);
  redraw.needsRender = false;
}
