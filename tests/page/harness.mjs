// What the page tests share: www/ served over http on 127.0.0.1, and
// Debian's Chromium driven by playwright-core.

import assert from 'node:assert/strict';
import { createServer } from 'node:http';
import { existsSync, mkdirSync, readFileSync } from 'node:fs';
import { after, before } from 'node:test';
import { extname, join, normalize, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

export const root = resolve(fileURLToPath(new URL('../..', import.meta.url)));
export const www = join(root, 'www');
export const output = join(root, 'test-output');
export const cli = join(root, 'target/debug/attitude-lab');

const TYPES = { '.html': 'text/html', '.js': 'text/javascript', '.css': 'text/css', '.wasm': 'application/wasm' };

/**
 * Serves www/ on a free port of 127.0.0.1 and launches Chromium. Returns
 * `{ base, browser, requested, close }`; `requested` lists every path asked for.
 */
export async function startHarness() {
  assert.ok(existsSync(join(www, 'pkg/attitude_lab_bg.wasm')), 'www/pkg is missing: run bash .ci/build-web');
  const requested = [];
  const server = createServer((request, response) => {
    const path = decodeURIComponent(new URL(request.url, 'http://x').pathname);
    requested.push(path);
    const file = normalize(join(www, path === '/' ? 'index.html' : path));
    if (!file.startsWith(www) || !existsSync(file)) {
      response.writeHead(404).end();
      return;
    }
    response.writeHead(200, { 'content-type': TYPES[extname(file)] ?? 'application/octet-stream' });
    response.end(readFileSync(file));
  });
  await new Promise((done) => server.listen(0, '127.0.0.1', done));
  const browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run'],
  });
  return {
    base: `http://127.0.0.1:${server.address().port}/`,
    browser,
    requested,
    async close() {
      await browser.close();
      server.close();
    },
  };
}

/**
 * The harness of one test file: started (and test-output/ made) before its
 * tests, closed after them. Returns the object that holds it from then on:
 * `{ base, browser, requested, close }`.
 */
export function useHarness() {
  const harness = {};
  before(async () => {
    Object.assign(harness, await startHarness());
    mkdirSync(output, { recursive: true });
  });
  after(async () => {
    await harness.close?.();
  });
  return harness;
}

/**
 * Waits until a refresh after `previous` has finished and none is still
 * running (one started by, say, a resize must not count for the change).
 */
export async function waitForRefresh(page, previous) {
  await page.waitForFunction((before) => {
    const { ready, started } = document.body.dataset;
    return Number(ready) > before && ready === started;
  }, previous, { timeout: 120000 });
}

export const readyCount = (page) => page.evaluate(() => Number(document.body.dataset.ready ?? 0));

/** Non-white pixels of every chart canvas, by chart key. */
export function canvasInk(page) {
  return page.evaluate(() => Object.fromEntries([...document.querySelectorAll('canvas[data-chart]')].map((canvas) => {
    // The page shows bitmaps (a bitmaprenderer context): read them through a copy.
    const copy = new OffscreenCanvas(canvas.width, canvas.height).getContext('2d');
    copy.drawImage(canvas, 0, 0);
    const { data } = copy.getImageData(0, 0, canvas.width, canvas.height);
    let ink = 0;
    for (let i = 0; i < data.length; i += 4) if (data[i] < 250 || data[i + 1] < 250 || data[i + 2] < 250) ink += 1;
    return [canvas.dataset.chart, { ink, width: canvas.width, cssWidth: canvas.clientWidth }];
  })));
}

/** A table's body cells by its id, as text. */
export function tableRows(page, id) {
  return page.evaluate((tableId) => [...document.querySelectorAll(`table[data-table="${tableId}"] tbody tr`)]
    .map((row) => [...row.cells].map((cell) => cell.textContent)), id);
}

/** Drops files (`[{name, text}]`, or `[{name, bytes}]` with bytes as an array of numbers) on the drop zone as a user's drag would. */
export async function dropFiles(page, files) {
  const previous = await readyCount(page);
  await page.evaluate((list) => {
    const transfer = new DataTransfer();
    for (const { name, text, bytes } of list) {
      transfer.items.add(new File([bytes ? new Uint8Array(bytes) : text], name, { type: 'text/csv' }));
    }
    const zone = document.getElementById('drop-zone');
    zone.dispatchEvent(new DragEvent('dragover', { dataTransfer: transfer, bubbles: true, cancelable: true }));
    zone.dispatchEvent(new DragEvent('drop', { dataTransfer: transfer, bubbles: true, cancelable: true }));
  }, files);
  await waitForRefresh(page, previous);
}

/** The page's workspace as its Save button downloads it, as bytes (the page needs `acceptDownloads`). */
export async function savedWorkspace(page) {
  const saving = page.waitForEvent('download');
  await page.click('#save-workspace');
  return readFileSync(await (await saving).path());
}
