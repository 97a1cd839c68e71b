// When the analysis module traps (a panic, or its memory run out), it
// cannot go on, and every later call fails. The page must then make the
// workspace again in a fresh worker, from the user's files and settings,
// without the step that trapped. No input is known to trap the module (the
// fuzz targets look for them), so these tests serve a module that traps on
// demand: the page's own module, each Session method wrapped to fail as a
// trapped module does, a WebAssembly.RuntimeError, then "recursive use of
// an object" for every call after it. Needs www/pkg (bash .ci/build-web).

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { canvasInk, readyCount, savedWorkspace, useHarness, waitForRefresh } from './harness.mjs';

const harness = useHarness();

// Appended to the module: `beginFile` of `trap.csv` traps, and so does
// `analyse` while a capture named `trap-analysis.csv` is loaded, and
// `liveFeed` of bytes that hold `TRAP`, and
// `beginFile` of `fragile.csv` in a worker that was not warmed up (one
// made again after a trap, as the page's first worker is warmed up).
const TRAPS = `
{
  let stopped = false;
  let warm = false;
  const real = {};
  for (const name of Object.getOwnPropertyNames(Session.prototype)) {
    const value = Object.getOwnPropertyDescriptor(Session.prototype, name).value;
    if (name === 'constructor' || typeof value !== 'function') continue;
    real[name] = value;
    Session.prototype[name] = function (...args) {
      if (stopped) throw new Error('recursive use of an object detected which would lead to unsafe aliasing in rust');
      if (name === 'warmUp') warm = true;
      const traps = (name === 'beginFile' && (args[0] === 'trap.csv' || (args[0] === 'fragile.csv' && !warm)))
        || (name === 'analyse' && real.captures.call(this).some((c) => c.name === 'trap-analysis.csv'))
        || (name === 'liveFeed' && new TextDecoder().decode(args[0]).includes('TRAP'));
      if (traps) {
        stopped = true;
        throw new WebAssembly.RuntimeError('unreachable');
      }
      return value.apply(this, args);
    };
  }
}
`;

/** A page at 1280×900 with the sample analysed, its module trapping on demand; `init` runs before its scripts. */
async function openPage(init = null) {
  const page = await harness.browser.newPage({ viewport: { width: 1280, height: 900 }, acceptDownloads: true });
  const errors = [];
  page.on('pageerror', (error) => errors.push(error.message));
  if (init) await page.addInitScript(init);
  await page.route('**/pkg/attitude_lab.js', async (route) => {
    const response = await route.fetch();
    await route.fulfill({ response, body: `${await response.text()}\n${TRAPS}`, headers: { 'content-type': 'text/javascript' } });
  });
  await page.goto(harness.base);
  await page.waitForSelector('body[data-ready]');
  return { page, errors };
}

/** The captures' names listed (without the calibration's mark). */
const names = async (page) => (await listed(page)).map(([name]) => name.replace(/ \(calibration\)$/, ''));

/** The captures listed: `[name, meta, role]`. */
const listed = (page) => page.$$eval('#capture-list tbody tr', (rows) => rows.map((r) => [r.querySelector('.name').textContent, r.querySelector('.meta').textContent, r.querySelector('select').value]));

/** Drops `files` (`[{name, text}]`) on the drop zone; waits for the page to settle. */
async function drop(page, files) {
  const previous = await readyCount(page);
  await page.evaluate((list) => {
    const transfer = new DataTransfer();
    for (const { name, text } of list) transfer.items.add(new File([text], name, { type: 'text/csv' }));
    const zone = document.getElementById('drop-zone');
    zone.dispatchEvent(new DragEvent('drop', { dataTransfer: transfer, bubbles: true, cancelable: true }));
  }, files);
  await waitForRefresh(page, previous);
}

/** The messages listed above the captures. */
const messages = (page) => page.$$eval('#file-errors li span', (items) => items.map((i) => i.textContent));

// Four rows the board might send, at rest.
const ROWS = '-26,-18,278,308,-8,-139,-42,39,6,5\n-25,-9,281,308,-8,-139,-41,39,7,32\n-19,-6,275,308,-8,-139,-41,41,8,32\n-22,-12,279,309,-7,-139,-42,40,7,33\n';

