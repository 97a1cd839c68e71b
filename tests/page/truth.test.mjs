// The methods from the core's table and scoring against a truth file, in
// the page: checkboxes and settings built from the table, a truth file
// attached to its capture by name, the truth table equal to the CLI's
// `evaluate`, the error chart drawn, and a method setting applied.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, readFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { canvasInk, cli, dropFiles, output, readyCount, root, useHarness, tableRows, waitForRefresh } from './harness.mjs';

const broad = resolve(root, '../shared/data/broad-lab');
const trial = '05_undisturbed_slow_rotation_with_breaks_B';

const harness = useHarness();

async function openPage() {
  const page = await harness.browser.newPage({ viewport: { width: 1280, height: 800 } });
  const errors = [];
  page.on('pageerror', (error) => errors.push(error.message));
  page.on('console', (message) => { if (message.type() === 'error') errors.push(message.text()); });
  await page.goto(harness.base);
  await page.waitForSelector('body[data-ready]');
  return { page, errors };
}

/** The rows of a table the CLI printed: lines after its title, cells split on two or more spaces. */
function cliTable(text, title) {
  const lines = text.split('\n');
  const start = lines.findIndex((line) => line.includes(title));
  const cells = (line) => line.trim().split(/\s{2,}/);
  const width = cells(lines[start + 1]).length;
  return lines.slice(start + 2).filter((line) => /^\s{2}\S/.test(line)).map(cells).filter((row) => row.length === width);
}

/** The method keys and labels the CLI lists. */
function cliMethods() {
  return execFileSync(cli, ['methods'], { encoding: 'utf8' }).split('\n').filter((line) => /^\S/.test(line))
    .map((line) => { const [key, rest] = line.split(' — '); return { key, label: rest.replace(/ \[(online|offline)[^\]]*\]:.*$/, ''), online: / \[online/.test(line) }; });
}

test('the method checkboxes and the live method come from the core', async () => {
  const { page, errors } = await openPage();
  const methods = cliMethods();
  const boxes = await page.$$eval('#methods-shown input[type=checkbox]', (inputs) => inputs.map((i) => [i.name, i.checked, i.parentElement.textContent.trim()]));
  assert.deepEqual(boxes, methods.map((m) => [`show-${m.key}`, true, m.label]));
  const live = await page.$$eval('#live-method option', (options) => options.map((o) => o.value));
  assert.deepEqual(live, methods.filter((m) => m.online).map((m) => m.key));
  // A refused setting says why and keeps the value.
  await page.click('#method-settings summary:text("Madgwick")');
  const field = page.locator('input[name="madgwick.beta_rad_s"]');
  const before = await field.inputValue();
  const previous = await readyCount(page);
  await field.fill('-1');
  await field.press('Tab');
  await waitForRefresh(page, previous);
  assert.match(await page.textContent('#settings-error'), /madgwick\.beta_rad_s.*from 0 to 10/);
  assert.equal(await field.inputValue(), before);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a truth file dropped with its capture scores every method as the CLI does', async (t) => {
  if (!existsSync(join(broad, `${trial}.csv`))) {
    t.skip(`${broad} is absent`);
    return;
  }
  const { page, errors } = await openPage();
  await dropFiles(page, [`${trial}.csv`, `${trial}.truth.csv`].map((name) => ({ name, text: readFileSync(join(broad, name), 'utf8') })));
  const truthCell = await page.textContent('#capture-list tbody tr:last-child .truth');
  assert.match(truthCell, new RegExp(`truth: ${trial}\\.truth\\.csv`));
  assert.match(await page.textContent('#status'), new RegExp(`Analysed ${trial}\\.csv`));

  // The trial calibrates itself (its own rest windows), as the CLI does
  // without --calibration: the sample's rest capture is another board's,
  // and calibrates only the sample's captures (marked in the list).
  const calibration = await page.$eval('select[name="calibration"]', (select) => select.selectedOptions[0].textContent);
  assert.equal(calibration, 'auto: none, the analysed capture itself');
  const listed = await page.$$eval('#capture-list tbody tr', (rows) => rows.map((r) => [r.querySelector('.name').textContent, /^sample · /.test(r.querySelector('.meta').textContent)]));
  assert.deepEqual(listed, [['sim_rest.csv', true], ['sim_phone.csv', true], ['sim_clap.csv', true], ['sim_motion.csv', true], [`${trial}.csv`, false]]);
  let previous;
  const evaluate = (extra = []) => cliTable(execFileSync(cli, ['evaluate', join(broad, `${trial}.csv`), '--truth', join(broad, `${trial}.truth.csv`), ...extra], { encoding: 'utf8' }), 'Errors against the truth');
  const pageRows = await tableRows(page, 'truth');
  assert.deepEqual(pageRows, evaluate());
  const ink = await canvasInk(page);
  // An error chart per method shown.
  const methods = cliMethods();
  for (const { key } of methods) assert.ok(ink[`truth-${key}`]?.ink > 2000, `truth-${key}: ${JSON.stringify(ink[`truth-${key}`])}`);
  // Hiding a method drops its error chart, and the others stay as drawn
  // (the same canvases, not drawn again: a drawing gives new frames).
  await page.evaluate(() =>
    document.querySelectorAll('canvas[data-chart^="truth-"]').forEach((canvas) => {
      canvas.kept = true;
      canvas.frames.kept = true;
    }),
  );
  previous = await readyCount(page);
  await page.uncheck(`input[name="show-${methods[methods.length - 1].key}"]`);
  await waitForRefresh(page, previous);
  assert.equal(await page.locator(`canvas[data-chart="truth-${methods[methods.length - 1].key}"]`).count(), 0);
  const kept = await page.$$eval('canvas[data-chart^="truth-"]', (all) => all.map((c) => [c.dataset.chart, Boolean(c.kept), Boolean(c.frames?.kept)]));
  assert.equal(kept.length, methods.length - 1);
  for (const [key, canvas, drawing] of kept) assert.ok(canvas && drawing, `${key}: the same canvas ${canvas}, the same drawing ${drawing}`);

  // A method setting re-runs the analysis and its score moves as the CLI's does.
  await page.click('#method-settings summary:text("Madgwick")');
  previous = await readyCount(page);
  const field = page.locator('input[name="madgwick.beta_rad_s"]');
  await field.fill('0.03');
  await field.press('Enter');
  await waitForRefresh(page, previous);
  const rows = await tableRows(page, 'truth');
  assert.deepEqual(rows, evaluate(['--set', 'madgwick.beta_rad_s=0.03']));
  assert.notDeepEqual(rows, evaluate());
  await page.screenshot({ path: join(output, 'page-truth.png'), fullPage: true });
  assert.deepEqual(errors, []);
  await page.close();
});
