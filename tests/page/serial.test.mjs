// Live capture in Chromium with a stub navigator.serial whose port streams
// a simulated capture in random chunk sizes at 2000 lines per second or
// more. Needs www/pkg and the CLI (for the simulated source); .ci/test
// builds both first.

import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { cli, output, savedWorkspace, useHarness } from './harness.mjs';

const harness = useHarness();
let sourceLines;
let streamText;
let invalidLines = 0;
let overlongLines = 0;

/** The simulated lab captures, one after another, as the board would send them, with bad lines mixed in. */
function buildStream() {
  const dir = join(output, 'serial-source');
  mkdirSync(dir, { recursive: true });
  execFileSync(cli, ['simulate', '--out', dir, '--seed', '11']);
  sourceLines = ['sim_rest.csv', 'sim_motion.csv', 'sim_clap.csv']
    .flatMap((name) => readFileSync(join(dir, name), 'utf8').trim().split('\n'));
  const junk = ['\u0000\u00ff\u00fe garbage at power-up', '-26,-18,278,308', '1,2,3,4,5,6,7,8,nine,33', '5'.repeat(900)];
  const parts = ['# attitude-lab stream v1 rate_hz=30 baud=115200'];
  sourceLines.forEach((line, i) => {
    if (i % 250 === 7) {
      const bad = junk[((i / 250) | 0) % junk.length];
      parts.push(bad);
      invalidLines += 1;
      if (bad.length > 160) overlongLines += 1;
    }
    parts.push(line);
  });
  streamText = `${parts.join('\r\n')}\r\n`;
}

before(buildStream);

/**
 * Installed before the page's scripts: navigator.serial whose ports stream
 * `window.__stub.text` in random chunks (1 to 700 bytes) at
 * `linesPerSecond`, optionally failing like a pulled cable after
 * `disconnectAtLine` lines, then idling like a quiet board.
 */
function installStubSerial() {
  // `held`: send nothing until `release()`, so a test can start recording
  // first however slowly the machine clicks.
  const stub = { text: '', linesPerSecond: 3000, disconnectAtLine: null, opened: [], sentLines: 0, startedAt: 0, finishedAt: 0, held: false };
  stub.release = () => { stub.held = false; stub.startedAt = performance.now(); };
  window.__stub = stub;
  class StubPort {
    readable = null;
    async open({ baudRate }) {
      stub.opened.push(baudRate);
      const bytes = new TextEncoder().encode(stub.text);
      const lineEnds = [];
      bytes.forEach((b, i) => { if (b === 10) lineEnds.push(i + 1); });
      const cutAt = stub.disconnectAtLine === null ? null : lineEnds[stub.disconnectAtLine - 1] + 17;
      const bytesPerMs = (stub.linesPerSecond * (bytes.length / lineEnds.length)) / 1000;
      let sent = 0;
      stub.sentLines = 0;
      stub.startedAt = performance.now();
      const port = this;
      this.readable = new ReadableStream({
        async pull(controller) {
          // A pull that enqueues nothing is not called again while the
          // page's read waits: wait until bytes are due, then always send.
          const limit = Math.min(bytes.length, cutAt ?? Infinity);
          while (stub.held) await new Promise((done) => setTimeout(done, 5));
          do {
            await new Promise((done) => setTimeout(done, 2));
          } while (sent < limit && (performance.now() - stub.startedAt) * bytesPerMs <= sent);
          // Pull runs once the reader has taken every queued chunk, so failing
          // here loses nothing that was sent (error() discards queued chunks).
          if (cutAt !== null && sent >= cutAt) {
            port.readable = null;
            controller.error(new DOMException('The device has been lost.', 'NetworkError'));
            return;
          }
          const due = Math.min(bytes.length, (performance.now() - stub.startedAt) * bytesPerMs, cutAt ?? Infinity);
          while (sent < due) {
            const size = Math.min(1 + Math.floor(Math.random() * 700), bytes.length - sent, cutAt === null ? Infinity : cutAt - sent);
            controller.enqueue(bytes.slice(sent, sent + size));
            sent += size;
            stub.sentLines = lineEnds.filter((end) => end <= sent).length;
          }
          if (sent >= bytes.length) {
            stub.finishedAt ||= performance.now();
            // A board that stops talking: the read stays pending until cancelled.
            await new Promise(() => {});
          }
        },
      });
    }
    async close() { this.readable = null; }
    getInfo() { return { usbVendorId: 0x2341, usbProductId: 0x0043 }; }
  }
  const serial = { requestPort: async () => new StubPort(), getPorts: async () => [], addEventListener() {}, removeEventListener() {} };
  Object.defineProperty(Navigator.prototype, 'serial', { configurable: true, get: () => serial });
}

