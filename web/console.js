// fras supervisor's console: follows the event stream of /api/events (the lines of the episode
// record, framework/record.hpp, plus the supervisor's own events) and shows the tissue in 3-D, the
// forces against ε, the visibility against δ, the context and plan in words and the planning
// timeline; the controls post to /api/control with the run's token. A replay gets the whole record
// the same way and plays it back under a time slider.
'use strict';

const params = new URLSearchParams(location.search);
const token = params.get('token') || '';
// ?tick=N opens a replay at tick N; ?scale=MM fixes the displacement colour scale at MM mm.
const openAtTick = params.has('tick') ? Number(params.get('tick')) : null;
const $ = (id) => document.getElementById(id);

// --- the episode as received -----------------------------------------------------------------
const S = {
  mode: 'live', start: null, mesh: null, ticks: [], plans: [], actions: [], controls: [], surfaces: [], grasps: [],
  end: null, review: null, paused: false, aborting: false, eventCount: 0, bytes: 0, wallOrigin: null,
  view: null,  // tick index shown; null = follow the latest
  playing: false, connected: false,
  fixedScaleMm: params.has('scale') && Number(params.get('scale')) > 0 ? Number(params.get('scale')) : null,
  firstFrame: null,  // {seq, tick}: the event whose arrival drew the first frame
};

function decodeSurface(text) {
  const binary = atob(text);
  const bytes = new Uint8Array(binary.length);
  for (let k = 0; k < binary.length; ++k) bytes[k] = binary.charCodeAt(k);
  return new Int16Array(bytes.buffer, 0, bytes.length >> 1);
}

function ingest(ev) {
  S.eventCount += 1;
  ev.seq = S.eventCount;
  switch (ev.type) {
    case 'start': S.start = ev; break;
    case 'mesh': S.mesh = ev; buildTissue(ev); S.surfaces.push({ tick: 0, data: decodeSurface(ev.surface) }); break;
    case 'plan': ev.tickIndex = S.ticks.length; S.plans.push(ev); S.review = null; break;
    case 'action_start': case 'action_end': ev.tickIndex = S.ticks.length; S.actions.push(ev); break;
    case 'tick':
      S.ticks.push(ev);
      if (ev.surface) S.surfaces.push({ tick: ev.tick, data: decodeSurface(ev.surface) });
      if (ev.grasped) S.grasps.push({ tick: ev.tick, grasped: ev.grasped });
      break;
    case 'surface':
      S.surfaces.push({ tick: ev.tick, data: decodeSurface(ev.surface) });
      S.grasps.push({ tick: ev.tick, grasped: ev.grasped });
      if (S.surfaces.length > 4000) S.surfaces.splice(1, 1000);
      break;
    case 'control':
      ev.t_s = ev.t_s !== undefined ? ev.t_s : lastTick() ? lastTick().t_s : 0;
      S.controls.push(ev);
      if (ev.paused !== undefined) S.paused = ev.paused;
      if (ev.command === 'abort') S.aborting = true;
      S.note = `${ev.by === 'interrupt' ? 'Ctrl-C' : 'supervisor'}: ${ev.command} at tick ${ev.tick !== undefined ? ev.tick : 0}`;
      break;
    case 'review': S.review = ev; break;
    case 'verdict': S.review = null; S.controls.push({ command: ev.verdict, t_s: lastTick() ? lastTick().t_s : 0 }); break;
    case 'end': S.end = ev; S.paused = false; break;
  }
  dirty = true;
  // The first state (the tissue and a tick) is drawn as it arrives, not at the next frame tick.
  if (!S.firstFrame && S.mesh && (ev.type === 'tick' || ev.type === 'mesh')) drawNow(ev);
}

function drawNow(ev) {
  if (S.mesh && !T.tiles.length) buildOverlays();
  const k = shownIndex();
  updateScene(k);
  updatePanels(k);
  drawCharts(k);
  if (renderer) renderer.render(scene, camera);
  needsRender = false;
  S.firstFrame = { seq: ev.seq, tick: k >= 0 ? S.ticks[k].tick : 0 };
  document.body.dataset.firstFrameSeq = String(ev.seq);
  document.body.dataset.firstFrameTick = String(S.firstFrame.tick);
}

