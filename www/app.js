// Page wiring: start the analysis worker, redraw on change. The main thread
// only renders what the worker answers, so a huge capture never freezes it.

import { renderCaptures, showFileError } from './captures.js';
import { layoutCharts } from './charts.js';
import { canvasDataUrl, saveBlob } from './download.js';
import { setupFileDrop } from './files.js';
import { setupLive } from './live.js';
import { setupNavigation } from './navigate.js';
import { setupPlayer } from './player.js';
import { layoutSections } from './sections.js';
import { canvasSize, drawInto, startSession } from './session.js';
import { renderLiveMethods, renderSettings, watchSettings } from './settings.js';
import { renderTables } from './tables.js';

const $ = (id) => document.getElementById(id);
const status = $('status');
const progress = $('progress');
let generation = 0;
let live = { connected: () => false, recording: () => false };
/** Past this much wasm memory, removing a capture moves the workspace to a fresh worker. */
const RESTART_ABOVE_BYTES = 32 * 2 ** 20;
let captures = [];

function setStatus(text, kind = '') {
  status.textContent = text;
  status.className = kind;
}

/** Shows what the worker is computing, and how far it is. */
function showProgress(stage, fraction) {
  progress.hidden = false;
  progress.value = Math.min(1, Math.max(0, fraction));
  setStatus(`Analysing: ${stage}…`, 'busy');
}

/** Rows of the simulated capture read once while idle (see main). */
const WARM_UP_ROWS = 20000;
const session = startSession({ onProgress: ({ stage, fraction }) => showProgress(stage, fraction), onRecovered: recovered });

/**
 * After the analysis module stopped (a trap) in an analysis or a drawing,
 * until the user changes something: the captures are listed, and not
 * analysed again (which could stop it again at once).
 */
let held = false;

/**
 * The workspace was made again in a fresh worker (see startSession): says
 * what happened where it stays until dismissed, and shows the workspace.
 */
function recovered({ text, changed }) {
  showFileError($('file-errors'), text);
  // The fresh worker counts its stamps anew.
  document.querySelectorAll('canvas[data-stamp]').forEach((canvas) => delete canvas.dataset.stamp);
  held = !changed;
  refresh();
}

/**
 * The names of the live recordings held in this page only (not yet
 * downloaded, saved in a workspace or removed): leaving the page, or
 * reloading it, asks first while there are any, or while a recording is
 * in progress.
 */
const unsaved = new Set();
window.addEventListener('beforeunload', (event) => {
  if (unsaved.size > 0 || live.recording()) {
    event.preventDefault();
    // What browsers before 2023 asked for.
    event.returnValue = '';
  }
});

/** The charts on the page: `key → {canvas, time, cursor}` (see Session.charts). */
let shownCharts = new Map();
/** The sections that hold a chart, and the preset shown (both as the last refresh found them). */
let chartSections = new Set();
let preset = '';

/**
 * Draws chart `key` unless its canvas already shows what it would draw at
 * this size; keeps where its panels lie for the navigation. `mine` is the
 * refresh drawing it (or the latest). Answers false when it failed.
 */
async function drawChart(key, mine = generation, known = undefined) {
  const chart = shownCharts.get(key);
  if (!chart) return true;
  const { canvas } = chart;
  try {
    const { width, height } = canvasSize(canvas);
    const stamp = `${known ?? await session.chartStamp(key)}@${width}x${height}`;
    if (canvas.dataset.stamp !== stamp || canvas.width !== width || canvas.height !== height) {
      canvas.frames = await drawInto(session, canvas, key);
      canvas.dataset.stamp = stamp;
      if (chart.time) navigation.place();
    }
    // Which refresh drew it last: the benchmark times the first chart by it.
    canvas.dataset.drawn = String(mine);
    return true;
  } catch (error) {
    setStatus(`The ${key} chart failed: ${errorText(error)}`, 'error');
    return false;
  }
}