async function openPage({ stub = true } = {}) {
  const page = await harness.browser.newPage({ viewport: { width: 1280, height: 900 }, acceptDownloads: true });
  const errors = [];
  page.on('pageerror', (error) => errors.push(error.message));
  if (stub) {
    await page.addInitScript(installStubSerial);
  } else {
    await page.addInitScript(() => { delete Navigator.prototype.serial; });
  }
  await page.goto(harness.base);
  await page.waitForSelector('body[data-ready]');
  return { page, errors };
}

const counter = (page, key) => page.textContent(`[data-counter="${key}"]`);

/** Waits for `condition` in the page; on a timeout, says what the page showed. */
async function waitFor(page, condition, argument) {
  try {
    await page.waitForFunction(condition, argument, { timeout: 30000 });
  } catch (error) {
    const state = await page.evaluate(() => ({
      message: document.getElementById('live-message').textContent,
      status: document.getElementById('status').textContent,
      counters: [...document.querySelectorAll('[data-counter]')].map((d) => `${d.dataset.counter}=${d.textContent}`).join(' '),
      stubSent: window.__stub?.sentLines,
    }));
    throw new Error(`${error.message}\npage state: ${JSON.stringify(state)}`);
  }
}

async function connect(page, { disconnectAtLine = null, held = false, text = streamText } = {}) {
  await page.evaluate(({ text, disconnectAtLine, held }) => Object.assign(window.__stub, { text, disconnectAtLine, held }), { text, disconnectAtLine, held });
  await page.click('#connect');
  await page.waitForFunction(() => document.getElementById('live-message').textContent.startsWith('Connected at 115200 baud'));
}

/** The recorded capture's rows, downloaded from its row in the list. */
async function downloadCapture(page, name) {
  const download = page.waitForEvent('download');
  await page.click(`button[aria-label="download ${name}"]`);
  const file = await download;
  return readFileSync(await file.path(), 'utf8').trim().split('\n');
}

/** Asserts `recorded` is a run of consecutive source lines; returns where it starts. */
function assertContiguousRun(recorded) {
  const starts = sourceLines.flatMap((line, i) => (line === recorded[0] ? [i] : []));
  const start = starts.find((i) => recorded.every((line, k) => sourceLines[i + k] === line));
  assert.notEqual(start, undefined, 'the recorded lines are not a run of the source lines');
  return start;
}

async function inkHash(page, id) {
  return page.evaluate((canvasId) => {
    const canvas = document.getElementById(canvasId);
    // The page shows bitmaps (a bitmaprenderer context): read them through a copy.
    const copy = new OffscreenCanvas(canvas.width, canvas.height).getContext('2d');
    copy.drawImage(canvas, 0, 0);
    const { data } = copy.getImageData(0, 0, canvas.width, canvas.height);
    let hash = 0;
    for (let i = 0; i < data.length; i += 97) hash = (hash * 31 + data[i]) | 0;
    return hash;
  }, id);
}

