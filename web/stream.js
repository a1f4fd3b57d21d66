// The event stream: /api/events (the lines of the episode record, framework/record.hpp, plus the
// supervisor's own events) taken into the state, and /api/state read once at the start.

import { S, redraw, lastTick, shownIndex } from './state.js';
import { buildTissue, buildOverlays, updateScene, renderNow } from './scene.js';
import { updatePanels } from './plan.js';
import { drawCharts } from './charts.js';
import { startReplay } from './controls.js';

function decodeSurface(text) {
  const binary = atob(text);
  const bytes = new Uint8Array(binary.length);
  for (let k = 0; k < binary.length; ++k) bytes[k] = binary.charCodeAt(k);
  return new Int16Array(bytes.buffer, 0, bytes.length >> 1);
}

export function ingest(ev) {
  S.eventCount += 1;
  ev.seq = S.eventCount;
  switch (ev.type) {
    case 'start': S.start = ev; break;
    case 'mesh': S.mesh = ev; buildTissue(ev); S.surfaces.push({ tick: 0, data: decodeSurface(ev.surface) }); break;
    case 'plan': ev.tickIndex = S.ticks.length; S.plans.push(ev); S.review = null; S.lookahead = null; break;
    case 'lookahead': S.lookahead = ev; break;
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
    case 'end': S.end = ev; S.paused = false; S.lookahead = null; break;
  }
  redraw.dirty = true;
  // The first state (the tissue and a tick) is drawn as it arrives, not at the next frame tick.
  if (!S.firstFrame && S.mesh && (ev.type === 'tick' || ev.type === 'mesh')) drawNow(ev);
}

function drawNow(ev) {
  buildOverlays();
  const k = shownIndex();
  updateScene(k);
  updatePanels(k);
  drawCharts(k);
  renderNow();
  S.firstFrame = { seq: ev.seq, tick: k >= 0 ? S.ticks[k].tick : 0 };
  document.body.dataset.firstFrameSeq = String(ev.seq);
  document.body.dataset.firstFrameTick = String(S.firstFrame.tick);
}

export function connect() {
  const source = new EventSource('api/events');
  source.onopen = () => { S.connected = true; redraw.dirty = true; };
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
    redraw.dirty = true;
    if (S.end) source.close();
  };
}

export async function loadState() {
  try {
    const response = await fetch('api/state', { cache: 'no-store' });
    const state = await response.json();
    S.mode = state.mode;
    S.paused = state.paused;
    if (state.awaiting_approval && !S.review) S.review = { actions: state.plan ? state.plan.actions : [] };
    S.wallOrigin = performance.now() - 1000 * state.wall_s;
  } catch (e) { /* the stream still tells everything */ }
}
