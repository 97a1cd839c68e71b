// The page itself in Debian's Chromium, driven by playwright-core, served
// over http on 127.0.0.1. Needs www/pkg (bash .ci/build-web) and the CLI
// binary (cargo build); .ci/test runs both first.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { canvasInk, cli, dropFiles, output, readyCount, root, useHarness, tableRows, waitForRefresh } from './harness.mjs';

const realData = resolve(root, '../shared/data/ufabc-lab4');

const harness = useHarness();

/** A page at 1280×800 with the sample analysed. */
async function openPage() {
  const page = await harness.browser.newPage({ viewport: { width: 1280, height: 800 }, acceptDownloads: true });
  const errors = [];
  page.on('pageerror', (error) => errors.push(error.message));
  page.on('console', (message) => { if (message.type() === 'error') errors.push(message.text()); });
  await page.goto(harness.base);
  await page.waitForSelector('body[data-ready]');
  return { page, errors };
}

async function assertEveryCanvasDrawn(page, label) {
  const ink = await canvasInk(page);
  assert.ok(Object.keys(ink).length >= 6, `${label}: ${Object.keys(ink)}`);
  for (const [key, { ink: count, width, cssWidth }] of Object.entries(ink)) {
    assert.ok(count > 2000, `${label}: chart ${key} is blank (${count} inked pixels)`);
    assert.equal(width, Math.round(cssWidth * 1), `${label}: chart ${key} not sized to its box`);
  }
}

test('the sample is analysed on first open, with every plot drawn and nothing fetched from elsewhere', async () => {
  const { page, errors } = await openPage();
  assert.match(await page.textContent('#status'), /Analysed sim_motion\.csv \(corrected preset\); 4 captures loaded/);
  const names = await page.$$eval('#capture-list tbody .name', (cells) => cells.map((c) => c.textContent));
  assert.deepEqual(names, ['sim_rest.csv (calibration)', 'sim_phone.csv', 'sim_clap.csv', 'sim_motion.csv']);
  const roles = await page.$$eval('#capture-list tbody select', (selects) => selects.map((s) => s.value));
  assert.deepEqual(roles, ['rest', 'interference', 'interference', 'motion']);
  await assertEveryCanvasDrawn(page, 'sample');
  const alignment = await page.textContent('table[data-table="alignment"] + .note');
  assert.match(alignment, /The axis maps agree with the gyroscope/);
  assert.equal((await tableRows(page, 'interference-summary')).length, 3);

  // Each chart exports as a PNG; the summary as text.
  let download = page.waitForEvent('download');
  await page.click('button[aria-label="download the Comparison chart as PNG"]');
  let file = await download;
  assert.equal(file.suggestedFilename(), 'sim_motion_comparison.png');
  const png = readFileSync(await file.path());
  assert.deepEqual([...png.subarray(1, 4)], [0x50, 0x4e, 0x47], 'a PNG file');
  assert.ok(png.length > 10000, `${png.length} bytes`);
  download = page.waitForEvent('download');
  await page.click('#export-summary');
  file = await download;
  assert.equal(file.suggestedFilename(), 'sim_motion_summary.txt');
  assert.match(readFileSync(await file.path(), 'utf8'), /Table 4\.1 {2}TRIAD vs trapezoid/);
  assert.deepEqual(errors, []);
  assert.ok(harness.requested.every((path) => !path.startsWith('http')), 'only the page\'s own files are requested');
  await page.close();
});

test('on a high-density screen every canvas has device pixels, with text and lines at their CSS size', async () => {
  const page = await harness.browser.newPage({ viewport: { width: 1280, height: 800 }, deviceScaleFactor: 2 });
  await page.goto(harness.base);
  await page.waitForSelector('body[data-ready]');
  const sizes = await page.$$eval('canvas[data-chart]', (canvases) => canvases.map((c) => [c.width, c.height, c.clientWidth, c.clientHeight]));
  assert.ok(sizes.length >= 6);
  for (const [width, height, cssWidth, cssHeight] of sizes) {
    assert.equal(width, Math.round(cssWidth * 2));
    assert.equal(height, Math.round(cssHeight * 2));
  }
  // The same chart at twice the pixels holds about four times the ink: the
  // drawing scaled with the ratio rather than shrinking into a corner.
  const ink = (await canvasInk(page)).comparison.ink;
  const single = await openPage();
  const inkAtOne = (await canvasInk(single.page)).comparison.ink;
  assert.ok(ink > 2.5 * inkAtOne && ink < 6 * inkAtOne, `${ink} inked pixels at 2×, ${inkAtOne} at 1×`);
  await single.page.close();
  await page.close();
});