test('every line arrives, the recording equals the source line for line, and the live plots move', async () => {
  const { page, errors } = await openPage();
  await page.fill('#record-count', '2000');
  await page.selectOption('#record-role', 'motion');
  await connect(page, { held: true });
  await page.click('#record-start');
  await page.evaluate(() => window.__stub.release());

  await page.waitForFunction(() => document.getElementById('live-section').hidden === false);
  await page.waitForFunction(() => Number(document.querySelector('[data-counter="samples"]').textContent) > 300);
  const first = await inkHash(page, 'live-attitude');
  await page.waitForTimeout(250);
  const second = await inkHash(page, 'live-attitude');
  assert.notEqual(first, second, 'the live attitude plot did not change while data arrived');
  // The board in 3D follows the live attitude.
  const boardBefore = await inkHash(page, 'live-board');
  await page.waitForTimeout(250);
  assert.notEqual(await inkHash(page, 'live-board'), boardBefore, 'the live board did not move while data arrived');

  // The 2000-sample recording is added to the captures by itself.
  await waitFor(page, () => [...document.querySelectorAll('#capture-list .name')].some((n) => n.textContent === 'live_motion_1.csv'));
  const role = await page.$eval('button[aria-label="download live_motion_1.csv"]', (b) => b.closest('tr').querySelector('select').value);
  assert.equal(role, 'motion');

  // Everything the stub sent arrives: every valid line, every bad one counted.
  await waitFor(page, (total) => Number(document.querySelector('[data-counter="samples"]').textContent) === total, sourceLines.length);
  assert.equal(await counter(page, 'invalid'), `${invalidLines} (${overlongLines} overlong)`);
  assert.match(await counter(page, 'stream'), /^attitude-lab stream v1 rate_hz=30/);
  const stub = await page.evaluate(() => ({ ...window.__stub, text: undefined }));
  const rate = (stub.sentLines / (stub.finishedAt - stub.startedAt)) * 1000;
  console.log(`# the stub port sent ${stub.sentLines} lines at ${Math.round(rate)} lines/s; the page drew ${await counter(page, 'frames-per-second')} live frames/s`);
  // The rate is reported, not asserted: on a busy machine the page's
  // analysis of the finished recording competes with the stream.
  assert.deepEqual(stub.opened, [115200]);

  const recorded = await downloadCapture(page, 'live_motion_1.csv');
  assert.match(recorded[0], /^# attitude-lab stream v1/);
  const rows = recorded.slice(1);
  assert.equal(rows.length, 2000);
  assertContiguousRun(rows);

  // The recording analyses like any capture.
  await page.waitForFunction(() => /Analysed live_motion_1\.csv/.test(document.getElementById('status').textContent));
  await page.click('#disconnect');
  await page.waitForFunction(() => document.getElementById('live-message').textContent === 'Disconnected.');
  assert.equal(await page.isEnabled('#connect'), true);
  await page.screenshot({ path: join(output, 'page-live.png') });
  assert.deepEqual(errors, []);
  await page.close();
});

test('a stream whose last column holds timestamps (another sketch\'s millis()) is read as timestamps', async () => {
  const { page, errors } = await openPage();
  let time = 40000;
  const lines = sourceLines.slice(0, 600).map((line) => {
    const cut = line.lastIndexOf(',');
    time += Number(line.slice(cut + 1));
    return `${line.slice(0, cut)},${time}`;
  });
  await connect(page, { text: `${lines.join('\r\n')}\r\n` });
  await waitFor(page, () => Number(document.querySelector('[data-counter="samples"]').textContent) >= 600);
  // The simulated board's 30 Hz, and where it comes from; read as
  // intervals, these would be under 0.1 Hz.
  const rate = await counter(page, 'sample-rate');
  assert.match(rate, /^\d+\.\d Hz \(times from timestamps\)$/);
  assert.ok(Math.abs(parseFloat(rate) - 30.3) < 1.5, rate);
  await page.click('#disconnect');
  assert.deepEqual(errors, []);
  await page.close();
});

test('a disconnect in the middle keeps the part already recorded, and connecting again works', async () => {
  const { page, errors } = await openPage();
  await page.fill('#record-count', '0');
  await page.selectOption('#record-role', 'rest');
  await connect(page, { disconnectAtLine: 1500, held: true });
  await page.click('#record-start');
  // Until Stop: at most what the page's room for captures holds, which the counter shows too.
  await waitFor(page, () => document.getElementById('live-message').textContent.startsWith('Recording'));
  const most = /^Recording until Stop \(at most (\d+) samples: the page's room for captures\)…$/.exec(await page.textContent('#live-message'));
  assert.ok(most && Number(most[1]) > 1e6, await page.textContent('#live-message'));
  await page.waitForFunction((n) => document.querySelector('[data-counter="recording"]').textContent === `recording: 0 / ${n} samples`, most[1]);
  await page.evaluate(() => window.__stub.release());
  await waitFor(page, () => /board was disconnected/.test(document.getElementById('live-message').textContent));
  const message = await page.textContent('#live-message');
  assert.match(message, /The board was disconnected \(The device has been lost\.\): recorded live_rest_1\.csv \((\d+) samples\)/);
  const rows = (await downloadCapture(page, 'live_rest_1.csv')).slice(1);
  const start = assertContiguousRun(rows);
  // Every sample line before the cut arrived, and the recording ends with the last of them.
  const beforeCut = streamText.split('\r\n').slice(0, 1500).filter((line) => /^(-?\d+,){9}\d+$/.test(line)).length;
  assert.equal(Number(await counter(page, 'samples')), beforeCut);
  assert.equal(start + rows.length, beforeCut);
  assert.equal(await page.isEnabled('#connect'), true);

  // Connect again: a fresh stream, counters from zero.
  await connect(page);
  await page.waitForFunction(() => Number(document.querySelector('[data-counter="samples"]').textContent) > 100);
  assert.equal(await page.evaluate(() => window.__stub.opened.length), 2);
  await page.click('#disconnect');
  await page.waitForFunction(() => document.getElementById('live-message').textContent === 'Disconnected.');
  // The counts stay; the stream is no longer waited for (nor said to stall).
  assert.equal(await counter(page, 'stream'), 'disconnected');
  assert.equal(await page.evaluate(() => document.querySelector('[data-counter="stream"]').classList.contains('error')), false);
  assert.ok(Number(await counter(page, 'samples')) > 100);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a board reset mid-stream starts a new segment, the recording keeps every sample with a note, and a quiet board is reported', async () => {
  const { page, errors } = await openPage();
  await page.fill('#record-count', '0');
  await page.selectOption('#record-role', 'motion');
  const header = '# attitude-lab stream v1 rate_hz=30 baud=115200';
  const first = sourceLines.slice(0, 400);
  const second = sourceLines.slice(400, 900);
  const text = `${[header, ...first, header, ...second].join('\r\n')}\r\n`;
  await connect(page, { held: true, text });
  await page.click('#record-start');
  await page.evaluate(() => window.__stub.release());
  await waitFor(page, (total) => Number(document.querySelector('[data-counter="samples"]').textContent) === total, first.length + second.length);
  await waitFor(page, () => /The board restarted .*segment 2 begins/.test(document.getElementById('live-message').textContent));
  assert.match(await counter(page, 'stream'), /segment 2|stalled/);
  // The stub has sent everything and goes quiet: after 3 s the panel says so.
  await waitFor(page, () => /^stalled: no data for \d+ s/.test(document.querySelector('[data-counter="stream"]').textContent));
  await page.click('#record-stop');
  await waitFor(page, () => [...document.querySelectorAll('#capture-list .name')].some((n) => n.textContent === 'live_motion_1.csv'));
  const recorded = await downloadCapture(page, 'live_motion_1.csv');
  const rows = recorded.filter((line) => !line.startsWith('#'));
  assert.deepEqual(rows, [...first, ...second]);
  assert.ok(recorded.some((line) => /^# board reset after 400 recorded samples: stream segment 2 begins here/.test(line)), recorded.slice(0, 3).join('\n'));
  await page.click('#disconnect');
  assert.deepEqual(errors, []);
  await page.close();
});

test('leaving the page asks first while a live recording is in progress or held in it only, and not once it is downloaded', async () => {
  const { page, errors } = await openPage();
  await page.fill('#record-count', '100');
  await page.selectOption('#record-role', 'rest');
  await connect(page, { held: true });
  const asked = [];
  page.on('dialog', (dialog) => {
    asked.push(dialog.type());
    dialog.dismiss();
  });
  const home = page.url();
  await page.click('#record-start');
  await waitFor(page, () => document.getElementById('live-message').textContent.startsWith('Recording'));
  // Recording: leaving is asked about, and staying keeps the recording going.
  await assert.rejects(page.goto('about:blank'), /ERR_ABORTED/);
  assert.deepEqual(asked, ['beforeunload']);
  assert.equal(page.url(), home);
  await page.evaluate(() => window.__stub.release());
  await waitFor(page, () => [...document.querySelectorAll('#capture-list .name')].some((n) => n.textContent.startsWith('live_rest_1.csv')));
  assert.match(await page.textContent('#live-message'), /kept in this page only: download it \(CSV\) or save the workspace to keep it/);
  await page.click('#disconnect');
  // Held in the page: leaving is asked about, and staying keeps the page and its recording.
  await assert.rejects(page.goto('about:blank'), /ERR_ABORTED/);
  assert.deepEqual(asked, ['beforeunload', 'beforeunload']);
  assert.equal(page.url(), home);
  // Downloaded, it is on disk: leaving asks nothing.
  const rows = (await downloadCapture(page, 'live_rest_1.csv')).filter((line) => !line.startsWith('#'));
  assert.equal(rows.length, 100);
  await page.goto('about:blank');
  assert.deepEqual(asked, ['beforeunload', 'beforeunload']);
  assert.deepEqual(errors, []);
  await page.close();
});

test('opening a saved workspace asks first when it would replace a live recording held in the page only', async () => {
  const { page, errors } = await openPage();
  // A saved workspace: the sample's, from the page's own button.
  const saved = await savedWorkspace(page);
  await page.fill('#record-count', '100');
  await page.selectOption('#record-role', 'rest');
  await connect(page, { held: true });
  await page.click('#record-start');
  await page.evaluate(() => window.__stub.release());
  const recorded = () => page.$$eval('#capture-list .name', (names) => names.some((n) => n.textContent.startsWith('live_rest_1.csv')));
  await waitFor(page, () => [...document.querySelectorAll('#capture-list .name')].some((n) => n.textContent.startsWith('live_rest_1.csv')));
  await page.click('#disconnect');
  const asked = [];
  let answer = false;
  page.on('dialog', (dialog) => {
    asked.push(dialog.message());
    if (answer) dialog.accept();
    else dialog.dismiss();
  });
  const open = async () => {
    const previous = await page.evaluate(() => Number(document.body.dataset.ready));
    await page.setInputFiles('#workspace-input', { name: 'sample.attitudelab', mimeType: 'text/plain', buffer: saved });
    await page.waitForFunction((b) => Number(document.body.dataset.ready) > b && document.body.dataset.ready === document.body.dataset.started, previous);
  };
  // Declined: nothing replaced, and the page says why.
  await open();
  assert.equal(asked.length, 1);
  assert.match(asked[0], /^sample\.attitudelab is a saved workspace: opening it replaces every capture here, and the live recordings held in this page only \(live_rest_1\.csv\) would be lost\. Open it anyway\?$/);
  assert.equal(await recorded(), true);
  assert.match((await page.$$eval('#file-errors li span', (items) => items.map((i) => i.textContent))).join('\n'), /sample\.attitudelab was not opened/);
  // Accepted: the workspace replaces the captures, and nothing is left to ask about.
  answer = true;
  await open();
  assert.equal(asked.length, 2);
  assert.equal(await recorded(), false);
  await page.goto('about:blank');
  assert.equal(asked.length, 2);
  assert.deepEqual(errors, []);
  await page.close();
});

test('without Web Serial the page says why and keeps working', async () => {
  const { page, errors } = await openPage({ stub: false });
  assert.equal(await page.isDisabled('#connect'), true);
  assert.match(await page.textContent('#serial-support'), /no Web Serial.*Chrome and Edge/);
  assert.match(await page.textContent('#status'), /Analysed sim_motion\.csv/);
  assert.deepEqual(errors, []);
  await page.close();
});