const lastTick = () => S.ticks[S.ticks.length - 1];

// Last element of `list` whose key(e) ≤ value (lists are in stream order, keys non-decreasing).
function lastAtOrBefore(list, key, value) {
  let lo = 0, hi = list.length - 1, found = -1;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    if (key(list[mid]) <= value) { found = mid; lo = mid + 1; } else hi = mid - 1;
  }
  return found < 0 ? null : list[found];
}

// --- stream ---------------------------------------------------------------------------------
function connect() {
  const source = new EventSource('api/events');
  source.onopen = () => { S.connected = true; dirty = true; };
  source.onmessage = (message) => {
    S.bytes += message.data.length;
    let ev;
    try { ev = JSON.parse(message.data); } catch (e) { return; }
    ingest(ev);
    if (ev.type === 'end') {
      source.close();
      S.connected = false;
      if (S.mode === 'replay') startReplay();
    }
  };
  source.onerror = () => {
    S.connected = false;
    dirty = true;
    if (S.end) source.close();
  };
}

async function loadState() {
  try {
    const response = await fetch('api/state', { cache: 'no-store' });
    const state = await response.json();
    S.mode = state.mode;
    S.paused = state.paused;
    if (state.awaiting_approval && !S.review) S.review = { actions: state.plan ? state.plan.actions : [] };
    S.wallOrigin = performance.now() - 1000 * state.wall_s;
  } catch (e) { /* the stream still tells everything */ }
}

// --- controls -------------------------------------------------------------------------------
async function control(command) {
  const note = $('control-note');
  if (!token) { note.textContent = 'read-only view: open the address printed by fras (with ?token=…) to control'; return; }
  try {
    const response = await fetch('api/control', {
      method: 'POST', headers: { 'Content-Type': 'application/json', 'Authorization': 'Bearer ' + token },
      body: JSON.stringify({ command }),
    });
    const answer = await response.json();
    S.note = response.ok ? answer.message : `${command}: ${answer.error} (HTTP ${response.status})`;
    note.textContent = S.note;
    if (response.ok && answer.state) S.paused = answer.state.paused;
  } catch (e) {
    note.textContent = `${command}: the server did not answer (${e.message})`;
  }
  dirty = true;
}

let abortArmedUntil = 0;
function setupControls() {
  $('btn-play').onclick = () => control('resume');
  $('btn-pause').onclick = () => control('pause');
  $('btn-step').onclick = () => control('step');
  $('btn-approve').onclick = () => control('approve');
  $('btn-reject').onclick = () => control('reject');
  // Abort takes two presses within 3 s: a stray click must not end the episode.
  $('btn-abort').onclick = () => {
    const now = performance.now();
    if (now < abortArmedUntil) { abortArmedUntil = 0; control('abort'); return; }
    abortArmedUntil = now + 3000;
    $('control-note').textContent = 'press Abort again to stop all motion and end the episode';
    dirty = true;
  };
  document.addEventListener('keydown', (e) => {
    if (e.target.tagName === 'INPUT' || e.target.tagName === 'SELECT') return;
    if (e.key === ' ') { e.preventDefault(); if (S.mode === 'replay') toggleReplay(); else control(S.paused ? 'resume' : 'pause'); }
    if (e.key === 's' && S.mode !== 'replay') control('step');
  });
  $('btn-replay').onclick = toggleReplay;
  const fixed = $('scale-fixed'), mm = $('scale-mm');
  if (S.fixedScaleMm) { fixed.checked = true; mm.value = S.fixedScaleMm; }
  const rescale = () => {
    S.fixedScaleMm = fixed.checked && Number(mm.value) > 0 ? Number(mm.value) : null;
    T.shownSurface = null;  // recolour the shown frame
    dirty = true;
  };
  fixed.onchange = rescale;
  mm.onchange = rescale;
  $('slider').oninput = () => { S.view = Number($('slider').value); S.playing = false; dirty = true; };
}