test('a trap while a file is read: the other captures, their roles and the settings come back in a fresh worker, and the analysis goes on', async () => {
  const { page, errors } = await openPage();
  await drop(page, [{ name: 'kept.csv', text: ROWS }]);
  // A role and a setting changed by hand, which a fresh worker would not guess.
  let previous = await readyCount(page);
  const last = (await listed(page)).length - 1;
  await page.selectOption(`#capture-list tbody tr:nth-child(${last + 1}) select`, 'interference');
  await waitForRefresh(page, previous);
  previous = await readyCount(page);
  await page.fill('input[name="gyroscope-scale"]', '14.5');
  await page.locator('input[name="accelerometer-scale"]').focus();
  await waitForRefresh(page, previous);
  // And a truth attached by its button (its bytes are sent, not a file).
  previous = await readyCount(page);
  await page.setInputFiles('#capture-list tbody tr:last-child .truth input[type="file"]', { name: 'kept.truth.csv', mimeType: 'text/csv', buffer: Buffer.from('qw,qx,qy,qz\n1,0,0,0\n1,0,0,0\n1,0,0,0\n1,0,0,0\n') });
  await waitForRefresh(page, previous);
  const truth = () => page.textContent('#capture-list tbody tr:last-child .truth');
  assert.match(await truth(), /^truth: kept\.truth\.csv/);
  const before = await listed(page);
  assert.deepEqual(before.at(-1).slice(0, 1).concat(before.at(-1).slice(2)), ['kept.csv', 'interference']);

  await drop(page, [{ name: 'trap.csv', text: ROWS }]);
  // Said once, where it stays.
  assert.deepEqual(await messages(page), ['The analysis module stopped while reading trap.csv (unreachable); a fresh one has read your files again and set your settings again: the workspace is as it was before, without that step.']);
  assert.match(await page.textContent('#status'), /Analysed/);
  assert.deepEqual(await listed(page), before, 'the same captures, rows and roles');
  assert.equal(await page.inputValue('input[name="gyroscope-scale"]'), '14.5');
  assert.match(await truth(), /^truth: kept\.truth\.csv/);
  // The analysis went on in the fresh worker: every chart drawn.
  const ink = await canvasInk(page);
  assert.ok(Object.keys(ink).length >= 6, Object.keys(ink).join(', '));
  for (const [key, { ink: count }] of Object.entries(ink)) assert.ok(count > 2000, `${key} is blank`);

  // And it keeps working: another file is added and analysed.
  await drop(page, [{ name: 'after.csv', text: ROWS }]);
  assert.deepEqual(await names(page), [...before.map(([name]) => name.replace(/ \(calibration\)$/, '')), 'after.csv']);
  assert.match(await page.textContent('#status'), /Analysed/);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a trap in an analysis: the captures come back, nothing is analysed until the user changes something, and removing the capture analyses the rest', async () => {
  const { page, errors } = await openPage();
  const before = await listed(page);
  await drop(page, [{ name: 'trap-analysis.csv', text: ROWS }]);
  const stopped = 'The analysis module stopped while analysing (unreachable); a fresh one has read your files again and set your settings again: the workspace is as it was before.';
  assert.deepEqual(await messages(page), [stopped]);
  assert.equal(await page.textContent('#status'), 'Not analysed: the analysis module stopped (see above). Change a setting, or choose the capture to analyse, to analyse again.');
  assert.deepEqual(await names(page), [...before.map(([name]) => name.replace(/ \(calibration\)$/, '')), 'trap-analysis.csv']);
  assert.equal(await page.$$eval('canvas[data-chart]', (canvases) => canvases.length), 0, 'no charts of an analysis that stopped');

  // A setting changed analyses again, which traps again: the setting, the
  // captures and the message come back.
  let previous = await readyCount(page);
  await page.fill('input[name="gyroscope-scale"]', '14.5');
  await page.locator('input[name="accelerometer-scale"]').focus();
  await waitForRefresh(page, previous);
  assert.deepEqual(await messages(page), [stopped, stopped]);
  assert.match(await page.textContent('#status'), /^Not analysed/);
  assert.equal(await page.inputValue('input[name="gyroscope-scale"]'), '14.5');
  assert.equal((await listed(page)).length, before.length + 1);

  // Removing it analyses the others.
  previous = await readyCount(page);
  await page.click('button[aria-label="remove trap-analysis.csv"]');
  await waitForRefresh(page, previous);
  assert.match(await page.textContent('#status'), /Analysed/);
  assert.deepEqual(await listed(page), before);
  const ink = await canvasInk(page);
  assert.ok(Object.keys(ink).length >= 6, Object.keys(ink).join(', '));
  assert.deepEqual(errors, []);
  await page.close();
});