/**
 * Draws the charts `keys` in order with `draw(key)`, the next one already
 * asked for while one is shown: the worker then goes from chart to chart
 * without waiting on the page (which may be painting). `waiting(i)` hears
 * which one is awaited. Stops when one fails or `going()` turns false;
 * answers whether all were drawn.
 */
async function drawInOrder(keys, draw, { going = () => true, waiting = () => {} } = {}) {
  let next = keys.length > 0 ? draw(keys[0]) : null;
  for (let i = 0; i < keys.length; i++) {
    const current = next;
    next = i + 1 < keys.length && going() ? draw(keys[i + 1]) : null;
    waiting(i);
    if (!(await current) || !going()) return false;
  }
  return true;
}

/** Runs `job` now, or once more after the run in flight: calls that come meanwhile merge into one. */
function coalesced(job) {
  let running = false;
  let again = false;
  const run = async () => {
    if (running) {
      again = true;
      return;
    }
    running = true;
    try {
      await job();
    } catch (error) {
      failed(error);
    } finally {
      running = false;
      if (again) {
        again = false;
        run();
      }
    }
  };
  return run;
}

/** The settings (range and cursor included) in the address, so a link reopens this view. */
async function rememberAddress() {
  history.replaceState(null, '', `#${new URLSearchParams(await session.settingPairs())}`);
}

/** Whether `canvas` is at least partly in the window. */
function onScreen(canvas) {
  const box = canvas.getBoundingClientRect();
  return box.bottom > 0 && box.top < window.innerHeight;
}

// After a zoom or pan: the time charts for the new range, those in the
// window first; a newer range drops the rest of an older one's redraw.
const redrawTimeCharts = coalesced(async () => {
  const range = JSON.stringify(navigation.range());
  const charts = [...shownCharts].filter(([, chart]) => chart.time);
  charts.sort(([, a], [, b]) => Number(onScreen(b.canvas)) - Number(onScreen(a.canvas)));
  const going = () => JSON.stringify(navigation.range()) === range;
  // One that fails says so; the others are drawn all the same.
  await drawInOrder(charts.map(([key]) => key), async (key) => (await drawChart(key), true), { going });
  if (!going()) return;
  document.body.dataset.view = range;
  await rememberAddress();
});

// After the cursor moved: the charts drawn at the cursor (the board).
let cursorTime = null;
const redrawCursorCharts = coalesced(async () => {
  await session.setSetting('cursor', cursorTime === null ? 'none' : String(cursorTime));
  for (const [key, chart] of shownCharts) {
    if (chart.cursor) await drawChart(key);
  }
});

const navigation = setupNavigation({
  session,
  onRange: redrawTimeCharts,
  onCursor: (t) => {
    cursorTime = t;
    document.body.dataset.cursor = t === null ? '' : String(t);
    redrawCursorCharts();
  },
});
let player = null;

function errorText(error) {
  return error instanceof Error ? error.message : String(error);
}

function fileStem() {
  const analysed = captures.find((c) => c.analysed);
  return analysed ? analysed.name.replace(/\.[^.]*$/, '') : 'attitude-lab';
}

/** What the status says once the page shows an analysis. */
function analysedStatus() {
  const analysed = captures.find((c) => c.analysed);
  return `Analysed ${analysed.name} (${preset} preset); ${captures.length} captures loaded.`;
}

/**
 * Says what failed where a call made with no one to answer to failed;
 * not a call that failed as the module stopped (the page then shows the
 * workspace again, see `recovered`).
 */
function failed(error) {
  if (!error?.recovered) setStatus(`The page failed: ${errorText(error)}`, 'error');
}

/** Re-renders everything from the session; a newer call cancels an older one. */
function refresh() {
  return refreshing().catch(failed);
}