// --- replay ---------------------------------------------------------------------------------
/// The index in S.ticks of tick number `n` (the last tick at or before it).
function tickIndexOf(n) {
  const at = lastAtOrBefore(S.ticks, (t) => t.tick, n);
  return at ? S.ticks.indexOf(at) : 0;
}

function startReplay() {
  $('replay').hidden = false;
  $('slider').max = Math.max(0, S.ticks.length - 1);
  S.view = openAtTick !== null && Number.isFinite(openAtTick) ? tickIndexOf(openAtTick) : 0;
  $('slider').value = S.view;
  S.playing = false;
  dirty = true;
}
function toggleReplay() {
  if (!S.ticks.length) return;
  if (S.view >= S.ticks.length - 1) S.view = 0;
  S.playing = !S.playing;
  replayClock = performance.now();
  replayPosition = S.view;
  dirty = true;
}
let replayClock = 0, replayPosition = 0;
function advanceReplay(now) {
  if (!S.playing || !S.start) return;
  const speed = Number($('speed').value);
  replayPosition += (now - replayClock) / 1000 * speed / S.start.tick_s;
  replayClock = now;
  S.view = Math.min(S.ticks.length - 1, Math.floor(replayPosition));
  if (S.view >= S.ticks.length - 1) S.playing = false;
  $('slider').value = S.view;
  dirty = true;
}

// --- 3-D view -------------------------------------------------------------------------------
const COLORS = { psm1: 0x4d8dff, psm2: 0x34c77b, fixed: 0xef4f4f, roi: 0xf5c542, failed: 0x7a828e, none: 0x6a7380 };
let renderer, scene, camera, orbit;
const T = { geometry: null, rest: null, index: null, n: 0, bounds: null, tiles: [], rings: [], roi: null, tools: [],
            grasped: null, target: null, shownSurface: null, lastKey: '' };