/** A port that sends what `window.__release(text)` gives it, installed before the page's scripts. */
function installPort() {
  let send = null;
  const waiting = [];
  window.__release = (text) => (send ? send(text) : waiting.push(text));
  class Port {
    async open() {
      this.readable = new ReadableStream({
        start(controller) {
          send = (text) => controller.enqueue(new TextEncoder().encode(text));
          for (const text of waiting.splice(0)) send(text);
        },
      });
    }
    async close() { this.readable = null; }
    getInfo() { return {}; }
  }
  const serial = { requestPort: async () => new Port(), getPorts: async () => [], addEventListener() {}, removeEventListener() {} };
  Object.defineProperty(Navigator.prototype, 'serial', { configurable: true, get: () => serial });
}

// Sixty samples at 30 Hz, a slow turn about z in the magnetometer.
const LIVE_LINES = Array.from({ length: 60 }, (_, i) => `-26,-18,278,${Math.round(308 * Math.cos(i / 30))},${Math.round(308 * Math.sin(i / 30))},-139,-42,39,${6 + (i % 3)},33`);

/** Connects the stub board and starts recording `count` samples as `role`. */
async function startRecording(page, count, role) {
  await page.fill('#record-count', String(count));
  await page.selectOption('#record-role', role);
  await page.click('#connect');
  await page.waitForFunction(() => document.getElementById('live-message').textContent.startsWith('Connected'));
  await page.click('#record-start');
  await page.waitForFunction(() => document.getElementById('live-message').textContent.startsWith('Recording'));
}

/** Waits until capture `named` is listed and the page has settled; returns the text of its download. */
async function recordingText(page, named) {
  await page.waitForFunction((name) => [...document.querySelectorAll('#capture-list .name')].some((n) => n.textContent.replace(/ \(calibration\)$/, '') === name), named, { timeout: 60000 });
  await page.waitForFunction(() => document.body.dataset.ready === document.body.dataset.started);
  const saving = page.waitForEvent('download');
  await page.click(`button[aria-label="download ${named}"]`);
  return readFileSync(await (await saving).path(), 'utf8');
}

/** A recording's rows (its comment lines left out). */
const rowsOf = (text) => text.trim().split('\n').filter((line) => !line.startsWith('#'));

test('a live recording comes back after a trap, the same rows in the same role, and the board still streams into the fresh worker', async () => {
  const { page, errors } = await openPage(installPort);
  const lines = LIVE_LINES;
  await startRecording(page, 50, 'interference');
  await page.evaluate((text) => window.__release(text), `${lines.slice(0, 55).join('\r\n')}\r\n`);
  const named = 'live_interference_1.csv';
  const recorded = await recordingText(page, named);
  assert.deepEqual(rowsOf(recorded), lines.slice(0, 50));
  const before = await listed(page);

  await drop(page, [{ name: 'trap.csv', text: ROWS }]);
  assert.match((await messages(page))[0] ?? '', /^The analysis module stopped while reading trap\.csv \(unreachable\); a fresh one has read your files again/);
  assert.deepEqual(await listed(page), before, 'the same captures, the recording among them in its role');
  assert.equal(await recordingText(page, named), recorded, 'the recording, byte for byte');

  // The stream goes on into the fresh worker: its counters count the lines that come.
  const samples = async () => Number(await page.textContent('[data-counter="samples"]'));
  const counted = await samples();
  await page.evaluate((text) => window.__release(text), `${lines.slice(55).join('\r\n')}\r\n`);
  await page.waitForFunction((at) => Number(document.querySelector('[data-counter="samples"]').textContent) > at, counted, { timeout: 30000 });
  assert.deepEqual(errors, []);
  await page.close();
});