async function refreshing() {
  const mine = ++generation;
  // The latest refresh started; `ready` below is the latest one finished.
  document.body.dataset.started = String(mine);
  const stale = () => mine !== generation;
  showProgress('reading the captures', 0);
  // Everything the page lays out before the first chart, asked at once.
  const [list, methods, settings, calibrationChoice, sections, charts, span, view] = await Promise.all([
    session.captures(),
    session.methods(),
    session.settings(),
    session.calibrationChoice(),
    session.sections(),
    session.charts(),
    session.timeSpan(),
    session.view(),
  ]);
  if (stale()) return;
  captures = list;
  preset = settings.preset;
  chartSections = new Set(charts.map((c) => c.section));
  renderSettings($('settings'), settings, methods, captures, calibrationChoice);
  renderLiveMethods($('live-method'), methods, settings.liveMethod);
  renderCaptures($('capture-list').tBodies[0], captures, captureActions);
  if (captures.length === 0 || held) {
    // No charts: a display change then finds other charts, and refreshes.
    shownCharts = new Map();
    $('results').replaceChildren();
    $('results').dataset.keys = '';
    $('sections').replaceChildren();
    progress.hidden = true;
    if (held) {
      setStatus('Not analysed: the analysis module stopped (see above). Change a setting, or choose the capture to analyse, to analyse again.', 'error');
      document.body.dataset.ready = String(mine);
      return;
    }
    setStatus('No capture loaded: drop capture files, or load the simulated sample.');
    return;
  }

  // Sections with a chart show now; those with only tables when the tables come.
  let places = layoutSections($('results'), $('sections'), sections, chartSections);
  const canvases = new Map();
  for (const { key } of sections) {
    const inSection = charts.filter((c) => c.section === key);
    for (const [chart, canvas] of layoutCharts(places.charts.get(key), inSection, fileStem())) canvases.set(chart, canvas);
  }
  shownCharts = new Map(charts.map((c) => [c.key, { canvas: canvases.get(c.key), time: c.time, cursor: c.cursor }]));
  const title = new Map(charts.map((c) => [c.key, c.title]));
  navigation.setSpan(span, view, settings.cursor);
  navigation.attach(charts.filter((c) => c.time).map((c) => ({ key: c.key, canvas: canvases.get(c.key) })));
  document.body.dataset.view = JSON.stringify(navigation.range());
  for (const chart of charts.filter((c) => c.cursor)) {
    const canvas = canvases.get(chart.key);
    canvas.classList.add('board');
    const caption = canvas.closest('figure').querySelector('figcaption');
    if (!caption.querySelector('.player')) {
      player = setupPlayer({
        caption,
        navigation,
        methods,
        chosen: settings.board,
        onChoose: (keys) => act(() => session.setSetting('board', keys.join(','))),
      });
    } else {
      player?.show(settings.board);
    }
  }
  const draw = (key) => drawChart(key, mine);
  // The raw sensors need no analysis: they are shown first.
  if (canvases.has('sensors') && !(await draw('sensors'))) return;
  if (stale()) return;
  // Then TRIAD's charts, from an analysis begun with TRIAD alone (the
  // analysis below goes on with it, and says what failed if it did).
  const early = await session.analyseFirst().catch(() => []);
  // One that fails says so, and is drawn again with the rest.
  await drawInOrder(early.filter((key) => canvases.has(key)), async (key) => (await draw(key), true), { going: () => !stale() });
  if (stale()) return;

  let tables;
  try {
    await session.analyse();
    if (stale()) return;
    tables = await session.tables();
  } catch (error) {
    if (stale()) return;
    renderCaptures($('capture-list').tBodies[0], captures, captureActions, errorText(error));
    progress.hidden = true;
    setStatus(`The analysis failed: ${errorText(error)}`, 'error');
    return;
  }
  if (stale()) return;
  places = layoutSections($('results'), $('sections'), sections, new Set([...charts, ...tables].map((item) => item.section)));
  for (const { key } of sections) renderTables(places.tables.get(key), tables.filter((t) => t.section === key));

  const rest = [...canvases.keys()].filter((key) => key !== 'sensors');
  const stamps = await session.chartStamps();
  const drawn = await drawInOrder(rest, (key) => drawChart(key, mine, stamps[key]), {
    going: () => !stale(),
    waiting: (i) => showProgress(`drawing ${title.get(rest[i])}`, i / rest.length),
  });
  if (!drawn) return;
  progress.hidden = true;
  setStatus(analysedStatus());
  // The settings live in the address too, so a link reopens this view.
  await rememberAddress();
  document.body.dataset.memory = String(await session.memoryBytes());
  document.body.dataset.ready = String(mine);
  readAhead(mine);
}

