// The results' layout at the two common screen sizes: sections reached in
// one click, no table wider than the page (a wide one scrolls inside its own
// box with its first column kept in view), the interference statistics as a
// capture × channel matrix, a screenshot of each size, the lab report, and a
// saved workspace and a link that reopen the same view.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { output, readyCount, useHarness, tableRows, waitForRefresh } from './harness.mjs';

const harness = useHarness();

for (const [width, height] of [[1280, 800], [1920, 1080]]) {
  test(`at ${width}×${height} every section is one click away and no table overflows the page`, async () => {
    const page = await harness.browser.newPage({ viewport: { width, height } });
    const errors = [];
    page.on('pageerror', (error) => errors.push(error.message));
    await page.goto(harness.base);
    await page.waitForSelector('body[data-ready]');

    // The page itself never scrolls sideways.
    const [scrollWidth, clientWidth] = await page.evaluate(() => [document.scrollingElement.scrollWidth, document.documentElement.clientWidth]);
    assert.ok(scrollWidth <= clientWidth, `the page is ${scrollWidth} px wide in a ${clientWidth} px window`);

    const boxes = await page.$$eval('.tables .scroll', (scrolls) => scrolls.map((box) => {
      const table = box.querySelector('table');
      const rect = box.getBoundingClientRect();
      return { id: table.dataset.table, right: rect.right, wide: box.scrollWidth > box.clientWidth + 1 };
    }));
    assert.ok(boxes.length >= 10, `${boxes.length} tables`);
    for (const box of boxes) assert.ok(box.right <= clientWidth + 0.5, `${box.id} ends at ${box.right} px`);

    // Every table's first column is pinned to its box's left edge…
    const positions = await page.$$eval('.tables table tr > :first-child', (cells) => [...new Set(cells.map((c) => getComputedStyle(c).position))]);
    assert.deepEqual(positions, ['sticky']);
    // …so a table wider than its box keeps it in view when scrolled to its end.
    for (const { id } of boxes.filter((b) => b.wide)) {
      const kept = await page.$eval(`table[data-table="${id}"]`, (table) => {
        const box = table.parentElement;
        box.scrollLeft = box.scrollWidth;
        const first = table.tBodies[0].rows[0].cells[0].getBoundingClientRect();
        const last = table.tBodies[0].rows[0].cells[table.tBodies[0].rows[0].cells.length - 1].getBoundingClientRect();
        const frame = box.getBoundingClientRect();
        return { first: first.left - frame.left, lastVisible: last.right <= frame.right + 1, scrolled: box.scrollLeft > 0 };
      });
      assert.ok(kept.scrolled && kept.lastVisible, `${id} scrolls to its last column`);
      assert.ok(Math.abs(kept.first) < 1, `${id}: the first column moved ${kept.first} px out of its box`);
    }

    // One click reaches each section.
    const sections = await page.$$eval('#sections a:not([hidden])', (links) => links.map((a) => a.dataset.section));
    assert.deepEqual(sections, ['sensors', 'board', 'methods', 'comparison', 'interference', 'calibration', 'allan', 'tables']);
    for (const key of ['allan', 'interference', 'board', 'sensors']) {
      await page.click(`#sections a[data-section="${key}"]`);
      await page.waitForFunction((k) => {
        const top = document.getElementById(`section-${k}`).getBoundingClientRect().top;
        return top >= 0 && top < window.innerHeight / 2;
      }, key);
    }

    // The interference statistics: one row per capture, one column per channel.
    const matrix = await tableRows(page, 'interference-channels');
    assert.deepEqual(matrix.map((row) => row[0]), ['sim_rest.csv', 'sim_phone.csv', 'sim_clap.csv']);
    assert.ok(matrix.every((row) => row.length === 10 && row.slice(1).every((cell) => /^-?\d+\.\d{4} ± \d+\.\d{4}$/.test(cell))), JSON.stringify(matrix[0]));

    await page.click('#sections a[data-section="comparison"]');
    await page.screenshot({ path: join(output, `layout-${width}x${height}.png`) });
    assert.deepEqual(errors, []);
    await page.close();
  });
}

