// The console's shared state: the page's parameters, the episode as received from the stream
// (S), what needs redrawing (redraw), and the small helpers every part of the page uses.

export const params = new URLSearchParams(location.search);
export const token = params.get('token') || '';
// ?tick=N opens a replay at tick N; ?scale=MM fixes the displacement colour scale at MM mm.
export const openAtTick = params.has('tick') ? Number(params.get('tick')) : null;
export const $ = (id) => document.getElementById(id);

// --- the episode as received -----------------------------------------------------------------
export const S = {
  mode: 'live', start: null, mesh: null, ticks: [], plans: [], actions: [], controls: [], surfaces: [], grasps: [],
  end: null, review: null, lookahead: null, paused: false, aborting: false, eventCount: 0, bytes: 0, wallOrigin: null,
  view: null,  // tick index shown; null = follow the latest
  playing: false, connected: false,
  fixedScaleMm: params.has('scale') && Number(params.get('scale')) > 0 ? Number(params.get('scale')) : null,
  firstFrame: null,  // {seq, tick}: the event whose arrival drew the first frame
};

// What changed since the last frame: the panels and charts (dirty), the 3-D view (needsRender).
export const redraw = { dirty: true, needsRender: true };

export const lastTick = () => S.ticks[S.ticks.length - 1];

// Last element of `list` whose key(e) ≤ value (lists are in stream order, keys non-decreasing).
export function lastAtOrBefore(list, key, value) {
  let lo = 0, hi = list.length - 1, found = -1;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    if (key(list[mid]) <= value) { found = mid; lo = mid + 1; } else hi = mid - 1;
  }
  return found < 0 ? null : list[found];
}

// The index in S.ticks of the tick shown: the slider's in a replay, else the latest.
export const shownIndex = () => (S.view === null ? S.ticks.length - 1 : Math.min(S.view, S.ticks.length - 1));

export const fmt = (x, digits = 2) => (x === undefined || x === null ? '–' : Number(x).toFixed(digits));
export function setText(id, text) { const e = $(id); if (e.textContent !== text) e.textContent = text; }