// How long the page waits, still, before drawing the other sequence's
// charts ahead (ms).
const DRAW_AHEAD_AFTER_MS = 200;

/**
 * While nothing else is asked of it, the worker reads the analysis in the
 * other Euler sequence, a run of samples at a time, then draws the charts
 * that show angles as in that sequence, so that switching to it later only
 * shows them. A newer refresh or redraw stops it; each step is short (about
 * 10 ms to read, a chart to draw), so an input waits for one at most.
 */
async function readAhead(mine) {
  try {
    while (mine === generation && (await session.readAhead()));
  } catch {
    return; // Nothing to read ahead (the analysis changed or failed).
  }
  // Then the charts that show angles, drawn as the switch would show them,
  // one a call (the longest, the comparison, about 25 ms at a million
  // rows), once the page has been still for a moment: not at each step of
  // the board view's player (those drawn ahead already are kept).
  await new Promise((settled) => setTimeout(settled, DRAW_AHEAD_AFTER_MS));
  for (const [key, { canvas }] of shownCharts) {
    if (mine !== generation) return;
    const { width, height, ratio } = canvasSize(canvas);
    // A chart that fails is drawn (and its failure shown) if it is switched to.
    await session.drawAhead(key, width, height, ratio).catch(() => false);
  }
  if (mine === generation) document.body.dataset.readAhead = String(mine);
}

/**
 * After a change of what the charts show only (the core says which): the
 * charts whose stamps changed are drawn again, and nothing else is asked
 * for. After a change of the angles only (another Euler sequence), the
 * tables are shown again first (the analysis reads the angles if they were
 * not read ahead). While a refresh runs, or when the charts themselves
 * change, it is a refresh.
 */
function redrawDisplay(change) {
  return redrawingDisplay(change).catch(failed);
}

async function redrawingDisplay({ tables = false } = {}) {
  const { ready, started } = document.body.dataset;
  // The stamps name the charts there are now: other charts, a refresh.
  const known = ready === started ? await session.chartStamps() : null;
  if (!known || Object.keys(known).join(',') !== [...shownCharts.keys()].join(',')) {
    refresh();
    return;
  }
  const mine = ++generation;
  document.body.dataset.started = String(mine);
  let stamps = known;
  if (tables) {
    try {
      await session.analyse();
      if (mine !== generation) return;
      const [sections, shown] = await Promise.all([session.sections(), session.tables()]);
      if (mine !== generation) return;
      const places = layoutSections($('results'), $('sections'), sections, new Set([...chartSections, ...shown.map((t) => t.section)]));
      for (const { key } of sections) renderTables(places.tables.get(key), shown.filter((t) => t.section === key));
      // The angles' charts have new stamps once read.
      stamps = await session.chartStamps();
    } catch {
      // A refresh says what failed.
      if (mine === generation) refresh();
      return;
    }
    progress.hidden = true;
    setStatus(analysedStatus());
  }
  if (!(await drawInOrder([...shownCharts.keys()], (key) => drawChart(key, mine, stamps[key]), { going: () => mine === generation }))) return;
  await rememberAddress();
  document.body.dataset.ready = String(mine);
  readAhead(mine);
}