function setupScene() {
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
  orbit.addEventListener('change', () => { needsRender = true; });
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

function resize() {
  const canvas = $('scene');
  const width = canvas.clientWidth, height = canvas.clientHeight;
  if (renderer) {
    renderer.setSize(width, height, false);
    camera.aspect = width / Math.max(1, height);
    camera.updateProjectionMatrix();
    needsRender = true;
  }
  for (const id of ['force-chart', 'vis-chart', 'timeline']) {
    const c = $(id);
    c.width = c.clientWidth * (window.devicePixelRatio || 1);
    c.height = c.clientHeight * (window.devicePixelRatio || 1);
  }
  dirty = true;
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

function buildTissue(mesh) {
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
function buildOverlays() {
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

function updateScene(k) {
  if (!renderer || !T.geometry) return;
  needsRender = true;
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

// --- panels ---------------------------------------------------------------------------------
const ACTION_WORDS = {
  reach: (a) => `${a.arm} reaches block (${a.block})`, grasp: (a) => `${a.arm} grasps block (${a.block})`,
  pull: (a) => `${a.arm} pulls the tissue up`, move: (a) => `${a.arm} moves the grasp laterally`,
  release: (a) => `${a.arm} releases`,
};
const words = (a) => (ACTION_WORDS[a.name] || ((x) => `${x.name} ${x.arm}`))(a);
const fmt = (x, digits = 2) => (x === undefined || x === null ? '–' : Number(x).toFixed(digits));

function setText(id, text) { const e = $(id); if (e.textContent !== text) e.textContent = text; }

function updatePanels(k) {
  const tick = k >= 0 ? S.ticks[k] : null;
  const live = S.mode === 'live';
  if (S.start) {
    setText('episode', `scenario ${S.start.scenario} · seed ${S.start.seed} · grid ${S.start.grid}×${S.start.grid} · ` +
      `ε = ${S.start.force_limit_N > 0 ? S.start.force_limit_N + ' N' : 'none'} · δ = ${Math.round(100 * S.start.visibility_threshold)}%` +
      ` · ${S.start.attachments.length} APs`);
  }
  setText('tick', tick ? String(tick.tick) : '0');
  setText('t-sim', tick ? fmt(tick.t_s) : '0.00');
  if (live && S.wallOrigin !== null) {
    const wall = S.end ? S.end.result.wall_s : (performance.now() - S.wallOrigin) / 1000;
    setText('t-wall', fmt(wall, 1));
  } else if (S.end) setText('t-wall', fmt(S.end.result.wall_s, 1));
  // Status.
  const status = $('status');
  let cls = 'running', text = 'RUNNING';
  if (S.mode === 'replay') { cls = 'replay'; text = S.playing ? 'REPLAY ▶' : 'REPLAY'; }
  else if (S.end) { cls = /abort/.test(S.end.result.end_reason) ? 'aborted' : 'ended'; text = `ENDED · ${S.end.result.end_reason}`; }
  else if (S.review) { cls = 'review'; text = 'AWAITING APPROVAL'; }
  else if (S.aborting) { cls = 'aborted'; text = 'ABORTING'; }
  else if (S.paused) { cls = 'paused'; text = 'PAUSED'; }
  if (status.className !== `pill ${cls}`) status.className = `pill ${cls}`;
  setText('status', text);
  setText('link', S.connected ? `● ${live ? 'live' : 'replay'} · ${S.eventCount} events` : S.end ? '○ stream closed (episode over)' : '○ offline');
  // Controls.
  const ended = !!S.end || S.mode === 'replay';
  $('btn-play').disabled = ended || !token || !S.paused;
  $('btn-pause').disabled = ended || !token || S.paused;
  $('btn-step').disabled = ended || !token;
  $('btn-abort').disabled = ended || !token || S.aborting;
  $('btn-abort').classList.toggle('armed', performance.now() < abortArmedUntil);
  $('review').hidden = !S.review || ended;
  $('controls').hidden = S.mode === 'replay';
  if (!token && live) setText('control-note', 'read-only view (no token): controls are off');
  else if (S.note && performance.now() > abortArmedUntil) setText('control-note', S.note);
  // Action.
  setText('action-name', tick && tick.action ? tick.action : S.review ? 'waiting for approval' : 'idle');
  $('action-progress').style.width = `${tick && tick.action ? Math.round(100 * tick.action_progress) : 0}%`;
  setText('action-detail', tick ? `lift ${fmt(tick.lift_mm, 1)} mm · force psm1 ${fmt(tick.tool_force_N[0], 3)} N, psm2 ` +
    `${fmt(tick.tool_force_N[1], 3)} N · visibility ${Math.round(100 * tick.visibility)}% · Newton ${tick.newton_iterations}` : '');
  // Plan.
  const plan = lastAtOrBefore(S.plans, (p) => p.tickIndex, k + 1);
  const planKey = plan ? S.plans.indexOf(plan) : -1;
  if (plan) {
    setText('plan-meta', `#${planKey + 1} · t = ${fmt(plan.t_s)} s · ${plan.status === 'found' ? (plan.optimal ? 'optimal' : 'best found') : plan.status.replace('_', ' ')} · ${fmt(plan.plan_ms, 1)} ms`);
    setText('plan-trigger', `planning: ${plan.trigger}`);
  }
  const actionsEl = $('plan-actions');
  const lastAction = lastAtOrBefore(S.actions, (e) => e.tickIndex, k + 1);
  const stateKey = `${planKey}/${lastAction ? S.actions.indexOf(lastAction) : -1}`;
  if (actionsEl.dataset.key !== stateKey) {
    actionsEl.dataset.key = stateKey;
    actionsEl.innerHTML = '';
    if (plan) {
      if (!plan.actions.length) {
        const li = document.createElement('li');
        li.textContent = plan.status === 'no_plan' ? `no plan: ${plan.reason}` : 'goal reached: nothing to do';
        actionsEl.appendChild(li);
      }
      const events = S.actions.filter((e) => e.seq > plan.seq && lastAction && e.seq <= lastAction.seq);
      plan.actions.forEach((a) => {
        const li = document.createElement('li');
        li.textContent = words(a);
        const mine = events.filter((e) => e.action.step === a.step && e.action.name === a.name && e.action.arm === a.arm);
        const end = mine.find((e) => e.type === 'action_end');
        if (end) { li.className = /^done/.test(end.outcome) ? 'done' : 'failed'; if (li.className === 'failed') li.title = end.outcome; }
        else if (mine.length) li.className = 'current';
        actionsEl.appendChild(li);
      });
    }
    const ex = $('plan-explanation');
    ex.innerHTML = '';
    if (plan) for (const line of plan.explanation) { const li = document.createElement('li'); li.textContent = line; ex.appendChild(li); }
    setText('context-meta', plan ? `what the system believed at t = ${fmt(plan.t_s)} s (planning call ${planKey + 1})` : '');
    const ctx = $('context-text');
    ctx.innerHTML = '';
    if (plan) for (const line of plan.context_text.split('\n').filter((l) => l.trim())) {
      const div = document.createElement('div'); div.textContent = line; ctx.appendChild(div);
    }
  }
  updateNow(k, tick, plan);
  updateEndBanner(k);
  if (S.mode === 'replay' && tick) setText('replay-time', `t = ${fmt(tick.t_s)} s of ${fmt(lastTick().t_s)} s · tick ${tick.tick}`);
  $('btn-replay').textContent = S.playing ? '‖' : '▶';
}

// The live context in words: what the system believes at the shown tick, from the tick's readings
// and the actions' outcomes since the last planning call (whose own context is the card below).
function liveContext(k, tick, plan) {
  const lines = [];
  if (!tick || !S.start) return lines;
  const eps = S.start.force_limit_N, delta = S.start.visibility_threshold;
  const visible = tick.visibility > delta;
  lines.push({ text: `ROI ${visible ? 'visible' : 'hidden'}: visibility ${Math.round(100 * tick.visibility)}% ` +
    `${visible ? '>' : '≤'} δ = ${Math.round(100 * delta)}%`, cls: visible ? 'good' : '' });
  const arms = plan && plan.arms ? plan.arms.map((a) => ({ ...a })) : [{}, {}];
  const events = plan ? S.actions.filter((e) => e.seq > plan.seq && e.tickIndex <= k + 1) : [];
  for (const e of events) {
    if (e.type !== 'action_end' || !/^done/.test(e.outcome)) continue;
    const a = arms[e.action.arm === 'psm1' ? 0 : 1];
    if (e.action.name === 'reach') a.at = e.action.block;
    if (e.action.name === 'grasp') { a.in_hand = e.action.block; a.closed_gripper = true; }
    if (e.action.name === 'release') { a.in_hand = null; a.closed_gripper = false; a.max_height = false; }
  }
  ['psm1', 'psm2'].forEach((name, i) => {
    const a = arms[i], force = tick.tool_force_N[i];
    const over = eps > 0 && force >= eps;
    const hold = a.in_hand ? `holding block (${a.in_hand.join(',')})` : a.closed_gripper ? 'jaw closed on nothing' : 'jaw open';
    const at = a.at && !a.in_hand ? `, at block (${a.at.join(',')})` : '';
    lines.push({ text: `${name}: ${hold}${at}, jaw ${fmt(tick.jaw_deg[i], 0)}°, tool force ${fmt(force, 3)} N ` +
      `${eps > 0 ? (over ? '≥' : '<') + ' ε = ' + eps + ' N' : '(no force limit)'}`, cls: over ? 'hot' : '' });
  });
  if (tick.action) lines.push({ text: `doing ${tick.action}: ${Math.round(100 * tick.action_progress)}%, lift ${fmt(tick.lift_mm, 1)} mm` });
  const last = [...events].reverse().find((e) => e.type === 'action_end');
  if (last) lines.push({ text: `last action ${last.action.name}(${last.action.arm}${last.action.block ? ',b(' + last.action.block.join(',') + ')' : ''}): ${last.outcome}`,
    cls: /^done/.test(last.outcome) ? '' : 'hot' });
  return lines;
}

function updateNow(k, tick, plan) {
  setText('now-meta', tick ? `tick ${tick.tick}, t = ${fmt(tick.t_s)} s: what the system believes now` : 'what the system believes now');
  const el = $('now-text');
  const lines = liveContext(k, tick, plan);
  const key = lines.map((l) => l.text).join('|');
  if (el.dataset.key === key) return;
  el.dataset.key = key;
  el.innerHTML = '';
  for (const line of lines) {
    const div = document.createElement('div');
    div.textContent = line.text;
    if (line.cls) div.className = line.cls;
    el.appendChild(div);
  }
}

// The end banner: live once the episode ended, in a replay at its last tick.
function updateEndBanner(k) {
  const banner = $('end-banner');
  const show = !!S.end && (S.mode !== 'replay' || k >= S.ticks.length - 1);
  banner.hidden = !show;
  if (!show) return;
  const r = S.end.result;
  const success = r.visible && !/abort/.test(r.end_reason);
  banner.className = success ? 'success' : 'failure';
  setText('end-title', success ? 'EPISODE ENDED · SUCCESS' : 'EPISODE ENDED · NO SUCCESS');
  setText('end-reason', `${r.end_reason} · visibility ${Math.round(100 * r.visibility)}%`);
}

// --- charts ---------------------------------------------------------------------------------
function chartFrame(canvas, tMax, yMax, yLabel) {
  const g = canvas.getContext('2d');
  const dpr = window.devicePixelRatio || 1;
  const w = canvas.width, h = canvas.height;
  g.setTransform(1, 0, 0, 1, 0, 0);
  g.clearRect(0, 0, w, h);
  g.scale(dpr, dpr);
  const W = w / dpr, H = h / dpr, left = 40, right = 10, top = 8, bottom = 18;
  const x = (t) => left + (W - left - right) * t / tMax;
  const y = (v) => H - bottom - (H - top - bottom) * v / yMax;
  g.strokeStyle = '#2a313c'; g.fillStyle = '#8b95a3'; g.font = '10px sans-serif'; g.lineWidth = 1;
  for (let k = 0; k <= 4; ++k) {
    const v = yMax * k / 4;
    g.beginPath(); g.moveTo(left, y(v)); g.lineTo(W - right, y(v)); g.stroke();
    g.textAlign = 'right'; g.fillText(yLabel(v), left - 4, y(v) + 3);
  }
  const step = niceStep(tMax / 8);
  g.textAlign = 'center';
  for (let t = 0; t <= tMax + 1e-9; t += step) g.fillText(`${Math.round(t * 10) / 10} s`, x(t), H - 4);
  return { g, x, y, W, H, left, right, top, bottom };
}
function niceStep(raw) {
  const p = Math.pow(10, Math.floor(Math.log10(Math.max(raw, 1e-6))));
  for (const m of [1, 2, 5, 10]) if (m * p >= raw) return m * p;
  return 10 * p;
}
function polyline(c, points, color) {
  const g = c.g;
  g.strokeStyle = color; g.lineWidth = 1.6; g.beginPath();
  points.forEach(([t, v], k) => (k ? g.lineTo(c.x(t), c.y(v)) : g.moveTo(c.x(t), c.y(v))));
  g.stroke();
}
function threshold(c, value, color, text) {
  const g = c.g;
  g.setLineDash([6, 4]); g.strokeStyle = color; g.lineWidth = 1.3;
  g.beginPath(); g.moveTo(c.left, c.y(value)); g.lineTo(c.W - c.right, c.y(value)); g.stroke(); g.setLineDash([]);
  g.fillStyle = color; g.textAlign = 'left'; g.font = 'bold 11px sans-serif';
  g.fillText(text, c.left + 6, c.y(value) - 4);
}
function cursor(c, t) {
  c.g.strokeStyle = 'rgba(255,255,255,.55)'; c.g.lineWidth = 1;
  c.g.beginPath(); c.g.moveTo(c.x(t), c.top); c.g.lineTo(c.x(t), c.H - c.bottom); c.g.stroke();
}

function drawCharts(k) {
  if (!S.start) return;
  const ticks = S.ticks;
  const tEnd = ticks.length ? ticks[ticks.length - 1].t_s : 0;
  const tMax = Math.max(5, S.mode === 'replay' || S.end ? tEnd : Math.ceil((tEnd + 2) / 5) * 5);
  const tNow = k >= 0 ? ticks[k].t_s : 0;
  const shown = S.mode === 'replay' ? ticks : ticks.slice(0, k + 1);
  const eps = S.start.force_limit_N;
  let fMax = eps > 0 ? eps * 1.25 : 0.5;
  for (const t of shown) fMax = Math.max(fMax, 1.1 * t.tool_force_N[0], 1.1 * t.tool_force_N[1]);
  const every = Math.max(1, Math.floor(shown.length / 1500));  // at most ~1500 points a line
  const sample = shown.filter((t, m) => m % every === 0 || m === shown.length - 1);
  let c = chartFrame($('force-chart'), tMax, fMax, (v) => v.toFixed(2));
  if (eps > 0) threshold(c, eps, '#ef4f4f', `ε = ${eps} N`);
  polyline(c, sample.map((t) => [t.t_s, t.tool_force_N[0]]), '#4d8dff');
  polyline(c, sample.map((t) => [t.t_s, t.tool_force_N[1]]), '#34c77b');
  c.g.font = '11px sans-serif'; c.g.textAlign = 'right';
  c.g.fillStyle = '#4d8dff'; c.g.fillText('psm1', c.W - c.right - 40, c.top + 12);
  c.g.fillStyle = '#34c77b'; c.g.fillText('psm2', c.W - c.right - 4, c.top + 12);
  if (S.mode === 'replay') cursor(c, tNow);
  c = chartFrame($('vis-chart'), tMax, 100, (v) => `${Math.round(v)}%`);
  threshold(c, 100 * S.start.visibility_threshold, '#f5c542', `δ = ${Math.round(100 * S.start.visibility_threshold)}%`);
  polyline(c, sample.map((t) => [t.t_s, 100 * t.visibility]), '#7cc4ff');
  if (S.mode === 'replay') cursor(c, tNow);
  drawTimeline(tMax, tNow);
}

const ACTION_COLORS = { reach: '#5b6f8f', grasp: '#9a6cff', pull: '#f0a030', move: '#2fb3a8', release: '#8b95a3' };
let timelineMarks = [];
function drawTimeline(tMax, tNow) {
  const canvas = $('timeline');
  const c = chartFrame(canvas, tMax, 1, () => '');
  const g = c.g;
  const lanes = { psm1: 0.62, psm2: 0.22 };
  g.fillStyle = '#8b95a3'; g.font = '10px sans-serif'; g.textAlign = 'right';
  g.fillText('psm1', c.left - 4, c.y(lanes.psm1) + 3);
  g.fillText('psm2', c.left - 4, c.y(lanes.psm2) + 3);
  const limit = S.mode === 'replay' ? Infinity : tNow + 1e-9;
  const open = new Map();
  for (const e of S.actions) {
    const id = `${e.action.arm}/${e.action.step}/${e.action.name}`;
    if (e.type === 'action_start') open.set(id, e);
    else if (open.has(id)) { bar(open.get(id), e); open.delete(id); }
  }
  for (const e of open.values()) bar(e, null);
  function bar(s, e) {
    if (s.t_s > limit) return;
    const t1 = e ? Math.min(e.t_s, limit) : Math.min(tNow, limit === Infinity ? tNow : limit);
    const x0 = c.x(s.t_s), x1 = Math.max(c.x(t1), x0 + 3), yc = c.y(lanes[s.action.arm]);
    g.fillStyle = ACTION_COLORS[s.action.name] || '#888';
    g.fillRect(x0, yc - 8, x1 - x0, 16);
    if (e && !/^done/.test(e.outcome)) { g.strokeStyle = '#ff5a5f'; g.lineWidth = 2; g.strokeRect(x0, yc - 8, x1 - x0, 16); }
    if (x1 - x0 > 34) { g.fillStyle = '#0e1116'; g.font = '10px sans-serif'; g.textAlign = 'left'; g.fillText(s.action.name, x0 + 3, yc + 3); }
  }
  timelineMarks = [];
  S.plans.forEach((p, n) => {
    if (p.t_s > limit) return;
    const x = c.x(p.t_s);
    g.strokeStyle = /vetoed/.test(p.trigger) ? '#ff5a5f' : '#dde3ea'; g.lineWidth = 1;
    g.beginPath(); g.moveTo(x, c.top + 6); g.lineTo(x, c.H - c.bottom); g.stroke();
    g.fillStyle = g.strokeStyle;
    g.beginPath(); g.moveTo(x - 5, c.top); g.lineTo(x + 5, c.top); g.lineTo(x, c.top + 7); g.fill();
    g.font = '10px sans-serif';
    const text = `${n + 1}: ${p.trigger}`.slice(0, 60);
    const rightEdge = x + 6 + g.measureText(text).width > c.W - c.right;
    g.textAlign = rightEdge ? 'right' : 'left';
    g.fillText(text, rightEdge ? x - 7 : x + 6, c.top + 7);
    timelineMarks.push({ x, text: `planning call ${n + 1} at t = ${fmt(p.t_s)} s: ${p.trigger} (${fmt(p.plan_ms, 1)} ms)` });
  });
  for (const ctl of S.controls) {
    if (ctl.t_s > limit) continue;
    const x = c.x(ctl.t_s);
    g.fillStyle = '#f5c542'; g.font = '10px sans-serif'; g.textAlign = 'center';
    g.fillText({ pause: '‖', resume: '▶', step: '▷', abort: '■', approve: '✓', reject: '✗' }[ctl.command] || '•', x, c.H - c.bottom - 2);
    timelineMarks.push({ x, text: `supervisor: ${ctl.command} at t = ${fmt(ctl.t_s)} s` });
  }
  if (S.mode === 'replay') cursor(c, tNow);
}

function setupTimelineTips() {
  const canvas = $('timeline'), tip = $('timeline-tip');
  canvas.addEventListener('mousemove', (e) => {
    const r = canvas.getBoundingClientRect();
    const x = e.clientX - r.left;
    const near = timelineMarks.filter((m) => Math.abs(m.x - x) < 6);
    tip.hidden = !near.length;
    if (near.length) {
      tip.textContent = near.map((m) => m.text).join(' · ');
      tip.style.left = `${Math.min(x + 12, r.width - 300)}px`;
      tip.style.top = '20px';
    }
  });
  canvas.addEventListener('mouseleave', () => { tip.hidden = true; });
}

// --- frame loop -----------------------------------------------------------------------------
const shownIndex = () => (S.view === null ? S.ticks.length - 1 : Math.min(S.view, S.ticks.length - 1));
let dirty = true, lastPanels = 0, needsRender = true;
function frame(now) {
  advanceReplay(now);
  if (S.mesh && !T.tiles.length) buildOverlays();
  const k = shownIndex();
  // The page redraws its panels and charts ten times a second at most; the 3-D view every frame.
  if (dirty && now - lastPanels > 100) {
    updateScene(k);
    updatePanels(k);
    drawCharts(k);
    dirty = false;
    lastPanels = now;
  } else if (now - lastPanels > 500) {
    updatePanels(k);  // the wall clock
    lastPanels = now;
  }
  if (renderer && needsRender) {
    renderer.render(scene, camera);
    needsRender = false;
  }
  requestAnimationFrame(frame);
}

async function main() {
  if (!setupScene()) window.addEventListener('resize', resize);
  resize();
  setupControls();
  setupTimelineTips();
  await loadState();
  if (S.mode === 'replay') S.view = 0;
  connect();
  requestAnimationFrame(frame);
}
main();
