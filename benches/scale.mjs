// The scale benchmark: the CLI and the page on generated captures of 1e4,
// 1e5 and 1e6 rows, each next to the pandas + numpy anchor and the authors'
// VQF run in the same minute, and the ratios. Not a test: it prints figures.
// The page is measured twice a size: the file dropped as soon as the page is
// ready (while it still warms up), and dropped two seconds after its warm-up.
//
//   cargo build --release && bash .ci/build-web
//   node benches/scale.mjs [--python PYTHON] [--sizes 10000,100000,1000000]
//
// PYTHON must have numpy and pandas (and vqf for the VQF column):
// `python3 -m venv venv && venv/bin/pip install numpy pandas vqf`.
// The generator and the anchor are read from ../shared/bench.

import { execFileSync, spawnSync } from 'node:child_process';
import { existsSync, mkdirSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { root, startHarness } from '../tests/page/harness.mjs';

const option = (name, fallback) => {
  const at = process.argv.indexOf(name);
  return at > 0 ? process.argv[at + 1] : fallback;
};
const python = option('--python', process.env.PYTHON ?? 'python3');
const sizes = option('--sizes', '10000,100000,1000000').split(',').map(Number);
const shared = resolve(root, '../shared/bench');
const cli = join(root, 'target/release/attitude-lab');
const work = join(tmpdir(), 'attitude-lab-scale');
for (const [path, what] of [[shared, '../shared/bench'], [cli, 'the release CLI (cargo build --release)']]) {
  if (!existsSync(path)) {
    console.error(`missing ${what}: ${path}`);
    process.exit(1);
  }
}
mkdirSync(work, { recursive: true });

const median = (values) => [...values].sort((a, b) => a - b)[Math.floor(values.length / 2)];
const seconds = (start) => Number(process.hrtime.bigint() - start) / 1e9;

/** Wall seconds (median of `runs`) and peak resident MB (from GNU time when present). */
function timeCommand(command, args, runs = 3) {
  const gnuTime = existsSync('/usr/bin/time');
  const walls = [];
  let peakMb = null;
  for (let i = 0; i < runs; i++) {
    const start = process.hrtime.bigint();
    const run = gnuTime
      ? spawnSync('/usr/bin/time', ['-f', '%M', command, ...args], { encoding: 'utf8', maxBuffer: 1 << 26 })
      : spawnSync(command, args, { encoding: 'utf8', maxBuffer: 1 << 26 });
    walls.push(seconds(start));
    if (run.status !== 0) throw new Error(`${command} ${args.join(' ')} failed: ${run.stderr}`);
    if (gnuTime) peakMb = Math.max(peakMb ?? 0, Number(run.stderr.trim().split('\n').at(-1)) / 1024);
  }
  return { wall: median(walls), peakMb };
}

/** The anchor's own figure: its median total over three runs, in s. */
function anchor(file) {
  const out = execFileSync(python, [join(shared, 'numpy_anchor.py'), file], { encoding: 'utf8' });
  return Number(/total ([\d.]+) s/.exec(out)[1]);
}

/** The authors' VQF batch over the same rows (its update time only), in s, or null without vqf. */
function vqfBatch(file) {
  const script = `
import sys, time, numpy as np, pandas as pd
from vqf import VQF
raw = pd.read_csv(sys.argv[1], header=None, engine="c").to_numpy(dtype=np.float64)
gyr = np.ascontiguousarray(raw[:, 6:9] / 14.375 * np.pi / 180)
acc = np.ascontiguousarray(raw[:, 0:3] / 256 * 9.81)
mag = np.ascontiguousarray(raw[:, 3:6] / 1090)
times = []
for _ in range(3):
    start = time.perf_counter()
    VQF(0.01).updateBatch(gyr, acc, mag)
    times.append(time.perf_counter() - start)
print(sorted(times)[1])
`;
  const run = spawnSync(python, ['-c', script, file], { encoding: 'utf8' });
  return run.status === 0 ? Number(run.stdout.trim()) : null;
}

/**
 * Drop → first chart (the raw sensors), drop → TRIAD's chart, drop → every
 * chart, longest main-thread task, wasm memory, redraw after a display
 * change, zoom. The file is dropped as soon as the page is ready, while it
 * still warms up; with `warmed`, two seconds after its warm-up has ended (as
 * a user's file would come), and only the drop's figures are taken.
 */
async function page(browser, base, file, { warmed = false } = {}) {
  const tab = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  // When the sample is first analysed and drawn, in the page's clock (from
  // the start of its loading).
  await tab.addInitScript(() => {
    new MutationObserver((_, observer) => {
      if (!document.body?.dataset.ready) return;
      window.__sampleShown = performance.now();
      observer.disconnect();
    }).observe(document, { attributes: true, subtree: true, attributeFilter: ['data-ready'] });
  });
  await tab.goto(base);
  await tab.waitForSelector('body[data-ready]');
  const sampleShown = (await tab.evaluate(() => window.__sampleShown)) / 1000;
  if (warmed) {
    await tab.waitForSelector('body[data-warm]', { timeout: 600000 });
    // And the browser's compiling of what the warm-up ran.
    await tab.waitForTimeout(2000);
  }
  await tab.evaluate(() => {
    window.__longest = 0;
    new PerformanceObserver((list) => {
      for (const entry of list.getEntries()) window.__longest = Math.max(window.__longest, entry.duration);
    }).observe({ type: 'longtask' });
    // In the page's clock, from the file's arrival (the `change` event a
    // drop or the picker gives; the driver's upload of the file to the
    // browser comes before it and is left out) to the first chart and to
    // the last.
    window.__load = {};
    document.getElementById('file-input').addEventListener('change', () => { window.__load.dropped = performance.now(); }, true);
    new MutationObserver((changes) => {
      if (!window.__load.dropped) return;
      for (const { target, attributeName } of changes) {
        if (target.dataset.chart === 'sensors') window.__load.first ??= performance.now();
        if (target.dataset.chart === 'method-triad') window.__load.triad ??= performance.now();
        if (target === document.body && attributeName === 'data-ready') window.__load.done = performance.now();
        if (target === document.body && attributeName === 'data-read-ahead') window.__load.ahead = performance.now();
      }
    }).observe(document.body, { attributes: true, subtree: true, attributeFilter: ['data-drawn', 'data-ready', 'data-read-ahead'] });
  });
  const ready = () => tab.evaluate(() => Number(document.body.dataset.ready));
  const waitReady = (before) => tab.waitForFunction((b) => {
    const { ready: done, started } = document.body.dataset;
    return Number(done) > b && done === started;
  }, before, { timeout: 600000, polling: 10 });
  const before = await ready();
  const start = process.hrtime.bigint();
  await tab.setInputFiles('#file-input', file);
  await tab.waitForFunction((b) => Number(document.querySelector('canvas[data-chart="sensors"]')?.dataset.drawn) > b, before, { timeout: 600000, polling: 10 });
  const firstChartDriver = seconds(start);
  await waitReady(before);
  const analysedDriver = seconds(start);
  const load = await tab.evaluate(() => window.__load);
  const firstChart = (load.first - load.dropped) / 1000;
  const triadChart = (load.triad - load.dropped) / 1000;
  const analysed = (load.done - load.dropped) / 1000;
  if (warmed) {
    await tab.close();
    return { firstChart, triadChart, analysed };
  }
  const longestMs = await tab.evaluate(() => window.__longest);
  const memoryMb = Number(await tab.evaluate(() => document.body.dataset.memory)) / 2 ** 20;
  // The interactions below are measured once the page has read the other
  // Euler sequence ahead and drawn its charts, while idle (an input before
  // then waits for one method's reading or one chart's drawing at most).
  await tab.waitForFunction(() => document.body.dataset.readAhead === document.body.dataset.ready, null, { timeout: 600000, polling: 10 });
  const readAhead = ((await tab.evaluate(() => window.__load.ahead)) - load.done) / 1000;
  // In the page's own clock, from the input event to the charts shown (the
  // driver's round trips left out): a display-only change, and a zoom to
  // half the capture (the `+` key on a focused chart), first the chart
  // zoomed (it is on screen, so it comes first), then every time chart.
  await tab.evaluate(() => {
    window.__marks = {};
    const mark = (name) => { window.__marks[name] = performance.now(); };
    document.addEventListener('change', () => mark('input'), true);
    document.addEventListener('keydown', () => mark('input'), true);
    new MutationObserver(() => mark('ready')).observe(document.body, { attributes: true, attributeFilter: ['data-ready'] });
    new MutationObserver(() => mark('view')).observe(document.body, { attributes: true, attributeFilter: ['data-view'] });
    const zoomed = document.querySelector('canvas[data-chart="comparison"]');
    new MutationObserver(() => mark('chart')).observe(zoomed, { attributes: true, attributeFilter: ['data-stamp'] });
  });
  const marks = () => tab.evaluate(() => window.__marks);
  const again = await ready();
  await tab.click('input[name="show-trapz"]');
  await waitReady(again);
  const changed = await marks();
  const redraw = (changed.ready - changed.input) / 1000;
  // Each interaction after the page's idle work (reading and drawing the
  // other sequence ahead) is done, as a user's next input would come.
  const idle = () => tab.waitForFunction(() => document.body.dataset.readAhead === document.body.dataset.ready, null, { timeout: 600000, polling: 10 });
  await idle();
  // Another Euler sequence: read ahead already (the same attitudes read as
  // angles, the comparisons after them), so the tables and the charts that
  // show angles are drawn again.
  const sequenceReady = await ready();
  await tab.selectOption('select[name="euler"]', '1-2-3');
  await waitReady(sequenceReady);
  const sequenceMarks = await marks();
  const sequence = (sequenceMarks.ready - sequenceMarks.input) / 1000;
  await idle();
  // And back: that sequence's reading was kept.
  const backReady = await ready();
  await tab.selectOption('select[name="euler"]', '3-2-1');
  await waitReady(backReady);
  const backMarks = await marks();
  const sequenceBack = (backMarks.ready - backMarks.input) / 1000;
  const viewBefore = await tab.evaluate(() => document.body.dataset.view);
  await tab.focus('canvas[data-chart="comparison"]');
  await tab.keyboard.press('+');
  await tab.waitForFunction((old) => {
    const shown = document.body.dataset.view;
    if (!shown || shown === old) return false;
    const [start, end] = JSON.parse(shown);
    return [...document.querySelectorAll('canvas.time')].every((c) => (c.frames ?? []).every((f) => f.start === start && f.end === end));
  }, viewBefore, { timeout: 600000, polling: 10 });
  const zoomMarks = await marks();
  const zoomFirst = (zoomMarks.chart - zoomMarks.input) / 1000;
  const zoom = (zoomMarks.view - zoomMarks.input) / 1000;
  await tab.close();
  return { sampleShown, firstChart, triadChart, analysed, longestMs, memoryMb, readAhead, redraw, sequence, sequenceBack, zoom, zoomFirst, firstChartDriver, analysedDriver };
}

const harness = await startHarness();
const rows = [];
try {
  for (const n of sizes) {
    const file = join(work, `scale_${n}.csv`);
    if (!existsSync(file)) execFileSync(python, [join(shared, 'gen_data.py'), String(n), file, '--no-header'], { stdio: 'ignore' });
    const mb = statSync(file).size / 2 ** 20;
    // Side by side, in the same minute: the machines are shared and noisy.
    const anchorS = anchor(file);
    const vqfS = vqfBatch(file);
    const lean = timeCommand(cli, ['analyze', file, '--methods', 'triad,quat,trapz']);
    const full = timeCommand(cli, ['analyze', file], 1);
    const shown = await page(harness.browser, harness.base, file);
    const warm = await page(harness.browser, harness.base, file, { warmed: true });
    rows.push({ n, mb, anchorS, vqfS, lean, full, shown, warm });
    console.log(`${n} rows (${mb.toFixed(1)} MB): anchor ${anchorS.toFixed(3)} s, VQF batch ${vqfS?.toFixed(3) ?? '–'} s; ` +
      `CLI --methods triad,quat,trapz ${lean.wall.toFixed(3)} s (${(anchorS / lean.wall).toFixed(1)}× the anchor's speed, ${lean.peakMb?.toFixed(0) ?? '?'} MB); ` +
      `CLI every method ${full.wall.toFixed(2)} s (${full.peakMb?.toFixed(0) ?? '?'} MB); ` +
      `page: the sample analysed and drawn ${shown.sampleShown.toFixed(2)} s after the page began to load; ` +
      `first chart ${shown.firstChart.toFixed(2)} s (${shown.firstChartDriver.toFixed(2)} s with the driver's upload), TRIAD's chart ${shown.triadChart.toFixed(2)} s, all ${shown.analysed.toFixed(2)} s (${shown.analysedDriver.toFixed(2)} s) ` +
      `(${((anchorS + (vqfS ?? 0)) / shown.analysed).toFixed(2)}× anchor + VQF), longest main-thread task ${shown.longestMs.toFixed(0)} ms, ` +
      `wasm memory ${shown.memoryMb.toFixed(0)} MB, other sequence read ahead in ${shown.readAhead.toFixed(2)} s, redraw after a display change ${(shown.redraw * 1000).toFixed(0)} ms, ` +
      `another Euler sequence ${(shown.sequence * 1000).toFixed(0)} ms (and back ${(shown.sequenceBack * 1000).toFixed(0)} ms), ` +
      `zoom to half: that chart ${(shown.zoomFirst * 1000).toFixed(0)} ms, every time chart ${(shown.zoom * 1000).toFixed(0)} ms; ` +
      `dropped once warmed up: first chart ${warm.firstChart.toFixed(2)} s, TRIAD's chart ${warm.triadChart.toFixed(2)} s, all ${warm.analysed.toFixed(2)} s ` +
      `(${((anchorS + (vqfS ?? 0)) / warm.analysed).toFixed(2)}× anchor + VQF)`);
  }
} finally {
  await harness.close();
}

console.log('\n| rows | anchor (s) | VQF batch (s) | CLI, 3 methods (s) | ratio | CLI peak (MB) | CLI, all methods (s) | peak (MB) | page first chart (s) | TRIAD chart (s) | page all (s) | longest task (ms) | wasm (MB) | read ahead (s) | redraw (ms) | Euler sequence (ms) | and back (ms) | zoom: that chart (ms) | zoom: every chart (ms) | warmed: first chart (s) | warmed: TRIAD chart (s) | warmed: all (s) |');
console.log('|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|');
for (const r of rows) {
  console.log(`| ${r.n} | ${r.anchorS.toFixed(3)} | ${r.vqfS?.toFixed(3) ?? '–'} | ${r.lean.wall.toFixed(3)} | ${(r.anchorS / r.lean.wall).toFixed(1)}× | ${r.lean.peakMb?.toFixed(0) ?? '–'} | ` +
    `${r.full.wall.toFixed(2)} | ${r.full.peakMb?.toFixed(0) ?? '–'} | ${r.shown.firstChart.toFixed(2)} | ${r.shown.triadChart.toFixed(2)} | ${r.shown.analysed.toFixed(2)} | ${r.shown.longestMs.toFixed(0)} | ${r.shown.memoryMb.toFixed(0)} | ${r.shown.readAhead.toFixed(2)} | ${(r.shown.redraw * 1000).toFixed(0)} | ` +
    `${(r.shown.sequence * 1000).toFixed(0)} | ${(r.shown.sequenceBack * 1000).toFixed(0)} | ${(r.shown.zoomFirst * 1000).toFixed(0)} | ${(r.shown.zoom * 1000).toFixed(0)} | ` +
    `${r.warm.firstChart.toFixed(2)} | ${r.warm.triadChart.toFixed(2)} | ${r.warm.analysed.toFixed(2)} |`);
}
