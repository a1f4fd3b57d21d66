// The charts: the tool forces against ε, the visibility against δ, and the timeline of actions,
// planning calls and the supervisor's controls, with its tooltips.

import { $, S, fmt } from './state.js';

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

export function drawCharts(k) {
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

export function setupTimelineTips() {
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