/** Runs a change (a promise of the core's effect, or nothing), then redraws what it touched. */
async function act(change) {
  held = false;
  let effect;
  try {
    effect = await change();
  } catch (error) {
    setStatus(errorText(error), 'error');
  }
  follow(effect);
}

/** Shows again what a change touched, as the core's effect for it says. */
function follow(effect) {
  if (effect === 'display') redrawDisplay();
  else if (effect === 'angles') redrawDisplay({ tables: true });
  else refresh();
}

const captureActions = {
  select: (index) => act(() => session.select(index)),
  setRole: (index, role) => act(() => session.setRole(index, role)),
  remove: (index) => act(async () => {
    const name = captures[index]?.name;
    await session.removeCapture(index);
    unsaved.delete(name);
    // Give a big capture's memory back (not while the board streams: the
    // live state stays in the worker).
    if (!live.connected() && (await session.memoryBytes()) > RESTART_ABOVE_BYTES) {
      await session.restart();
      // The fresh worker counts its stamps anew.
      document.querySelectorAll('canvas[data-stamp]').forEach((canvas) => delete canvas.dataset.stamp);
    }
  }),
  download: async (index) => {
    try {
      const name = await session.captureName(index);
      saveBlob(name, await session.textBlob('captureCsv', 'text/csv', index));
      unsaved.delete(name);
    } catch (error) {
      setStatus(errorText(error), 'error');
    }
  },
  removeTruth: (index) => act(() => session.removeTruth(index)),
  attachTruth: async (index, file) => {
    held = false;
    const bytes = new Uint8Array(await file.arrayBuffer());
    try {
      await session.attachTruth(index, file.name, bytes);
    } catch (error) {
      showFileError($('file-errors'), errorText(error));
    }
    refresh();
  },
};

/**
 * Whether adding `file` may go on: a saved workspace replaces every
 * capture, so the user is asked first when live recordings held in this
 * page only would be lost.
 */
async function mayAdd(file) {
  if (unsaved.size === 0) return true;
  const start = new Uint8Array(await file.slice(0, 4096).arrayBuffer());
  if (!(await session.opensWorkspace(start))) return true;
  return window.confirm(`${file.name} is a saved workspace: opening it replaces every capture here, and the live recordings held in this page only (${[...unsaved].join(', ')}) would be lost. Open it anyway?`);
}

/** Adds `files` (File objects: the worker reads them) in turn, then shows the result. */
async function addFiles(files) {
  held = false;
  for (const file of files) {
    showProgress(`reading ${file.name}`, 0);
    try {
      if (!(await mayAdd(file))) {
        showFileError($('file-errors'), `${file.name} was not opened: download the live recordings, or save the workspace, first.`);
        continue;
      }
      const { kind } = await session.addFile(file.name, file);
      // What this page held is replaced.
      if (kind === 'workspace') unsaved.clear();
    } catch (error) {
      // The other captures stay loaded; the error stays until dismissed
      // (one that stopped the module is shown as the page recovers).
      if (!error.recovered) showFileError($('file-errors'), errorText(error));
    }
  }
  refresh();
}

