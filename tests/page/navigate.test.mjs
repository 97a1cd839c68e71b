// Linked time navigation in Chromium: a drag zooms every time chart to one
// range, redrawn at full detail; the wheel zooms about the pointer;
// shift-drag, the arrow keys and a finger pan; a pinch zooms; Escape and a
// double click reset; a cursor at the same time on every time chart with a
// readout in units; the range and cursor survive a settings change and a
// link; the replay moves the cursor and the board in 3D.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { output, readyCount, useHarness, waitForRefresh } from './harness.mjs';

const harness = useHarness();

async function openPage(hash = '') {
  const page = await harness.browser.newPage({ viewport: { width: 1280, height: 800 } });
  const errors = [];
  page.on('pageerror', (error) => errors.push(error.message));
  await page.goto(`${harness.base}${hash}`);
  await page.waitForSelector('body[data-ready]');
  return { page, errors };
}

const view = (page) => page.evaluate(() => JSON.parse(document.body.dataset.view));

/** Waits until the range differs from `previous` and every time chart is drawn for it. */
async function waitForView(page, previous) {
  await page.waitForFunction((before) => {
    const shown = document.body.dataset.view;
    if (!shown || shown === JSON.stringify(before)) return false;
    const [start, end] = JSON.parse(shown);
    return [...document.querySelectorAll('canvas.time')].every((canvas) => (canvas.frames ?? []).length > 0
      && canvas.frames.every((f) => Math.abs(f.start - start) < 1e-9 && Math.abs(f.end - end) < 1e-9));
  }, previous, { timeout: 60000 });
  return view(page);
}

/** The sensors chart's box and its first panel's frame in page pixels, with a time ↔ x mapping. */
async function geometry(page, key = 'sensors') {
  const canvas = page.locator(`canvas[data-chart="${key}"]`);
  await canvas.scrollIntoViewIfNeeded();
  const box = await canvas.boundingBox();
  const { frames, scale } = await canvas.evaluate((c) => ({ frames: c.frames, scale: c.clientWidth / c.width }));
  const f = frames[0];
  const left = box.x + f.left * scale;
  const width = (f.right - f.left) * scale;
  return {
    y: box.y + ((f.top + f.bottom) / 2) * scale,
    x: (t) => left + ((t - f.start) / (f.end - f.start)) * width,
    t: (x) => f.start + ((x - left) / width) * (f.end - f.start),
    frame: f,
  };
}