test('every control is reachable by keyboard', async () => {
  const { page } = await openPage();
  const reached = new Set();
  for (let i = 0; i < 80; i += 1) {
    await page.keyboard.press('Tab');
    reached.add(await page.evaluate(() => document.activeElement?.id || document.activeElement?.name || document.activeElement?.getAttribute('aria-label')));
  }
  for (const control of ['choose-files', 'load-sample', 'preset', 'calibration', 'accelerometer-map', 'gyroscope-scale', 'euler', 'show-strapdown', 'export-results', 'export-summary']) {
    assert.ok(reached.has(control), `${control} not reached; reached ${[...reached].join(', ')}`);
  }
  await page.close();
});

test('the real captures in both presets match the CLI, export their results, and the screenshot is saved', async (t) => {
  if (!existsSync(realData)) {
    t.skip(`${realData} is absent`);
    return;
  }
  const { page, errors } = await openPage();
  const files = ['data_parada.txt', 'data_cel.txt', 'data_palmas.txt', 'data_mov.txt']
    .map((name) => ({ name, text: readFileSync(join(realData, name), 'utf8') }));
  await dropFiles(page, files);

  const roles = await page.$$eval('#capture-list tbody tr', (rows) => rows.map((r) => [r.querySelector('.name').textContent, r.querySelector('select').value]));
  // The dropped rest capture, being the latest, calibrates the dropped motion.
  assert.deepEqual(roles.slice(4), [['data_parada.txt (calibration)', 'rest'], ['data_cel.txt', 'interference'], ['data_palmas.txt', 'interference'], ['data_mov.txt', 'motion']]);
  assert.match(await page.textContent('#status'), /Analysed data_mov\.txt/);

  // data_parada.txt as calibration, by the settings control.
  let previous = await readyCount(page);
  await page.selectOption('select[name="calibration"]', { label: 'data_parada.txt' });
  await waitForRefresh(page, previous);

  const cliText = execFileSync(cli, ['analyze', join(realData, 'data_mov.txt'), '--calibration', join(realData, 'data_parada.txt')], { encoding: 'utf8' });
  const cliRow = (label) => cliText.split('\n').find((line) => line.trim().startsWith(label))?.trim().split(/\s{2,}/);
  for (const [id, label] of [['report-triad', 'θ (theta)'], ['report-quaternion', 'ψ (psi)']]) {
    const rows = await tableRows(page, id);
    const pageRow = rows.find((row) => row[0] === label);
    // The CLI's Table 4.1 comes first in its output; 4.2 is its second such row.
    const cliRows = cliText.split('\n').filter((line) => line.trim().startsWith(label)).map((line) => line.trim().split(/\s{2,}/));
    const cliMatch = id === 'report-triad' ? cliRows[0] : cliRows[1];
    assert.deepEqual(pageRow, cliMatch, `${id} ${label}`);
  }
  // The lab report's reference value, calibrated on data_parada.txt.
  const triadTheta = (await tableRows(page, 'report-triad'))[0][1];
  assert.ok(Math.abs(Number(triadTheta) - 2.38202) < 1e-4, triadTheta);
  const configured = (await tableRows(page, 'alignment')).find((row) => row[0] === 'configured');
  assert.deepEqual(configured, cliRow('configured'));
  const metricsTriad = (await tableRows(page, 'metrics')).find((row) => row[0] === 'TRIAD');
  assert.deepEqual(metricsTriad, cliRow('TRIAD'));
  // The calibration capture's Allan deviation, as `attitude-lab allan` prints it.
  const allanText = execFileSync(cli, ['allan', join(realData, 'data_parada.txt')], { encoding: 'utf8' }).split('\n');
  const allanRows = allanText.slice(2, allanText.findIndex((line) => line.startsWith('Noise figures'))).map((line) => line.trim().split(/\s{2,}/));
  assert.equal(allanRows.length, 9);
  assert.deepEqual(await tableRows(page, 'allan'), allanRows);
  await assertEveryCanvasDrawn(page, 'real, corrected');

  // The corrected results CSV.
  let download = page.waitForEvent('download');
  await page.click('#export-results');
  let file = await download;
  assert.equal(file.suggestedFilename(), 'data_mov_corrected_results.csv');
  let csv = readFileSync(await file.path(), 'utf8').trim().split('\n');
  assert.equal(csv.length, 1001);
  // The CLI's columns: every method of the core's table, the best first.
  const cliCorrected = join(output, 'cli_corrected.csv');
  execFileSync(cli, ['analyze', join(realData, 'data_mov.txt'), '--calibration', join(realData, 'data_parada.txt'), '--out', cliCorrected]);
  assert.equal(csv[0], readFileSync(cliCorrected, 'utf8').split('\n')[0]);
  writeFileSync(join(output, 'data_mov_corrected_results.csv'), csv.join('\n'));

  await page.screenshot({ path: join(output, 'page-corrected.png'), fullPage: true });

  // The report preset: its own charts, and its results as the CLI writes them.
  previous = await readyCount(page);
  await page.selectOption('select[name="preset"]', 'report');
  await waitForRefresh(page, previous);
  const keys = await page.$$eval('canvas[data-chart]', (canvases) => canvases.map((c) => c.dataset.chart));
  assert.deepEqual(keys, ['sensors', 'report-triad', 'report-trapz', 'report-quat', 'comparison', 'interference', 'allan']);
  await assertEveryCanvasDrawn(page, 'real, report');
  download = page.waitForEvent('download');
  await page.click('#export-results');
  file = await download;
  csv = readFileSync(await file.path(), 'utf8');
  const cliCsv = join(output, 'cli_report.csv');
  execFileSync(cli, ['analyze', join(realData, 'data_mov.txt'), '--calibration', join(realData, 'data_parada.txt'), '--preset', 'report', '--out', cliCsv]);
  // Same columns and rows; values equal to 1e-9 (wasm's libm and the
  // system's may differ in the last bit of acos and cos).
  const pageRows = csv.trim().split('\n');
  const cliRows = readFileSync(cliCsv, 'utf8').trim().split('\n');
  assert.equal(pageRows[0], cliRows[0]);
  assert.equal(pageRows.length, cliRows.length);
  for (let i = 1; i < pageRows.length; i += 1) {
    const a = pageRows[i].split(',').map(Number);
    const b = cliRows[i].split(',').map(Number);
    a.forEach((value, k) => assert.ok(Math.abs(value - b[k]) <= 1e-9 * Math.max(1, Math.abs(b[k])), `row ${i}, column ${k}: ${value} vs ${b[k]}`));
  }
  await page.screenshot({ path: join(output, 'page-report.png'), fullPage: true });
  assert.deepEqual(errors, []);
  await page.close();
});

