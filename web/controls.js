// The supervisor's controls (posted to /api/control with the run's token), the keyboard, the
// colour scale, and the replay's slider and clock.

import { $, S, token, openAtTick, redraw, lastAtOrBefore } from './state.js';
import { T } from './scene.js';

export async function control(command) {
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
  redraw.dirty = true;
}

let abortArmedUntil = 0;
/// Whether Abort was pressed once in the last 3 s (a second press aborts).
export const abortArmed = () => performance.now() < abortArmedUntil;
export function setupControls() {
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
    redraw.dirty = true;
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
    redraw.dirty = true;
  };
  fixed.onchange = rescale;
  mm.onchange = rescale;
  $('slider').oninput = () => { S.view = Number($('slider').value); S.playing = false; redraw.dirty = true; };
}

// --- replay ---------------------------------------------------------------------------------
/// The index in S.ticks of tick number `n` (the last tick at or before it).
function tickIndexOf(n) {
  const at = lastAtOrBefore(S.ticks, (t) => t.tick, n);
  return at ? S.ticks.indexOf(at) : 0;
}

export function startReplay() {
  $('replay').hidden = false;
  $('slider').max = Math.max(0, S.ticks.length - 1);
  S.view = openAtTick !== null && Number.isFinite(openAtTick) ? tickIndexOf(openAtTick) : 0;
  $('slider').value = S.view;
  S.playing = false;
  redraw.dirty = true;
}
function toggleReplay() {
  if (!S.ticks.length) return;
  if (S.view >= S.ticks.length - 1) S.view = 0;
  S.playing = !S.playing;
  replayClock = performance.now();
  replayPosition = S.view;
  redraw.dirty = true;
}
let replayClock = 0, replayPosition = 0;
export function advanceReplay(now) {
  if (!S.playing || !S.start) return;
  const speed = Number($('speed').value);
  replayPosition += (now - replayClock) / 1000 * speed / S.start.tick_s;
  replayClock = now;
  S.view = Math.min(S.ticks.length - 1, Math.floor(replayPosition));
  if (S.view >= S.ticks.length - 1) S.playing = false;
  $('slider').value = S.view;
  redraw.dirty = true;
}
