// The console end to end, in a real browser (Debian's chromium, headless, driven by puppeteer-core):
//   1. `fras run --monitor 0 --start-paused` serves an episode held before its first tick; the page
//      loads, its 3-D canvas has drawn the tissue (pixels other than the background), it says PAUSED;
//   2. Play: the plan's text and the force chart appear as the episode runs; Pause holds it (the tick
//      count stays put); a screenshot of the console is saved;
//   3. Abort (pressed twice, as the page asks): the episode ends "aborted by the supervisor", fras
//      exits with a complete JSON result and a complete --record file;
//   4. `fras monitor --replay` of that record shows it with a time slider; Ctrl-C stops it cleanly;
//   5. the replay of a predictive-strategy episode lists each planning call's predicted candidates;
//   6. live, a predictive episode on the paper's mesh shows its look-ahead's progress before its first
//      plan, and Abort stops it there: the episode ends "aborted by the supervisor" before any tick.
// Along the way, what a supervisor reads: the first frame drawn on the stream's first state, the
// live context of the current tick beside the last planning call's, a layout that keeps the 3-D
// view clear at 1280 × 650, a fixed displacement colour scale, the end banner, /api/state's wall
// time, and ?tick=N opening a replay at that tick.
// Usage: node console_e2e.mjs FRAS_EXECUTABLE SOURCE_DIR WORK_DIR [SCREENSHOT.png]
import { spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import puppeteer from 'puppeteer-core';

const [fras, sourceDir, workDir, screenshot = path.join(workDir, 'console.png')] = process.argv.slice(2);
if (!fras || !sourceDir || !workDir) {
  console.error('usage: node console_e2e.mjs FRAS_EXECUTABLE SOURCE_DIR WORK_DIR [SCREENSHOT.png]');
  process.exit(2);
}
fs.mkdirSync(workDir, { recursive: true });
const record = path.join(workDir, 'console_e2e.jsonl');
fs.rmSync(record, { force: true });

let failures = 0, passes = 0;
function check(condition, what) {
  if (condition) { passes += 1; console.log(`ok: ${what}`); } else { failures += 1; console.log(`FAILED: ${what}`); }
  return condition;
}
const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
async function until(what, predicate, timeoutMs = 15000) {
  const start = Date.now();
  for (;;) {
    const value = await predicate();
    if (value) return value;
    if (Date.now() - start > timeoutMs) throw new Error(`timed out waiting for ${what}`);
    await sleep(100);
  }
}

// Clicks a control once the page has enabled it: the page enables Pause only after the server has
// answered Play, so a click before its next render would land on a disabled button.
async function clickEnabled(page, selector) {
  await until(`${selector} enabled`, () => page.$eval(selector, (e) => !e.disabled));
  await page.click(selector);
}

// Starts a fras command and resolves with the address of its 'monitor: URL' line.
function startFras(args) {
  const child = spawn(fras, args, { cwd: sourceDir, stdio: ['ignore', 'pipe', 'pipe'] });
  child.out = '';
  child.err = '';
  child.stderr.on('data', (d) => { child.err += d; });
  child.exited = new Promise((resolve) => child.on('exit', (code, signal) => resolve({ code, signal })));
  child.url = new Promise((resolve, reject) => {
    child.stdout.on('data', (d) => {
      child.out += d;
      const m = child.out.match(/^monitor: (http:\/\/\S+)/m);
      if (m) resolve(m[1]);
    });
    child.exited.then(({ code }) => reject(new Error(`fras exited (${code}) before serving: ${child.err}`)));
  });
  return child;
}

const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'fras-console-chromium-'));
const browser = await puppeteer.launch({
  executablePath: '/usr/bin/chromium',
  headless: true,
  userDataDir,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync', '--use-angle=swiftshader',
    '--enable-unsafe-swiftshader', '--window-size=1600,1000'],
});
const children = [];
let page = null;
try {
  page = await browser.newPage();
  await page.setViewport({ width: 1600, height: 1000 });
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') pageErrors.push(m.text()); });
  // Only the fras server may be asked for anything: the page must work with no network.
  await page.setRequestInterception(true);
  const foreign = [];
  page.on('request', (r) => {
    if (/^http:\/\/127\.0\.0\.1:\d+\//.test(r.url())) r.continue();
    else { foreign.push(r.url()); r.abort(); }
  });

  // 1. A held episode.
  const run = startFras(['run', '--scenario', 'standard', '--seed', '1', '--quiet', '--json', '--monitor', '0',
    '--start-paused', '--pace', '0.5', '--record', record]);
  children.push(run);
  const url = await run.url;
  check(/^http:\/\/127\.0\.0\.1:\d+\/\?token=[0-9a-f]{32}$/.test(url), `monitor line: ${url}`);
  await page.goto(url, { waitUntil: 'load' });
  await until('the PAUSED status', () => page.$eval('#status', (e) => e.textContent === 'PAUSED'));
  await until('the tissue mesh', () => page.evaluate(() => typeof S !== 'undefined' && !!S.mesh));
  await sleep(400);
  const drawn = await page.evaluate(() => {
    const source = document.getElementById('scene');
    const copy = document.createElement('canvas');
    copy.width = source.width; copy.height = source.height;
    const g = copy.getContext('2d');
    g.drawImage(source, 0, 0);
    const pixels = g.getImageData(0, 0, copy.width, copy.height).data;
    let other = 0;
    for (let k = 0; k < pixels.length; k += 4) {
      if (Math.abs(pixels[k] - 0x0a) + Math.abs(pixels[k + 1] - 0x0d) + Math.abs(pixels[k + 2] - 0x12) > 24) other += 1;
    }
    return other / (pixels.length / 4);
  });
  check(drawn > 0.05, `the 3-D canvas has drawn: ${(100 * drawn).toFixed(1)}% of its pixels are not background`);
  const heldTick = await page.$eval('#tick', (e) => e.textContent);
  check(heldTick === '0', `held before the first tick (tick ${heldTick})`);
  const first = await page.evaluate(() => ({ seq: document.body.dataset.firstFrameSeq, mesh: S.mesh.seq }));
  check(first.seq === String(first.mesh), `the first frame was drawn on the stream's first state (event ${first.seq}, the mesh is ${first.mesh})`);

  // 2. Play, then pause in the pull.
  await clickEnabled(page, '#btn-play');
  await until('the plan text', () => page.$eval('#plan-actions', (e) => e.children.length > 0));
  const planText = await page.$eval('#plan-actions', (e) => e.textContent);
  check(/reaches block|grasps block/.test(planText), `the plan in words: ${planText.slice(0, 80)}…`);
  const contextText = await page.$eval('#context-text', (e) => e.textContent);
  check(contextText.length > 20, 'the context in words');
  // Pause during the reach; Step runs one tick at a time.
  await until('ticks', () => page.evaluate(() => S.ticks.length > 2), 60000);
  await clickEnabled(page, '#btn-pause');
  await until('PAUSED after pause', () => page.$eval('#status', (e) => e.textContent === 'PAUSED'));
  const pausedAt = await page.evaluate(() => S.ticks.length);
  await sleep(700);
  const stillAt = await page.evaluate(() => S.ticks.length);
  check(stillAt === pausedAt, `paused: no tick ran in 0.7 s (${pausedAt} → ${stillAt})`);
  let oneTickEach = true;
  for (let k = 0; k < 3; ++k) {
    const before = await page.evaluate(() => S.ticks.length);
    await clickEnabled(page, '#btn-step');
    await until('a stepped tick', () => page.evaluate((n) => S.ticks.length > n, before));
    await sleep(300);
    oneTickEach = oneTickEach && (await page.evaluate(() => S.ticks.length)) === before + 1;
  }
  check(oneTickEach, 'Step runs one tick at a time, then holds');
  // Play on, and hold in the pull (through the API: the pull lasts about a second) for the screenshot.
  await clickEnabled(page, '#btn-play');
  const api = url.replace(/\?token=.*/, '');
  const authorization = { Authorization: `Bearer ${url.replace(/.*\?token=/, '')}` };
  await until('the pull', async () => {
    const state = await (await fetch(`${api}api/state`)).json();
    return /^pull/.test(state.action) && state.tool_force_N[1] + state.tool_force_N[0] > 0.15;
  }, 120000);
  await fetch(`${api}api/control`, { method: 'POST', headers: authorization, body: '{"command":"pause"}' });
  const held = (await (await fetch(`${api}api/state`)).json()).tick;
  await until('the page to catch up', () => page.evaluate((n) => S.ticks.length >= n && S.paused, held));
  // The force line has risen above the chart's zero line (pixels of an arm's colour there).
  const forceChart = await page.evaluate(() => {
    const c = document.getElementById('force-chart');
    const dpr = window.devicePixelRatio || 1;
    const data = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let line = 0;
    for (let y = Math.round(24 * dpr); y < c.height - Math.round(26 * dpr); ++y) {
      for (let x = 0; x < c.width; ++x) {
        const k = 4 * (y * c.width + x), r = data[k], g = data[k + 1], b = data[k + 2];
        const psm1 = r < 120 && g > 100 && g < 180 && b > 200, psm2 = r < 110 && g > 160 && b > 90 && b < 160;
        if (psm1 || psm2) line += 1;
      }
    }
    return { line, force: Math.max(...S.ticks.map((t) => Math.max(...t.tool_force_N))) };
  });
  check(forceChart.line > 20 && forceChart.force > 0.1,
    `the force chart draws the pull's force (${forceChart.line} px above zero, max ${forceChart.force.toFixed(3)} N)`);
  // The live context: the current tick's beliefs, labelled, beside the last planning call's.
  const now = await page.evaluate(() => ({
    meta: document.getElementById('now-meta').textContent, text: document.getElementById('now-text').textContent,
    tick: document.getElementById('tick').textContent, planned: document.querySelector('#context-card h2').textContent,
    visibility: Math.round(100 * S.ticks[S.ticks.length - 1].visibility),
    force: S.ticks[S.ticks.length - 1].tool_force_N.map((f) => f.toFixed(3)) }));
  check(now.meta.startsWith(`tick ${now.tick},`) && /what the system believes now/.test(now.meta),
    `the live context is labelled with the current tick: ${now.meta}`);
  check(now.text.includes(`visibility ${now.visibility}%`) && now.text.includes(`tool force ${now.force[0]} N`)
    && /holding block/.test(now.text), `the live context in words: ${now.text.slice(0, 160)}…`);
  check(/^At the last planning call/.test(now.planned), `the planning call's context is labelled apart: ${now.planned}`);
  const heldState = await (await fetch(`${api}api/state`)).json();
  check(heldState.wall_s > 0.5, `/api/state's wall_s counts the episode's wall time (${heldState.wall_s.toFixed(2)} s)`);
  // A fixed colour scale stays put whatever the displacement.
  await page.$eval('#scale-mm', (e) => { e.value = '40'; });
  await page.click('#scale-fixed');
  await until('the fixed scale', () => page.$eval('#ramp-max', (e) => e.textContent === '40 mm'));
  check(true, 'the displacement colour scale fixed at 40 mm');
  // The layout at 1280 x 650: the charts below the 3-D view, nothing outside the window.
  await page.setViewport({ width: 1280, height: 650 });
  await sleep(500);
  const layout = await page.evaluate(() => {
    const r = (id) => document.getElementById(id).getBoundingClientRect();
    const view = r('view'), charts = r('charts'), side = r('side');
    return { viewBottom: view.bottom, viewHeight: view.height, chartsTop: charts.top, chartsBottom: charts.bottom,
      sideRight: side.right, width: innerWidth, height: innerHeight };
  });
  check(layout.chartsTop >= layout.viewBottom && layout.chartsBottom <= layout.height && layout.viewHeight >= 200
    && layout.sideRight <= layout.width,
  `1280 × 650: the 3-D view (${Math.round(layout.viewHeight)} px high, bottom ${Math.round(layout.viewBottom)}) clear of the charts (${Math.round(layout.chartsTop)}–${Math.round(layout.chartsBottom)})`);
  await page.setViewport({ width: 1600, height: 1000 });
  await sleep(300);
  const readOnly = await fetch(`${api}api/control`, { method: 'POST', body: '{"command":"resume"}' });
  check(readOnly.status === 403, `a control request without the token is refused (${readOnly.status})`);
  await sleep(300);
  await page.screenshot({ path: screenshot });
  check(fs.statSync(screenshot).size > 20000, `screenshot saved: ${screenshot}`);

  // 3. Abort.
  await clickEnabled(page, '#btn-abort');
  await page.click('#btn-abort');
  await until('the end of the episode', () => page.$eval('#status', (e) => /^ENDED/.test(e.textContent)));
  const status = await page.$eval('#status', (e) => e.textContent);
  check(/aborted by the supervisor/.test(status), `the page says: ${status}`);
  await until('the end banner', () => page.$eval('#end-banner', (e) => !e.hidden));
  const banner = await page.$eval('#end-banner', (e) => e.textContent);
  check(/EPISODE ENDED/.test(banner) && /aborted by the supervisor/.test(banner), `the end banner: ${banner}`);
  const { code } = await run.exited;
  const result = JSON.parse(run.out.trim().split('\n').pop());
  check(code === 3 && result.end_reason === 'aborted by the supervisor', `fras exited ${code}: ${result.end_reason}`);
  const lines = fs.readFileSync(record, 'utf8').trim().split('\n');
  check(JSON.parse(lines[lines.length - 1]).type === 'end' && JSON.parse(lines[0]).version === 2,
    `the record is complete (${lines.length} lines, ends with its end line)`);

  // 4. Replay of that record.
  const replay = startFras(['monitor', '--replay', record, '--port', '0']);
  children.push(replay);
  const replayUrl = await replay.url;
  await page.goto(replayUrl, { waitUntil: 'load' });
  await until('the replay slider', () => page.evaluate(() => !document.getElementById('replay').hidden
    && Number(document.getElementById('slider').max) > 10));
  await page.click('#btn-replay');
  await until('the replay playing', () => page.evaluate(() => S.view > 5));
  check(true, 'the replay plays under its time slider');
  const replayApi = replayUrl.replace(/\?token=.*/, '');
  const replayState = await (await fetch(`${replayApi}api/state`)).json();
  check(Math.abs(replayState.wall_s - result.wall_s) < 1e-6, `a replay's /api/state wall_s is the record's (${replayState.wall_s})`);
  await page.goto(`${replayUrl}&tick=40`, { waitUntil: 'load' });
  await until('the replay at tick 40', () => page.evaluate(() => !document.getElementById('replay').hidden));
  const opened = await page.evaluate(() => ({ tick: S.ticks[S.view].tick, shown: document.getElementById('tick').textContent }));
  await until('the tick shown', () => page.$eval('#tick', (e) => e.textContent === '40'));
  check(opened.tick === 40, `?tick=40 opens the replay at tick ${opened.tick}`);
  replay.kill('SIGINT');
  const stopped = await replay.exited;
  check(stopped.code === 0, `fras monitor stops cleanly on Ctrl-C (exit ${stopped.code})`);

  // 5. The predictive strategy's candidates: a replay of a predictive episode (seed 10, coarse mesh
  // so that it takes seconds) shows each planning call's predicted candidates as table rows.
  const predictiveRecord = path.join(workDir, 'console_e2e_predictive.jsonl');
  const made = spawnSync(fras, ['run', '--config', 'predictive', '--scenario', 'standard', '--seed', '10', '--quiet',
    '--set', 'tissue.element_mm=10', '--set', 'motion.tick_s=0.25', '--record', predictiveRecord],
  { cwd: sourceDir, encoding: 'utf8' });
  check(made.status === 0, `the predictive episode ran (exit ${made.status}${made.status ? ': ' + made.stderr : ''})`);
  const predictiveReplay = startFras(['monitor', '--replay', predictiveRecord, '--port', '0']);
  children.push(predictiveReplay);
  await page.goto(await predictiveReplay.url, { waitUntil: 'load' });
  await until('the predicted candidates', () => page.evaluate(() =>
    !document.getElementById('plan-predictions-card').hidden
    && document.querySelectorAll('#plan-predictions tbody tr').length > 0));
  const table = await page.evaluate(() => ({
    rows: document.querySelectorAll('#plan-predictions tbody tr').length,
    meta: document.getElementById('plan-predictions-meta').textContent,
    first: [...document.querySelectorAll('#plan-predictions tbody tr:first-child td')].map((td) => td.textContent),
    exposedByChoice: S.plans.some((p) => (p.predictions || []).some((q) => q.chosen && q.exposes)),
  }));
  check(table.rows >= 4 && /candidates/.test(table.meta),
    `the plan card lists the predicted candidates (${table.rows} rows: ${table.meta}; best ${table.first.join(' ')})`);
  check(table.exposedByChoice, 'a planning call pulls a candidate predicted to expose the ROI, marked chosen');
  predictiveReplay.kill('SIGINT');
  await predictiveReplay.exited;

  // 6. A live look-ahead (the paper's 3.33 mm mesh: its first decision simulates 32 candidates, seconds
  // of work): the page says how many candidates are simulated, and Abort ends the episode during it.
  const looking = startFras(['run', '--config', 'predictive', '--scenario', 'standard', '--seed', '10', '--quiet',
    '--json', '--monitor', '0']);
  children.push(looking);
  await page.goto(await looking.url, { waitUntil: 'load' });
  const progress = await until('the look-ahead in progress', () => page.$eval('#action-name', (e) =>
    /^looking ahead: \d+ of \d+ candidates simulated$/.test(e.textContent) && e.textContent), 60000);
  check(!!progress, `the look-ahead's progress is shown: ${progress}`);
  await clickEnabled(page, '#btn-abort');
  await page.click('#btn-abort');
  const lookingEnd = await looking.exited;
  const lookingResult = JSON.parse(looking.out.slice(looking.out.indexOf('{')));
  check(lookingEnd.code !== null && lookingResult.end_reason === 'aborted by the supervisor' && lookingResult.ticks === 0,
    `Abort during the look-ahead ends the episode before its first tick (${lookingResult.end_reason}, ` +
    `${lookingResult.ticks} ticks, exit ${lookingEnd.code})`);
  check(pageErrors.length === 0, `no errors in the page${pageErrors.length ? ': ' + pageErrors.join(' | ') : ''}`);
  check(foreign.length === 0, `the page asked nothing of any other host${foreign.length ? ': ' + foreign.join(' ') : ''}`);
} catch (e) {
  failures += 1;
  console.log(`FAILED: ${e.message}`);
  if (page) {
    const failure = path.join(workDir, 'console_failure.png');
    await page.screenshot({ path: failure }).catch(() => {});
    const seen = await page.evaluate(() => (typeof S === 'undefined' ? 'no page state'
      : `${S.ticks.length} ticks, last ${JSON.stringify(S.ticks[S.ticks.length - 1] || null).slice(0, 300)}`)).catch(() => '');
    console.log(`the page had: ${seen}; screenshot ${failure}`);
  }
  for (const child of children) if (child.err) console.log(`fras stderr: ${child.err}`);
} finally {
  for (const child of children) if (child.exitCode === null) child.kill('SIGKILL');
  await browser.close();
  fs.rmSync(userDataDir, { recursive: true, force: true });
}
console.log(`${passes} passed, ${failures} failed`);
process.exit(failures ? 1 : 0);