test('a results file the browser cannot keep is an error that names the command line, and no download is offered', async () => {
  const { page, errors } = await openPage();
  const downloads = [];
  page.on('download', (file) => downloads.push(file.suggestedFilename()));
  // As Chromium's private window does past some 2 GB of Blobs: each Blob
  // is made without an error and cannot be read back.
  const analysis = page.workers().find((worker) => worker.url().endsWith('/worker.js'));
  assert.ok(analysis, `the analysis worker among ${page.workers().map((worker) => worker.url())}`);
  await analysis.evaluate(() => {
    globalThis.keptArrayBuffer = Blob.prototype.arrayBuffer;
    Blob.prototype.arrayBuffer = () => Promise.reject(new DOMException('The blob could not be read.', 'NotReadableError'));
  });
  await page.click('#export-results');
  await page.waitForSelector('#status.error');
  assert.match(await page.textContent('#status'), /^The results file \(\d+ MB so far\) is more than this browser can keep for a download .* with the command line instead, which has no such limit: attitude-lab analyze sim_motion\.csv --calibration sim_rest\.csv --out sim_motion_corrected_results\.csv$/);
  // Once Blobs read back again, the same button writes the file.
  await analysis.evaluate(() => {
    Blob.prototype.arrayBuffer = globalThis.keptArrayBuffer;
  });
  const download = page.waitForEvent('download');
  await page.click('#export-results');
  const file = await download;
  assert.match(await page.textContent('#status'), /^Wrote sim_motion_corrected_results\.csv\./);
  assert.deepEqual(downloads, [file.suggestedFilename()]);
  assert.ok(readFileSync(await file.path(), 'utf8').split('\n').length > 1000);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a bad file shows its error beside the captures, and the others stay loaded', async () => {
  const { page, errors } = await openPage();
  await dropFiles(page, [
    { name: 'broken.csv', text: '1,2,3,4,5,6,7,8,9,33\n1,2,3,4,5,6,7,x8,9,33\n' },
    { name: 'good.csv', text: '-26,-18,278,308,-8,-139,-42,39,6,5\n-25,-9,281,308,-8,-139,-41,39,7,32\n-19,-6,275,308,-8,-139,-41,41,8,32\n' },
  ]);
  const messages = await page.$$eval('#file-errors li span', (items) => items.map((i) => i.textContent));
  assert.deepEqual(messages, ['broken.csv: line 2, column 8 (gy): expected a number, found `x8`']);
  const names = await page.$$eval('#capture-list tbody .name', (cells) => cells.map((c) => c.textContent));
  assert.equal(names.length, 5);
  // The user's capture is analysed, on itself: the sample's rest capture
  // is another board's.
  assert.deepEqual(names, ['sim_rest.csv', 'sim_phone.csv', 'sim_clap.csv', 'sim_motion.csv', 'good.csv']);
  assert.match(await page.textContent('#status'), /Analysed good\.csv/);
  // A bad setting is refused with a message; the old value and the analysis stay.
  const previous = await readyCount(page);
  await page.fill('input[name="accelerometer-map"]', 'x,x,z');
  await page.locator('input[name="gyroscope-scale"]').focus();
  await waitForRefresh(page, previous);
  assert.match(await page.textContent('#settings-error'), /axis map/);
  assert.equal(await page.inputValue('input[name="accelerometer-map"]'), '(x, -y, -z)');
  assert.match(await page.textContent('#status'), /Analysed/);
  assert.deepEqual(errors, []);
  await page.close();
});

