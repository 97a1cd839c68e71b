// What the page tests share: www/ served over http on 127.0.0.1, and
// Debian's Chromium driven by playwright-core.

import assert from 'node:assert/strict';
import { createServer } from 'node:http';
import { existsSync, readFileSync } from 'node:fs';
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
