// fras supervisor's console: follows the event stream of /api/events (the lines of the episode
// record, framework/record.hpp, plus the supervisor's own events) and shows the tissue in 3-D, the
// forces against ε, the visibility against δ, the context and plan in words and the planning
// timeline; the controls post to /api/control with the run's token. A replay gets the whole record
// the same way and plays it back under a time slider.
//
// The page's modules, one concern each: state.js (the state and helpers), stream.js (the event
// stream), scene.js (the 3-D view), charts.js (forces, visibility, timeline), plan.js (the
// panels: plan, context, status), controls.js (the supervisor's controls and the replay); this
// file starts them and runs the frame loop.

import { S, redraw, shownIndex } from './state.js';
import { connect, loadState } from './stream.js';
import { setupScene, resize, buildOverlays, updateScene, renderNow } from './scene.js';
import { drawCharts, setupTimelineTips } from './charts.js';
import { updatePanels } from './plan.js';
import { setupControls, advanceReplay } from './controls.js';

// The episode as received, on the page's global object as before the page was modules: a
// developer's console and the browser test (tests/browser/console_e2e.mjs) read it there.
window.S = S;

// --- frame loop -----------------------------------------------------------------------------
let lastPanels = 0;
function frame(now) {
  advanceReplay(now);
  if (S.mesh) buildOverlays();
  const k = shownIndex();
  // The page redraws its panels and charts ten times a second at most; the 3-D view every frame.
  if (redraw.dirty && now - lastPanels > 100) {
    updateScene(k);
    updatePanels(k);
    drawCharts(k);
    redraw.dirty = false;
    lastPanels = now;
  } else if (now - lastPanels > 500) {
    updatePanels(k);  // the wall clock
    lastPanels = now;
  }
  if (redraw.needsRender) renderNow();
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