test('hostile files each get a clear message, and every other capture stays', async () => {
  const { page, errors } = await openPage();
  const rest = '-26,-18,278,308,-8,-139,-42,39,6,33\n';
  const utf16 = [0xff, 0xfe, ...[...rest.repeat(3)].flatMap((c) => [c.charCodeAt(0), 0])];
  const binary = Array.from({ length: 3000 }, (_, i) => (i * 37) % 256);
  const impossible = rest.repeat(10) + '-26,2147483648,278,308,-8,-139,-42,39,6,33\n';
  const slowClock = rest.repeat(20) + '-26,-18,278,308,-8,-139,-42,39,6,1e23\n' + rest.repeat(20);
  // Read as it comes (over 4096 bytes): the line still named.
  const late = rest.repeat(2499) + '-26,-18,278,308,-8,-139,-42,3 9,6,33\n' + rest.repeat(500);
  await dropFiles(page, [
    { name: 'empty.csv', text: '' },
    { name: 'binary.csv', bytes: binary },
    { name: 'utf16.csv', bytes: utf16 },
    { name: 'long.csv', text: `1,2,3,4,5,6,7,8,${'9'.repeat(10_000_000)},33\n` },
    // Two million fields on one line, which split would have run the module out of memory.
    { name: 'commas.csv', text: `${rest}${','.repeat(2_000_000)}\n${rest}` },
    { name: 'impossible.csv', text: impossible },
    { name: 'clock.csv', text: slowClock },
    { name: 'late.csv', text: late },
  ]);
  const messages = await page.$$eval('#file-errors li span', (items) => items.map((i) => i.textContent));
  assert.equal(messages.length, 7, messages.join('\n'));
  const expect = [
    ['empty.csv', /no samples found/],
    ['binary.csv', /binary data/],
    ['utf16.csv', /UTF-16/],
    ['long.csv', /line 1: the line is longer than the 64 KB a line may take/],
    ['commas.csv', /line 2: the line is longer than the 64 KB a line may take/],
    ['impossible.csv', /line 11, column 2 \(ay\): `2147483648` is not a reading the ADXL345 can output/],
    ['late.csv', /line 2500, column 8 \(gy\): expected a number, found `3 9`/],
  ];
  for (const [name, pattern] of expect) {
    const message = messages.find((m) => m.startsWith(`${name}:`));
    assert.ok(message, `no message for ${name}: ${messages.join(' | ')}`);
    assert.match(message, pattern);
    assert.ok(message.length < 300 && !message.includes('\0'), `${name}: ${message.length} characters`);
  }
  // The interval of 1e23 ms loads with a warning naming its line, and the capture keeps its length in time.
  const clock = page.locator('#capture-list tbody tr', { hasText: 'clock.csv' });
  assert.match(await clock.locator('.warnings').textContent(), /clock\.csv: line 21: an interval of `1e23` ms/);
  assert.match(await clock.locator('.meta').textContent(), /41 rows · 30\.3 Hz · 1\.3 s/);
  const names = await page.$$eval('#capture-list tbody .name', (cells) => cells.map((c) => c.textContent));
  assert.equal(names.length, 5, names.join(', '));
  assert.deepEqual(errors, []);
  await page.close();
});