test('the lab report is one file with every chart and table, nothing fetched, and it prints on A4', async () => {
  const page = await harness.browser.newPage({ viewport: { width: 1280, height: 800 }, acceptDownloads: true });
  await page.goto(harness.base);
  await page.waitForSelector('body[data-ready]');
  const tableIds = await page.$$eval('#results table[data-table]', (tables) => tables.map((t) => t.dataset.table));
  const chartKeys = await page.$$eval('#results canvas[data-chart]', (canvases) => canvases.map((c) => c.dataset.chart));
  const verdict = await page.textContent('table[data-table="alignment"] + .note');
  const download = page.waitForEvent('download');
  await page.click('#export-report');
  const file = await download;
  assert.equal(file.suggestedFilename(), 'sim_motion_report.html');
  const html = readFileSync(await file.path(), 'utf8');
  writeFileSync(join(output, 'lab-report.html'), html);
  for (const id of [...tableIds, 'captures', 'settings', 'methods']) assert.ok(html.includes(`<table data-table="${id}">`), id);
  // Every chart as the page drew it, embedded.
  assert.equal((html.match(/<img [^>]*src="data:image\/png;base64,/g) ?? []).length, chartKeys.length);
  for (const key of chartKeys) assert.ok(html.includes(`<figure data-chart="${key}">`), key);
  assert.ok(!/(src|href)="(https?:|\/\/)/.test(html), 'the report refers to nothing outside itself');
  assert.ok(html.includes(verdict.replace(/&/g, '&amp;')), 'the alignment verdict');

  // Opened on its own, it asks for nothing, and prints to A4 pages.
  const report = await harness.browser.newPage();
  const fetched = [];
  report.on('request', (request) => { if (!request.url().startsWith('data:')) fetched.push(request.url()); });
  await report.setContent(html, { waitUntil: 'load' });
  assert.deepEqual(fetched, []);
  const pdf = await report.pdf({ format: 'A4' });
  writeFileSync(join(output, 'lab-report.pdf'), pdf);
  const pages = (pdf.toString('latin1').match(/\/Type\s*\/Page[^s]/g) ?? []).length;
  assert.ok(pages >= 3, `${pages} A4 pages`);
  const overflow = await report.evaluate(() => document.scrollingElement.scrollWidth <= document.documentElement.clientWidth);
  assert.ok(overflow, 'no table wider than the report');
  await report.close();
  await page.close();
});

/** Every table of the page, by id, as rows of text. */
const allTables = (page) => page.$$eval('#results table[data-table]', (tables) => Object.fromEntries(tables.map((t) => [
  t.dataset.table, [...t.rows].map((row) => [...row.cells].map((cell) => cell.textContent)),
])));

test('a saved workspace and a link each reopen the same view', async () => {
  const page = await harness.browser.newPage({ viewport: { width: 1280, height: 800 }, acceptDownloads: true });
  await page.goto(harness.base);
  await page.waitForSelector('body[data-ready]');
  // Change what a user would: the Euler sequence, a method hidden, a role.
  let ready = await readyCount(page);
  await page.selectOption('select[name="euler"]', '1-2-3');
  await waitForRefresh(page, ready);
  ready = await readyCount(page);
  await page.click('input[name="show-trapz"]');
  await waitForRefresh(page, ready);
  const linkedTables = await allTables(page);
  const address = page.url();
  assert.match(address, /#.*euler=1-2-3/);
  assert.match(address, /show-trapz=false/);
  ready = await readyCount(page);
  await page.selectOption('#capture-list tbody tr:nth-child(3) select', 'rest');
  await waitForRefresh(page, ready);
  const tables = await allTables(page);
  assert.notDeepEqual(tables, linkedTables, 'the role change made a difference');

  const download = page.waitForEvent('download');
  await page.click('#save-workspace');
  const file = await download;
  assert.equal(file.suggestedFilename(), 'sim_motion.attitudelab');
  const saved = await file.path();

  // The link: the sample with the same settings (a role is not a setting).
  const linked = await harness.browser.newPage({ viewport: { width: 1280, height: 800 } });
  await linked.goto(address);
  await linked.waitForSelector('body[data-ready]');
  assert.equal(await linked.inputValue('select[name="euler"]'), '1-2-3');
  assert.equal(await linked.isChecked('input[name="show-trapz"]'), false);
  assert.deepEqual(await allTables(linked), linkedTables);

  // The saved file, opened in a fresh page: everything as it was.
  const fresh = await harness.browser.newPage({ viewport: { width: 1280, height: 800 } });
  await fresh.goto(harness.base);
  await fresh.waitForSelector('body[data-ready]');
  ready = await readyCount(fresh);
  await fresh.setInputFiles('#workspace-input', saved);
  await waitForRefresh(fresh, ready);
  assert.deepEqual(await allTables(fresh), tables);
  assert.equal(await fresh.inputValue('select[name="euler"]'), '1-2-3');
  for (const p of [page, linked, fresh]) await p.close();
});

test('removing a big capture gives its memory back', async () => {
  const page = await harness.browser.newPage({ viewport: { width: 1280, height: 800 } });
  await page.goto(harness.base);
  await page.waitForSelector('body[data-ready]');
  const memory = () => page.evaluate(() => Number(document.body.dataset.memory));
  const before = await memory();
  const lines = Array.from({ length: 300000 }, (_, i) => `${i % 7 - 3},-2,266,29,161,342,${(i % 11) - 5},9,16,10`).join('\n');
  let ready = await readyCount(page);
  await page.setInputFiles('#file-input', { name: 'big_motion.csv', mimeType: 'text/csv', buffer: Buffer.from(lines) });
  await waitForRefresh(page, ready);
  // The user's first capture is analysed (a rest capture: it does not turn).
  assert.match(await page.textContent('#status'), /Analysed big_motion\.csv/);
  const loaded = await memory();
  // About 150 B a row: enough that giving it back shows.
  assert.ok(loaded > before + 30 * 2 ** 20, `${before} → ${loaded} bytes with 300 000 more rows`);
  const tables = await allTables(page);
  ready = await readyCount(page);
  await page.click('button[aria-label="remove big_motion.csv"]');
  await waitForRefresh(page, ready);
  const after = await memory();
  const mb = (bytes) => `${Math.round(bytes / 2 ** 20)} MB`;
  console.log(`# wasm memory: sample ${mb(before)}, with 300 000 more rows ${mb(loaded)}, after removing them ${mb(after)}`);
  assert.ok(after < loaded / 2, `${loaded} → ${after} bytes after the removal`);
  assert.equal(await page.locator('#capture-list tbody tr').count(), 4);
  assert.ok(Object.keys(await allTables(page)).length > 0 && Object.keys(tables).length > 0);
  await page.close();
});

test('a display-only change redraws only the charts that show it, and another Euler sequence, read and drawn ahead, reads nothing and shows what a page opened in it draws', async () => {
  const page = await harness.browser.newPage({ viewport: { width: 1280, height: 800 } });
  await page.goto(harness.base);
  await page.waitForSelector('body[data-ready]');
  const stamps = () => page.$$eval('#results canvas[data-chart]', (canvases) => Object.fromEntries(canvases.map((c) => [c.dataset.chart, c.dataset.stamp])));
  const before = await stamps();
  let ready = await readyCount(page);
  await page.click('input[name="show-vqf"]');
  await waitForRefresh(page, ready);
  const after = await stamps();
  const redrawn = Object.keys(before).filter((key) => before[key] !== after[key]);
  assert.deepEqual(redrawn, ['comparison']);
  // Another Euler sequence redraws every chart of the methods' angles. The
  // page has read it ahead while idle, so the switch reads no angles.
  await page.waitForFunction(() => document.body.dataset.readAhead === document.body.dataset.ready);
  await page.evaluate(() => {
    window.__statuses = [];
    const status = document.getElementById('status');
    new MutationObserver(() => window.__statuses.push(status.textContent)).observe(status, { childList: true, characterData: true, subtree: true });
  });
  ready = await readyCount(page);
  await page.selectOption('select[name="euler"]', '1-2-3');
  await waitForRefresh(page, ready);
  const recomputed = await stamps();
  assert.ok(Object.keys(after).filter((key) => key.startsWith('method-')).every((key) => recomputed[key] !== after[key]));
  const statuses = await page.evaluate(() => window.__statuses);
  assert.ok(statuses.length > 0 && !statuses.some((s) => s.includes('angles and comparisons')), statuses.join(' | '));
  // The charts were drawn ahead while idle, and show what a page opened in
  // that sequence (by the address) draws anew.
  const pixels = (tab) => tab.$$eval('#results canvas[data-chart]', (canvases) => Object.fromEntries(canvases.map((c) => [c.dataset.chart, c.toDataURL()])));
  const shown = await pixels(page);
  const fresh = await harness.browser.newPage({ viewport: { width: 1280, height: 800 } });
  await fresh.goto(page.url());
  await fresh.waitForSelector('body[data-ready]');
  assert.equal(await fresh.inputValue('select[name="euler"]'), '1-2-3');
  const drawn = await pixels(fresh);
  for (const key of Object.keys(after).filter((k) => k.startsWith('method-') || k === 'comparison' || k === 'board')) {
    assert.ok(shown[key] === drawn[key], `${key} differs from the chart drawn anew`);
  }
  await fresh.close();
  await page.close();
});

test('an analysis that fails after handing the smoother off leaves the next one right', async () => {
  const page = await harness.browser.newPage({ viewport: { width: 1280, height: 800 }, acceptDownloads: true });
  await page.goto(harness.base);
  await page.waitForSelector('body[data-ready]');
  const metrics = () => page.$$eval('table[data-table="metrics"] tbody tr', (rows) => rows.map((r) => [...r.cells].map((c) => c.textContent)));
  const drop = (name, text) => page.evaluate(([name, text]) => {
    const transfer = new DataTransfer();
    transfer.items.add(new File([text], name, { type: 'text/csv' }));
    document.getElementById('drop-zone').dispatchEvent(new DragEvent('drop', { dataTransfer: transfer, bubbles: true, cancelable: true }));
  }, [name, text]);
  // Two captures of the same length, long enough that the smoother is still
  // running in the second worker when the next analysis starts: the motion
  // capture repeated, and the same rows backwards with the magnetometer
  // reading zero on its second line (the corrected preset takes it and
  // hands its smoother off; the report preset refuses it right after).
  const download = page.waitForEvent('download');
  await page.click('button[aria-label="download sim_motion.csv"]');
  const lines = readFileSync(await (await download).path(), 'utf8').trim().split('\n');
  const rows = Array.from({ length: 300000 }, (_, i) => lines[i % lines.length]);
  let ready = await readyCount(page);
  await drop('long.csv', rows.join('\n'));
  await waitForRefresh(page, ready);
  const expected = await metrics();
  assert.ok(expected.length > 3, 'the comparisons with the smoother');
  const backwards = rows.slice().reverse();
  const fields = backwards[1].split(',');
  fields.splice(3, 3, '0', '0', '0');
  backwards[1] = fields.join(',');
  await drop('backwards.csv', backwards.join('\n'));
  await page.waitForFunction(() => document.getElementById('status').textContent.includes('The analysis failed'));
  assert.match(await page.textContent('#status'), /backwards\.csv: line 2, column 4 \(mx\): the magnetometer reads \(0, 0, 0\)/);
  // At once back to the first: its own smoother, not the one the failed
  // analysis handed off (which is as long, and answers first).
  ready = await readyCount(page);
  await page.click('input[aria-label="analyse long.csv"]');
  await waitForRefresh(page, ready);
  assert.deepEqual(await metrics(), expected);
  await page.close();
});
