// The panels: the header (episode, status, clocks, link), the controls' state, the running
// action, the plan with its explanation and the context it was made in, what the system believes
// now, and the end banner.

import { $, S, token, lastTick, lastAtOrBefore, fmt, setText } from './state.js';
import { abortArmed } from './controls.js';

const ACTION_WORDS = {
  reach: (a) => `${a.arm} reaches block (${a.block})`, grasp: (a) => `${a.arm} grasps block (${a.block})`,
  pull: (a) => `${a.arm} pulls the tissue up`, move: (a) => `${a.arm} moves the grasp laterally`,
  release: (a) => `${a.arm} releases`,
};
const words = (a) => (ACTION_WORDS[a.name] || ((x) => `${x.name} ${x.arm}`))(a);

export function updatePanels(k) {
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
  $('btn-abort').classList.toggle('armed', abortArmed());
  $('review').hidden = !S.review || ended;
  $('controls').hidden = S.mode === 'replay';
  if (!token && live) setText('control-note', 'read-only view (no token): controls are off');
  else if (S.note && !abortArmed()) setText('control-note', S.note);
  // Action.
  // Between two ticks, the predictive strategy's look-ahead: candidates simulated so far.
  const looking = live && S.lookahead && !S.end ? S.lookahead : null;
  setText('action-name', looking ? `looking ahead: ${looking.done} of ${looking.total} candidates simulated`
    : tick && tick.action ? tick.action : S.review ? 'waiting for approval' : 'idle');
  $('action-progress').style.width = `${looking ? Math.round(100 * looking.done / Math.max(looking.total, 1))
    : tick && tick.action ? Math.round(100 * tick.action_progress) : 0}%`;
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
    updatePredictions(plan);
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

const TRAJECTORY_WORDS = {
  vertical: 'vertical pull', tilt20: 'tilted 20° away from the AP', tilt40: 'tilted 40° away from the AP',
  pull_move: 'pull, then move toward the ROI',
};

// The predictive strategy's look-ahead of the shown planning call, one row per candidate, best
// first: predicted visibility and force; the pulled candidate marked, those predicted to expose
// the ROI (> δ) apart from those not. Hidden for a planning call without predictions.
function updatePredictions(plan) {
  const list = plan && plan.predictions ? plan.predictions : [];
  $('plan-predictions-card').hidden = list.length === 0;
  const body = $('plan-predictions').tBodies[0];
  body.innerHTML = '';
  if (!list.length) return;
  const exposing = list.filter((p) => p.exposes).length;
  setText('plan-predictions-meta', `${list.length} candidates · ${exposing} predicted to expose the ROI` +
    (exposing ? '' : ' · the paper\'s rules choose'));
  for (const p of list) {
    const tr = document.createElement('tr');
    tr.className = p.chosen ? 'chosen' : p.exposes ? 'exposes' : '';
    for (const text of [`(${p.block.join(',')})`, TRAJECTORY_WORDS[p.trajectory] || p.trajectory,
      `${p.visible_pct}%`, `${fmt(p.force_N, 2)} N`, p.chosen ? 'chosen' : '']) {
      const td = document.createElement('td'); td.textContent = text; tr.appendChild(td);
    }
    body.appendChild(tr);
  }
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