test('a 100,000-row capture is analysed and drawn, the smoother in a second worker, and the page keeps answering', async () => {
  const { page, errors } = await openPage();
  // The simulated motion capture, downloaded from its row in the lab's format…
  const download = page.waitForEvent('download');
  await page.click('button[aria-label="download sim_motion.csv"]');
  const file = await download;
  assert.equal(file.suggestedFilename(), 'sim_motion.csv');
  const lines = readFileSync(await file.path(), 'utf8').trim().split('\n');
  assert.equal(lines.length, 1000);
  assert.ok(lines.every((line) => /^(-?\d+,){9}\d+$/.test(line)), 'integer counts, ten columns');
  // …repeated to 100 000 rows (the intervals keep time running on).
  const big = Array.from({ length: 100000 }, (_, i) => lines[i % lines.length]).join('\n');
  await page.evaluate(() => {
    window.__longest = 0;
    new PerformanceObserver((list) => {
      for (const entry of list.getEntries()) window.__longest = Math.max(window.__longest, entry.duration);
    }).observe({ type: 'longtask', buffered: false });
    // Every status the page shows while it works.
    window.__statuses = [];
    const status = document.getElementById('status');
    new MutationObserver(() => window.__statuses.push(status.textContent)).observe(status, { childList: true, characterData: true, subtree: true });
    // Each chart drawn, in order, among the statuses.
    window.__events = [];
    new MutationObserver((changes) => {
      for (const { target } of changes) window.__events.push(`drawn ${target.dataset.chart}`);
    }).observe(document.getElementById('results'), { attributes: true, subtree: true, attributeFilter: ['data-stamp'] });
    new MutationObserver(() => window.__events.push(status.textContent)).observe(status, { childList: true, characterData: true, subtree: true });
  });
  await dropFiles(page, [{ name: 'long_motion.csv', text: big }]);
  // The raw sensors first, then TRIAD's charts while the other methods run
  // (before the smoother's angles are read), each drawn once.
  const events = await page.evaluate(() => window.__events);
  const drawn = events.filter((e) => e.startsWith('drawn ')).map((e) => e.slice(6));
  assert.deepEqual(drawn.slice(0, 3), ['sensors', 'method-triad', 'method-quat'], events.join(' | '));
  assert.equal(drawn.filter((key) => key === 'method-triad').length, 1, events.join(' | '));
  assert.ok(events.indexOf('drawn method-triad') < events.indexOf('Analysing: angles and comparisons: Smoother (offline)…'), events.join(' | '));
  assert.ok(events.indexOf('drawn method-triad') < events.indexOf('drawn method-smoother'), events.join(' | '));
  assert.match(await page.textContent('#status'), /Analysed long_motion\.csv/);
  // The smoother ran in the second worker while this one ran the rest.
  const statuses = await page.evaluate(() => window.__statuses);
  assert.ok(statuses.includes('Analysing: Smoother (offline) (in a second worker)…'), statuses.join(' | '));
  assert.ok(statuses.indexOf('Analysing: Smoother (offline) (in a second worker)…') < statuses.indexOf('Analysing: angles and comparisons: Smoother (offline)…'), statuses.join(' | '));
  const row = await page.$$eval('#capture-list tbody tr', (rows) => rows.map((r) => r.querySelector('.meta').textContent).at(-1));
  assert.match(row, /^100000 rows/);
  await assertEveryCanvasDrawn(page, '100k rows');
  const longest = await page.evaluate(() => window.__longest);
  console.log(`# longest main-thread task while analysing 100 000 rows: ${Math.round(longest)} ms`);
  // Work is split into steps with the browser in between; none may freeze the page.
  assert.ok(longest < 5000, `a single step blocked the page for ${longest} ms`);
  const clicked = await page.evaluate(() => new Promise((done) => {
    const box = document.querySelector('input[name="show-trapz"]');
    box.addEventListener('click', () => done(true), { once: true });
    box.click();
  }));
  assert.ok(clicked);
  assert.deepEqual(errors, []);
  await page.close();
});