function wire() {
  setupFileDrop({
    zone: $('drop-zone'),
    button: $('choose-files'),
    input: $('file-input'),
    onFiles: addFiles,
    // The workers make room for the files before the analysis worker reads them.
    onStart: (bytes) => session.prepare(bytes).catch(() => {}),
  });
  $('load-sample').addEventListener('click', () => act(() => session.loadSample(1)));
  $('live-method').addEventListener('change', (event) => act(() => session.setSetting('live-method', event.target.value)));
  watchSettings($('settings'), async (name, value) => {
    $('settings-error').textContent = '';
    held = false;
    let effect;
    try {
      if (name === 'calibration') await session.setCalibration(value);
      else effect = await session.setSetting(name, value);
    } catch (error) {
      $('settings-error').textContent = errorText(error);
    }
    follow(effect);
  });
  $('export-results').addEventListener('click', async () => {
    try {
      // In parts, gathered into one file by the worker: a million rows are
      // more text than one string holds, and each part is a short task.
      const name = await session.resultsName();
      const total = await session.resultsParts();
      for (let parts = 0; await session.resultsCsvPart(parts); ) {
        parts += 1;
        progress.hidden = false;
        progress.value = parts / total;
        setStatus(`Writing ${name}: ${Math.round((100 * parts) / total)} %…`, 'busy');
      }
      progress.hidden = true;
      saveBlob(name, await session.resultsCsv());
      setStatus(`Wrote ${name}.`);
    } catch (error) {
      progress.hidden = true;
      setStatus(errorText(error), 'error');
    }
  });
  $('export-report').addEventListener('click', async () => {
    try {
      const canvases = [...document.querySelectorAll('#results section:not([hidden]) canvas[data-chart]')];
      const sources = await Promise.all(canvases.map(canvasDataUrl));
      const html = await session.textBlob('reportHtml', 'text/html', canvases.map((c) => c.dataset.chart), sources);
      saveBlob(`${fileStem()}_report.html`, html);
    } catch (error) {
      setStatus(`The report failed: ${errorText(error)}`, 'error');
    }
  });
  $('save-workspace').addEventListener('click', async () => {
    try {
      saveBlob(`${fileStem()}.attitudelab`, await session.textBlob('saveWorkspace', 'text/plain'));
      unsaved.clear();
    } catch (error) {
      setStatus(errorText(error), 'error');
    }
  });
  $('open-workspace').addEventListener('click', () => $('workspace-input').click());
  $('workspace-input').addEventListener('change', async () => {
    const input = $('workspace-input');
    const files = [...input.files];
    input.value = '';
    addFiles(files);
  });
  $('export-summary').addEventListener('click', async () => {
    try {
      saveBlob(`${fileStem()}_summary.txt`, await session.textBlob('summary', 'text/plain'));
    } catch (error) {
      setStatus(errorText(error), 'error');
    }
  });
  live = setupLive({
    session,
    elements: {
      connect: $('connect'),
      disconnect: $('disconnect'),
      rezero: $('rezero'),
      baud: $('baud'),
      support: $('serial-support'),
      message: $('live-message'),
      counters: $('live-counters'),
      recordCount: $('record-count'),
      recordRole: $('record-role'),
      recordStart: $('record-start'),
      recordStop: $('record-stop'),
      section: $('live-section'),
      sensorsCanvas: $('live-sensors'),
      attitudeCanvas: $('live-attitude'),
      boardCanvas: $('live-board'),
    },
    onCapture: (index, name) => {
      unsaved.add(name);
      held = false;
      refresh();
    },
  });
  let resizeTimer;
  window.addEventListener('resize', () => {
    clearTimeout(resizeTimer);
    resizeTimer = setTimeout(refresh, 200);
  });
}

/** The settings a link carries after `#` (as `settingPairs` writes them), applied in order. */
async function applyAddress() {
  for (const [name, value] of new URLSearchParams(window.location.hash.slice(1))) {
    if (value === '') continue;
    try {
      await session.setSetting(name, value);
    } catch (error) {
      $('settings-error').textContent = `The link's ${name}: ${errorText(error)}`;
    }
  }
}

async function main() {
  wire();
  await session.loadSample(1);
  await applyAddress();
  await refresh();
  // While the page waits for a file: the browser compiles the reader, the
  // analysis and the second worker's method fully once they have run a
  // while, so the first big file is read, analysed and shown at full speed.
  // `data-warm` says it has ended (the scale benchmark drops a file after it too).
  session.warmUp(WARM_UP_ROWS).catch(() => {}).finally(() => { document.body.dataset.warm = 'true'; });
}

main().catch((error) => setStatus(`The analysis module failed to load: ${errorText(error)}`, 'error'));
