// Page wiring: load the wasm module, hold the one Session, redraw on change.

import init, { Session } from './pkg/attitude_lab.js';
import { renderCaptures, showFileError } from './captures.js';
import { drawOnCanvas, layoutCharts } from './charts.js';
import { saveText } from './download.js';
import { setupFileDrop } from './files.js';
import { setupLive } from './live.js';
import { renderLiveMethods, renderSettings, watchSettings } from './settings.js';
import { renderTables } from './tables.js';

const $ = (id) => document.getElementById(id);
const status = $('status');
let session;
let generation = 0;

function setStatus(text, kind = '') {
  status.textContent = text;
  status.className = kind;
}

/** Lets the browser paint and handle input between long steps. */
const yieldToBrowser = () => new Promise((resolve) => setTimeout(resolve, 0));

function errorText(error) {
  return error instanceof Error ? error.message : String(error);
}

function fileStem() {
  const analysed = session.captures().find((c) => c.analysed);
  return analysed ? analysed.name.replace(/\.[^.]*$/, '') : 'attitude-lab';
}

/** Re-renders everything from the session; a newer call cancels an older one. */
async function refresh() {
  const mine = ++generation;
  // The latest refresh started; `ready` below is the latest one finished.
  document.body.dataset.started = String(mine);
  const stale = () => mine !== generation;
  setStatus('Analysing…', 'busy');
  const captures = session.captures();
  const methods = session.methods();
  renderSettings($('settings'), session.settings(), methods, captures, session.calibrationChoice);
  renderLiveMethods($('live-method'), methods, session.settings().liveMethod);
  renderCaptures($('capture-list').tBodies[0], captures, captureActions);
  if (captures.length === 0) {
    $('charts').replaceChildren();
    $('charts').dataset.keys = '';
    $('tables').replaceChildren();
    setStatus('No capture loaded: drop capture files, or load the simulated sample.');
    return;
  }

  await yieldToBrowser();
  if (stale()) return;
  let tables;
  try {
    tables = session.tables();
  } catch (error) {
    renderCaptures($('capture-list').tBodies[0], captures, captureActions, errorText(error));
    setStatus(`The analysis failed: ${errorText(error)}`, 'error');
    return;
  }
  renderTables($('tables'), tables);

  const canvases = layoutCharts($('charts'), session.charts(), fileStem());
  for (const [key, canvas] of canvases) {
    await yieldToBrowser();
    if (stale()) return;
    try {
      drawOnCanvas(canvas, (target, ratio) => session.drawChart(key, target, ratio));
    } catch (error) {
      setStatus(`The ${key} chart failed: ${errorText(error)}`, 'error');
      return;
    }
  }
  const analysed = captures.find((c) => c.analysed);
  const preset = session.settings().preset;
  setStatus(`Analysed ${analysed.name} (${preset} preset); ${captures.length} captures loaded.`);
  document.body.dataset.ready = String(mine);
}

function act(change) {
  try {
    change();
  } catch (error) {
    setStatus(errorText(error), 'error');
  }
  refresh();
}

const captureActions = {
  select: (index) => act(() => session.select(index)),
  setRole: (index, role) => act(() => session.setRole(index, role)),
  remove: (index) => act(() => session.removeCapture(index)),
  download: (index) => saveText(session.captureName(index), session.captureCsv(index)),
  removeTruth: (index) => act(() => session.removeTruth(index)),
  attachTruth: async (index, file) => {
    const bytes = new Uint8Array(await file.arrayBuffer());
    try {
      session.attachTruth(index, file.name, bytes);
    } catch (error) {
      showFileError($('file-errors'), errorText(error));
    }
    refresh();
  },
};

function addFiles(files) {
  for (const { name, bytes } of files) {
    try {
      session.addFile(name, bytes);
    } catch (error) {
      // The other captures stay loaded; the error stays until dismissed.
      showFileError($('file-errors'), errorText(error));
    }
  }
  refresh();
}

function wire() {
  setupFileDrop({ zone: $('drop-zone'), button: $('choose-files'), input: $('file-input'), onFiles: addFiles });
  $('load-sample').addEventListener('click', () => act(() => session.loadSample(1)));
  $('live-method').addEventListener('change', (event) => act(() => session.setSetting('live-method', event.target.value)));
  watchSettings($('settings'), (name, value) => {
    $('settings-error').textContent = '';
    try {
      if (name === 'calibration') session.setCalibration(value);
      else session.setSetting(name, value);
    } catch (error) {
      $('settings-error').textContent = errorText(error);
    }
    refresh();
  });
  $('export-results').addEventListener('click', () => {
    try {
      const { name, text } = session.resultsCsv();
      saveText(name, text);
    } catch (error) {
      setStatus(errorText(error), 'error');
    }
  });
  $('export-summary').addEventListener('click', () => {
    try {
      saveText(`${fileStem()}_summary.txt`, session.summary(), 'text/plain');
    } catch (error) {
      setStatus(errorText(error), 'error');
    }
  });
  setupLive({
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
    },
    onCapture: () => refresh(),
  });
  let resizeTimer;
  window.addEventListener('resize', () => {
    clearTimeout(resizeTimer);
    resizeTimer = setTimeout(refresh, 200);
  });
}

async function main() {
  await init();
  session = new Session();
  wire();
  session.loadSample(1);
  await refresh();
}

main().catch((error) => setStatus(`The analysis module failed to load: ${errorText(error)}`, 'error'));