test('a drag zooms every time chart to one range at full detail, and the cursor and readout follow the pointer', async () => {
  const { page, errors } = await openPage();
  const full = await view(page);
  const g = await geometry(page);
  assert.ok(Math.abs(full[0] - g.frame.start) < 1e-9 && Math.abs(full[1] - g.frame.end) < 1e-9, JSON.stringify({ full, frame: g.frame }));
  const stamps = await page.$$eval('canvas[data-chart]', (cs) => Object.fromEntries(cs.map((c) => [c.dataset.chart, c.dataset.stamp])));

  const [from, to] = [full[0] + 0.3 * (full[1] - full[0]), full[0] + 0.45 * (full[1] - full[0])];
  await page.mouse.move(g.x(from), g.y);
  await page.mouse.down();
  await page.mouse.move(g.x(to), g.y, { steps: 6 });
  await page.mouse.up();
  const zoomed = await waitForView(page, full);
  // The range is the dragged one, to the pixel.
  const pixel = (full[1] - full[0]) / 750;
  assert.ok(Math.abs(zoomed[0] - from) < 2 * pixel && Math.abs(zoomed[1] - to) < 2 * pixel, JSON.stringify({ zoomed, from, to }));
  // Every time chart was redrawn by the worker (new stamps, bitmaps at the
  // canvas's own size: never a stretched picture); the others were not
  // (but the board, drawn at the cursor, which the drag moved).
  const after = await page.$$eval('canvas[data-chart]:not(.board)', (cs) => cs.map((c) => ({
    key: c.dataset.chart, time: c.classList.contains('time'), stamp: c.dataset.stamp, sharp: Math.abs(c.width - Math.round(c.clientWidth * devicePixelRatio)) <= 1,
  })));
  for (const chart of after) {
    assert.equal(chart.stamp !== stamps[chart.key], chart.time, chart.key);
    assert.ok(chart.sharp, `${chart.key} is stretched`);
  }
  assert.match(await page.evaluate(() => decodeURIComponent(location.hash)), /view=[\d.]+\.\.[\d.]+/);

  // The cursor: one line at the same time on every time chart.
  const z = await geometry(page);
  const at = zoomed[0] + 0.4 * (zoomed[1] - zoomed[0]);
  await page.mouse.move(z.x(at), z.y);
  await page.waitForFunction(() => document.body.dataset.cursor);
  const cursor = Number(await page.evaluate(() => document.body.dataset.cursor));
  assert.ok(Math.abs(cursor - at) < 2 * (zoomed[1] - zoomed[0]) / 750, `${cursor} vs ${at}`);
  const lines = await page.$$eval('canvas.time', (cs) => cs.map((c) => {
    const scale = c.clientWidth / c.width;
    const shown = [...c.parentElement.querySelectorAll('.cursor-line')].filter((l) => !l.hidden);
    return shown.map((line, i) => {
      const f = c.frames[i];
      const x = parseFloat(line.style.left) / scale;
      return f.start + ((x - f.left) / (f.right - f.left)) * (f.end - f.start);
    });
  }));
  assert.ok(lines.length >= 3 && lines.every((times) => times.length >= 1), JSON.stringify(lines));
  for (const t of lines.flat()) assert.ok(Math.abs(t - cursor) < 1e-6, `${t} vs ${cursor}`);

  // The readout names every series of the hovered chart, with units.
  const readout = page.locator('canvas[data-chart="sensors"] ~ .chart-overlay .readout');
  await readout.waitFor({ state: 'visible' });
  const text = await readout.innerText();
  assert.match(text, /^t = \d+\.\d{3} s/);
  for (const sensor of ['accelerometer', 'magnetometer', 'gyroscope']) {
    for (const axis of ['x', 'y', 'z']) assert.match(text, new RegExp(`${sensor} ${axis}\\s+-?[\\d.e+-]+\\s+(g|gauss|°/s)`), text);
  }
  const readTime = Number(/^t = ([\d.]+) s/.exec(text)[1]);
  assert.ok(Math.abs(readTime - cursor) < 0.05, `the readout's sample (${readTime} s) is not the one at the cursor (${cursor} s)`);
  await page.locator('section[data-section="sensors"]').screenshot({ path: join(output, 'page-zoomed.png') });

  // Double click: the whole capture again.
  await page.mouse.dblclick(z.x(at), z.y);
  assert.deepEqual(await waitForView(page, zoomed), full);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the wheel, shift-drag, keys and touch zoom and pan; Escape resets', async () => {
  const { page, errors } = await openPage();
  const full = await view(page);
  let g = await geometry(page, 'comparison');

  // The wheel zooms in about the pointer: the time under it stays.
  const at = full[0] + 0.25 * (full[1] - full[0]);
  await page.mouse.move(g.x(at), g.y);
  await page.mouse.wheel(0, -400);
  let shown = await waitForView(page, full);
  assert.ok(shown[1] - shown[0] < 0.75 * (full[1] - full[0]), JSON.stringify(shown));
  g = await geometry(page, 'comparison');
  const under = g.t(g.x(at));
  assert.ok(Math.abs((at - shown[0]) / (shown[1] - shown[0]) - (at - full[0]) / (full[1] - full[0])) < 0.01, `${under}`);

  // Shift-drag pans: same width, earlier by the dragged distance.
  const width = shown[1] - shown[0];
  const start = g.x(shown[0] + 0.6 * width);
  await page.keyboard.down('Shift');
  await page.mouse.move(start, g.y);
  await page.mouse.down();
  await page.mouse.move(start + 150, g.y, { steps: 5 });
  await page.mouse.up();
  await page.keyboard.up('Shift');
  let next = await waitForView(page, shown);
  assert.ok(Math.abs((next[1] - next[0]) - width) < 1e-6 * width, JSON.stringify(next));
  assert.ok(next[0] < shown[0], JSON.stringify({ next, shown }));
  shown = next;

  // Keys, with the chart focused: → pans a tenth, + halves about the middle.
  await page.focus('canvas[data-chart="comparison"]');
  await page.keyboard.press('ArrowRight');
  next = await waitForView(page, shown);
  assert.ok(Math.abs(next[0] - (shown[0] + 0.1 * width)) < 1e-6 * width, JSON.stringify({ next, shown }));
  shown = next;
  await page.keyboard.press('Escape');
  shown = await waitForView(page, shown);
  assert.deepEqual(shown, full);
  await page.keyboard.press('+');
  next = await waitForView(page, shown);
  assert.ok(Math.abs((next[1] - next[0]) - 0.5 * (full[1] - full[0])) < 1e-6, JSON.stringify(next));
  shown = next;

  // Touch: two fingers spread apart zoom in; one finger drags the range.
  g = await geometry(page, 'comparison');
  const touch = (type, id, x) => page.$eval('canvas[data-chart="comparison"]', (canvas, [kind, pointerId, clientX, clientY]) => {
    canvas.dispatchEvent(new PointerEvent(kind, { pointerId, pointerType: 'touch', clientX, clientY, button: 0, buttons: 1, isPrimary: pointerId === 1, bubbles: true }));
  }, [type, id, x, g.y]);
  const middle = g.x((shown[0] + shown[1]) / 2);
  await touch('pointerdown', 1, middle - 40);
  await touch('pointerdown', 2, middle + 40);
  for (let step = 1; step <= 5; step += 1) {
    await touch('pointermove', 1, middle - 40 - 16 * step);
    await touch('pointermove', 2, middle + 40 + 16 * step);
  }
  await touch('pointerup', 1, middle - 120);
  await touch('pointerup', 2, middle + 120);
  next = await waitForView(page, shown);
  const pinched = (next[1] - next[0]) / (shown[1] - shown[0]);
  assert.ok(Math.abs(pinched - 80 / 240) < 0.02, `a pinch from 80 px to 240 px shows ${pinched} of the range`);
  shown = next;
  g = await geometry(page, 'comparison');
  await touch('pointerdown', 3, middle);
  for (let step = 1; step <= 4; step += 1) await touch('pointermove', 3, middle - 30 * step);
  await touch('pointerup', 3, middle - 120);
  next = await waitForView(page, shown);
  assert.ok(next[0] > shown[0] && Math.abs((next[1] - next[0]) - (shown[1] - shown[0])) < 1e-6, JSON.stringify({ next, shown }));
  assert.deepEqual(errors, []);
  await page.close();
});