test('a recording in progress when the module traps goes on in the fresh worker: every sample it had, then the rest', async () => {
  const { page, errors } = await openPage(installPort);
  const lines = LIVE_LINES;
  await startRecording(page, 50, 'rest');
  await page.evaluate((text) => window.__release(text), `${lines.slice(0, 20).join('\r\n')}\r\n`);
  await page.waitForFunction(() => document.querySelector('[data-counter="recording"]').textContent === 'recording: 20 / 50 samples', null, { timeout: 30000 });

  await drop(page, [{ name: 'trap.csv', text: ROWS }]);
  assert.deepEqual(await messages(page), ['The analysis module stopped while reading trap.csv (unreachable); a fresh one has read your files again and set your settings again: the workspace is as it was before, without that step.']);
  await page.waitForFunction(() => document.querySelector('[data-counter="recording"]').textContent === 'recording: 20 / 50 samples', null, { timeout: 30000 });
  await page.evaluate((text) => window.__release(text), `${lines.slice(20).join('\r\n')}\r\n`);
  assert.deepEqual(rowsOf(await recordingText(page, 'live_rest_1.csv')), lines.slice(0, 50), 'the samples before the trap and after it, in order');
  assert.equal((await listed(page)).at(-1)[2], 'rest');

  // A chunk that traps is left out; the chunks sent after it, before the
  // fresh worker was ready, are fed to it.
  await page.click('#record-start');
  await page.waitForFunction(() => document.querySelector('[data-counter="recording"]').textContent === 'recording: 0 / 50 samples', null, { timeout: 30000 });
  await page.evaluate((text) => window.__release(text), `${lines.slice(0, 10).join('\r\n')}\r\n`);
  await page.waitForFunction(() => document.querySelector('[data-counter="recording"]').textContent === 'recording: 10 / 50 samples', null, { timeout: 30000 });
  await page.evaluate((rest) => {
    window.__release('TRAP\r\n');
    for (const text of rest) window.__release(text);
  }, lines.slice(10).map((line) => `${line}\r\n`));
  assert.deepEqual(rowsOf(await recordingText(page, 'live_rest_2.csv')), lines.slice(0, 50));
  assert.match((await messages(page)).at(-1), /^The analysis module stopped while reading the board's stream \(unreachable\); a fresh one has read your files again and set your settings again: the workspace is as it was before/);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a saved workspace opened while the board records: the recording goes on into it, and comes back after a trap', async () => {
  const { page, errors } = await openPage(installPort);
  const lines = LIVE_LINES;
  const saved = await savedWorkspace(page);
  await startRecording(page, 30, 'motion');
  await page.evaluate((text) => window.__release(text), `${lines.slice(0, 10).join('\r\n')}\r\n`);
  await page.waitForFunction(() => document.querySelector('[data-counter="recording"]').textContent === 'recording: 10 / 30 samples', null, { timeout: 30000 });
  const previous = await readyCount(page);
  await page.setInputFiles('#workspace-input', { name: 'sample.attitudelab', mimeType: 'text/plain', buffer: saved });
  await waitForRefresh(page, previous);
  await page.evaluate((text) => window.__release(text), `${lines.slice(10, 40).join('\r\n')}\r\n`);
  const recorded = await recordingText(page, 'live_motion_1.csv');
  assert.deepEqual(rowsOf(recorded), lines.slice(0, 30));
  const before = await listed(page);
  await drop(page, [{ name: 'trap.csv', text: ROWS }]);
  assert.deepEqual(await listed(page), before);
  assert.equal(await recordingText(page, 'live_motion_1.csv'), recorded);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a saved workspace opened before a trap comes back as it was opened', async () => {
  const { page, errors } = await openPage();
  const saved = await savedWorkspace(page);
  const sample = await listed(page);
  await drop(page, [{ name: 'dropped.csv', text: ROWS }]);
  const previous = await readyCount(page);
  await page.setInputFiles('#workspace-input', { name: 'sample.attitudelab', mimeType: 'text/plain', buffer: saved });
  await waitForRefresh(page, previous);
  assert.deepEqual(await listed(page), sample);
  await drop(page, [{ name: 'trap.csv', text: ROWS }]);
  assert.match((await messages(page))[0] ?? '', /^The analysis module stopped while reading trap\.csv/);
  assert.deepEqual(await listed(page), sample);
  assert.match(await page.textContent('#status'), /Analysed/);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a change that stops the fresh module too is left out, the rest made again, and the message names it', async () => {
  const { page, errors } = await openPage();
  await page.waitForSelector('body[data-warm]');
  await drop(page, [{ name: 'fragile.csv', text: ROWS }, { name: 'sturdy.csv', text: ROWS }]);
  const before = await names(page);
  assert.deepEqual(before.slice(-2), ['fragile.csv', 'sturdy.csv']);
  await drop(page, [{ name: 'trap.csv', text: ROWS }]);
  assert.deepEqual(await messages(page), ['The analysis module stopped while reading trap.csv (unreachable); a fresh one has read your files again and set your settings again, except fragile.csv (it stopped the module again), without that step.']);
  assert.deepEqual(await names(page), before.filter((name) => name !== 'fragile.csv'));
  assert.match(await page.textContent('#status'), /Analysed/);
  assert.deepEqual(errors, []);
  await page.close();
});