test('the range and cursor survive a settings change and a link; the replay moves the cursor and the board', async () => {
  const { page, errors } = await openPage();
  const full = await view(page);
  let g = await geometry(page);
  await page.mouse.move(g.x(full[0] + 0.2 * (full[1] - full[0])), g.y);
  await page.mouse.down();
  await page.mouse.move(g.x(full[0] + 0.5 * (full[1] - full[0])), g.y, { steps: 4 });
  await page.mouse.up();
  const zoomed = await waitForView(page, full);
  g = await geometry(page);
  await page.mouse.move(g.x(zoomed[0] + 0.5 * (zoomed[1] - zoomed[0])), g.y);
  await page.waitForFunction(() => document.body.dataset.cursor);

  // A settings change redraws the charts; the range and the cursor stay.
  const ready = await readyCount(page);
  await page.selectOption('select[name="euler"]', '1-2-3');
  await waitForRefresh(page, ready);
  assert.deepEqual(await view(page), zoomed);
  const frames = await page.$eval('canvas[data-chart="comparison"]', (c) => c.frames[0]);
  assert.deepEqual([frames.start, frames.end], zoomed);
  const cursorLines = await page.$$eval('canvas.time', (cs) => cs.filter((c) => [...c.parentElement.querySelectorAll('.cursor-line')].some((l) => !l.hidden)).length);
  assert.ok(cursorLines >= 3, `${cursorLines} charts show the cursor`);

  // The address reopens the same range.
  const hash = await page.evaluate(() => location.hash);
  const { page: linked } = await openPage(hash);
  assert.deepEqual(await view(linked), zoomed);
  await linked.close();

  // The board in 3D, at the cursor; the replay at 4× moves the cursor across the range and redraws it.
  const board = page.locator('canvas[data-chart="board"]');
  await board.scrollIntoViewIfNeeded();
  const speeds = await page.$$eval('.player select[aria-label="replay speed"] option', (os) => os.map((o) => o.textContent));
  assert.deepEqual(speeds, ['1×', '4×']);
  await page.selectOption('.player select[aria-label="replay speed"]', '4');
  await page.selectOption('.player select[aria-label="method shown second"]', 'madgwick');
  await page.waitForFunction(() => /madgwick/.test(document.querySelector('canvas[data-chart="board"]').dataset.stamp ?? ''));
  await page.mouse.move(0, 0);
  const before = Number(await page.evaluate(() => document.body.dataset.cursor));
  const stamp = await board.evaluate((c) => c.dataset.stamp);
  await page.click('.player button[data-role="play"]');
  await page.waitForFunction((t) => Number(document.body.dataset.cursor) > t + 0.5, before, { timeout: 30000 });
  await page.waitForFunction((s) => document.querySelector('canvas[data-chart="board"]').dataset.stamp !== s, stamp);
  await page.click('.player button[data-role="play"]');
  assert.equal(await page.textContent('.player button[data-role="play"]'), 'Play');
  const paused = Number(await page.evaluate(() => document.body.dataset.cursor));
  await page.waitForTimeout(300);
  assert.equal(Number(await page.evaluate(() => document.body.dataset.cursor)), paused, 'the replay went on after Pause');
  assert.ok(paused > before && paused <= zoomed[1] + 1e-9, `${before} → ${paused} in ${zoomed}`);
  await board.screenshot({ path: join(output, 'page-board.png') });
  assert.deepEqual(errors, []);
  await page.close();
});
