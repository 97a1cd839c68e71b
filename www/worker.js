// The analysis, off the main thread: this worker holds the one Session (the
// wasm core) and answers the page's calls one at a time, in order. Charts
// are drawn here by Rust on offscreen canvases and sent back as bitmaps, so
// the page's thread only shows results and never waits on a computation.
// An analysis hands its offline method to a second worker (helper.js), so
// the two run on two cores.

import init, { Session, reserveMemory } from './pkg/attitude_lab.js';

let session = null;
let loadError = null;
const ready = init().then(
  () => { session = new Session(); },
  (error) => { loadError = error; },
);

// The canvas's text warmed while the module loads (its fetch and compiling
// go on meanwhile): a fresh worker's first measured text waits for the
// fonts to be found (33 to 36 ms here), which the first chart drawn, the
// sample's raw sensors, would wait for otherwise (in three traces each it
// was drawn in 46 to 91 ms with this, 104 to 121 ms without).
try {
  const context = new OffscreenCanvas(1, 1).getContext('2d');
  context.font = 'normal 12px sans-serif';
  context.measureText('0');
  context.fillText('0', 0, 1);
} catch {
  // The first chart then finds them.
}

const message = (error) => (error instanceof Error ? error.message : String(error));

// A helper that ran a job this big (bytes) is replaced by a fresh one, so
// that the memory it grew to goes back to the browser (a wasm memory only
// grows); a small one stays, ready for the next analysis.
const RECYCLE_BYTES = 8 << 20;

let helper = null;
// The helpers running a job.
const working = new WeakSet();
const spawnHelper = () => {
  try {
    helper = new Worker(new URL('./helper.js', import.meta.url), { type: 'module' });
  } catch {
    helper = null; // No nested workers here: every method runs in this one.
  }
};
spawnHelper();

/**
 * Sends `job` (bytes from Session.analyse) to the helper, with a channel of
 * its own for the answer, so an answer can only reach the analysis that
 * asked for it. Answers `{answer, readings, share, abandon}`: the promise of
 * the answer, then of the readings of the helper's share of the angles, each
 * null when the helper failed before sending it (then this worker does that
 * part); a function that sends the helper the estimates of that share
 * (bytes from Session.analyse), which it reads once it has answered
 * (without them, null, it runs those methods again); and a function that
 * drops the job (the helper is replaced, its work for nothing).
 */
function runElsewhere(job) {
  const current = helper;
  if (prepared?.helper === current) prepared = null;
  working.add(current);
  const recycle = job.byteLength > RECYCLE_BYTES;
  const { port1, port2 } = new MessageChannel();
  let answered;
  const answer = new Promise((resolve) => { answered = resolve; });
  let finish;
  const readings = new Promise((resolve) => {
    const failed = (event) => {
      console.warn(`The second worker failed; this one does its part: ${event.message ?? 'unknown error'}`);
      finish?.(null);
    };
    // Ends the job with `value` its readings: whatever has not come is null.
    finish = (value) => {
      if (!finish) return;
      finish = null;
      working.delete(current);
      port1.close();
      current.removeEventListener('error', failed);
      if (recycle || value === null) replace(current);
      answered(null);
      resolve(value);
    };
    port1.onmessage = ({ data }) => {
      if (data.answer !== undefined) answered(data.answer);
      else if (data.readings !== undefined) finish?.(data.readings);
      else {
        console.warn(`The second worker failed; this one does its part: ${data.error}`);
        finish?.(null);
      }
    };
    current.addEventListener('error', failed);
  });
  current.postMessage({ job }, [job.buffer, port2]);
  const share = (estimates) => port1.postMessage({ estimates: estimates ?? null }, estimates ? [estimates.buffer] : []);
  return { answer, readings, share, abandon: () => finish?.(null) };
}

/** Puts a fresh helper in place of `old` (if it is still the one in use). */
function replace(old) {
  old.terminate();
  if (helper === old) spawnHelper();
}

const report = (stage, fraction) => postMessage({ progress: { stage, fraction } });

// The job handed to the helper, from the call that handed it until the
// analysis reads its answer: an analysis begun (analyseFirst) hands it off,
// the next call (analyse) goes on with the same analysis.
let handed = null;

/** Hands `job` to the helper, dropping one handed before: a new job means a new analysis. */
function offer(job) {
  if (!helper) return false;
  handed?.abandon();
  handed = runElsewhere(job);
  return true;
}

/** Drops the job handed off, if there is one: its analysis failed. */
function dropHanded() {
  handed?.abandon();
  handed = null;
}

/** Begins the analysis (TRIAD alone, its method handed off): the charts that can be drawn now. */
function analyseFirst() {
  // A new analysis: what was drawn ahead shows another.
  forgetAhead();
  try {
    return session.analyseFirst(report, offer);
  } catch (error) {
    dropHanded();
    throw error;
  }
}

/** Analyses, handing the offline method to the helper while the rest runs here. */
async function analyse() {
  let waiting;
  // The share's estimates go to the helper as soon as they have run (its
  // methods run first here), so that it has them once it has answered.
  let shared = false;
  const share = (estimates) => {
    shared = true;
    handed?.share(estimates);
  };
  try {
    waiting = session.analyse(report, offer, share);
  } catch (error) {
    dropHanded();
    throw error;
  }
  const mine = handed;
  handed = null;
  // A wait always follows a job handed off; without one, the method would run here.
  if (!waiting) {
    mine?.abandon();
    return;
  }
  // A job always hears of its share's estimates: none sent, it runs them.
  if (!shared) mine?.share(null);
  // The answer first; then, while the helper reads its share of the angles,
  // this worker reads the others, and then takes the helper's readings.
  // (Not awaited, the helper's readings end its job when they come.)
  if (session.finishAnalysis(mine ? await mine.answer : null, report)) {
    session.completeAnalysis(mine ? await mine.readings : null, report);
  }
}

// One canvas per chart, kept from one drawing to the next: a canvas made
// afresh for every drawing cost the browser more than drawing a small chart
// did (another Euler sequence, ten charts, took a tenth less time at a
// million rows with them kept, more on smaller captures). Each drawing sets
// every style it uses, and handing the bitmap over leaves the canvas blank.
const canvases = new Map();

/**
 * Chart `key` drawn by `draw` at `width`×`height` device pixels:
 * `{bitmap, frames}`, its ImageBitmap and where its panels lie (see
 * Session.drawChart).
 */
function bitmap(key, draw, width, height, ratio) {
  const [w, h] = [Math.max(1, width), Math.max(1, height)];
  let canvas = canvases.get(key);
  if (!canvas) {
    canvas = new OffscreenCanvas(w, h);
    canvases.set(key, canvas);
  } else if (canvas.width !== w || canvas.height !== h) {
    canvas.width = w;
    canvas.height = h;
  }
  try {
    const frames = draw(canvas, ratio) ?? [];
    return { bitmap: canvas.transferToImageBitmap(), frames };
  } catch (error) {
    // A drawing that failed half-way may have left its canvas in any state.
    canvases.delete(key);
    throw error;
  }
}

// Charts drawn while idle as they would be in the other Euler sequence
// (see Session.drawAhead): key → {stamp, width, height, ratio, bitmap,
// frames}, one a chart. A switch then shows them at once rather than
// drawing them (at a million rows, about 90 ms for ten charts).
const ahead = new Map();

/**
 * Draws chart `key` at `width`×`height` device pixels as a switch of the
 * Euler sequence would show it, and keeps it for then; answers whether
 * there was anything to draw.
 */
function drawAhead(key, width, height, ratio) {
  const wanted = session.stampAhead(key);
  const kept = ahead.get(key);
  if (wanted !== undefined && shows(kept, wanted, width, height, ratio)) return true;
  kept?.bitmap.close();
  ahead.delete(key);
  // Nothing to draw ahead (a chart without angles, or nothing read ahead).
  if (wanted === undefined) return false;
  let stamp = null;
  const drawn = bitmap(`ahead ${key}`, (canvas, r) => {
    const answer = session.drawAhead(key, canvas, r);
    stamp = answer?.stamp ?? null;
    return answer?.frames;
  }, width, height, ratio);
  if (stamp === null) {
    drawn.bitmap.close();
    return false;
  }
  ahead.set(key, { stamp, width, height, ratio, ...drawn });
  return true;
}

/** Whether drawing ahead `kept` (if any) is chart `stamp` at that size. */
function shows(kept, stamp, width, height, ratio) {
  return kept?.stamp === stamp && kept.width === width && kept.height === height && kept.ratio === ratio;
}

/** Lets every drawing ahead go (its memory with it). */
function forgetAhead() {
  for (const { bitmap: kept } of ahead.values()) kept.close();
  ahead.clear();
}

/** Chart `key` drawn ahead, `{bitmap, frames}`, if it shows what drawing it now would. */
function drawnAhead(key, width, height, ratio) {
  const kept = ahead.get(key);
  if (!kept || !shows(kept, session.chartStamp(key), width, height, ratio)) return null;
  ahead.delete(key);
  return { bitmap: kept.bitmap, frames: kept.frames };
}

// When files are dropped, both workers write once to each page of the
// memory they will soon need (see reserveMemory): a page first written
// costs a fault. Here, before the files are read (as they come, see
// addFile), what reading them takes: their counts and times, 0.6 of the
// file at a million rows (the file's bytes never all come here). In the
// helper, once a file is read and while it waits for its job, most of what
// the job takes (its counts and the smoother's state: 144 MiB at a million
// rows, 3.9 times the file). Drops of a million rows, medians of the paired
// differences: with the helper writing at once, in eight rounds on a busy
// machine the raw sensors came 0.065 s sooner, TRIAD's chart 0.061 s and
// everything 0.25 s, but in calm ones the first charts came from 0.004 s
// sooner to 0.015 s later; with it writing once the file is read, in twenty
// calm rounds (three sets) the first charts came from 0.007 s sooner to
// 0.007 s later and everything 0.017 to 0.036 s sooner. Here, since this
// worker reads the files itself, writing twice the file first (as when the
// page's thread read them) took 26 ms before the reading could begin, 0.6
// of it 4 ms; in five paired drops everything was drawn 0.035 s sooner
// (median of the differences) with 0.6 than with nothing written first.
// In bytes a byte of file:
const RESERVE_HERE = 0.6;
const RESERVE_HELPER = 3.5;
// A helper made ready that no job came to in this long is replaced, so
// that the memory goes back to the browser (ms).
const PREPARED_HELPER_MS = 10000;
// The last drop's mark, `{helper}`, until that helper gets a job.
let prepared = null;

// The helper's share of the memory for the files being read, told it once
// they are (while they are, this worker and the browser's reading of the
// disk are busy, and a third thread writing would slow them on two cores).
let helperBytes = 0;

/** Makes room here for files of `bytes` about to be read, and keeps the helper's share. */
function prepare(bytes) {
  helperBytes += RESERVE_HELPER * bytes;
  reserveMemory(RESERVE_HERE * bytes);
}

/** Has the helper make its room, now that a file is read. */
function prepareHelper() {
  const bytes = helperBytes;
  helperBytes = 0;
  // A helper at work on a job is left to it (a big one replaces it after).
  if (bytes > 0 && helper && !working.has(helper)) {
    helper.postMessage({ prepare: bytes });
    // Each drop's own mark: a later drop's makes a new wait.
    const mine = { helper };
    prepared = mine;
    setTimeout(() => {
      if (prepared === mine) {
        prepared = null;
        replace(mine.helper);
      }
    }, PREPARED_HELPER_MS);
  }
}

/**
 * Adds `file` as `name` (see Session.addFile): a File is read here as it
 * comes from disk, its chunks handed to the session as they come, so that
 * a capture's lines are read while the rest is on its way (the progress
 * bar shows how much is read); bytes are added at once.
 */
async function addFile(name, file) {
  if (!(file instanceof Blob)) return session.addFile(name, file);
  session.beginFile(name, file.size);
  const reader = file.stream().getReader();
  let read = 0;
  for (;;) {
    let chunk;
    try {
      chunk = await reader.read();
    } catch (error) {
      session.dropFile();
      throw new Error(`${name} could not be read: ${message(error)}`);
    }
    if (chunk.done) break;
    try {
      session.feedFile(chunk.value);
    } catch (error) {
      session.dropFile();
      reader.cancel().catch(() => {});
      throw error;
    }
    read += chunk.value.length;
    report(`reading ${name}`, read / Math.max(1, file.size));
  }
  return session.endFile();
}

// Calls that need the worker's side: canvases, progress messages, the helper.
/** The results file gathered so far (see resultsCsvPart), as a Blob. */
let results = null;

/** How often (in bytes) the results file gathered is read back. */
const CHECK_BYTES = 256 * 2 ** 20;

/** Reads `blob`'s last byte; an error if the browser could not keep it. */
async function readable(blob) {
  try {
    await blob.slice(Math.max(0, blob.size - 1)).arrayBuffer();
  } catch {
    const size = blob.size >= 1e9 ? `${(blob.size / 1e9).toFixed(1)} GB` : `${Math.ceil(blob.size / 1e6)} MB`;
    results = null;
    throw new Error(
      `The results file (${size} so far) is more than this browser can keep for a download (a private window keeps less, in memory only). ` +
        `Write it with the command line instead, which has no such limit: ${session.resultsCommand()}`,
    );
  }
}

const local = {
  prepare,
  addFile,
  // The results file's parts are gathered here, each added to a Blob (by
  // reference, no copy of what it holds) and dropped: the page's thread
  // only gets the whole as a Blob at the end (resultsCsv), since making one
  // of a million rows' parts (1.1 GB) there took it 0.6 s.
  // A browser keeps only so much in Blobs (Chromium in a private window,
  // which keeps them in memory only: five million rows' 5.6 GB were kept by
  // no error, then could not be read past some 2 GB, and the download
  // failed; with a profile on disk they downloaded): each time the file
  // passes another CHECK_BYTES its last byte is read back, and one that
  // cannot be is an error saying so, rather than a file offered that never
  // arrives.
  resultsCsvPart: async (index) => {
    if (index === 0) results = new Blob([]);
    const part = session.resultsCsvPart(index);
    if (!part) {
      await readable(results);
      return 0;
    }
    const checked = Math.floor(results.size / CHECK_BYTES);
    results = new Blob([results, part]);
    if (Math.floor(results.size / CHECK_BYTES) > checked) await readable(results);
    return part.length;
  },
  // A text the session makes (a capture in the lab's format, a saved
  // workspace, the lab report) as a Blob: a file of tens of MB crossing as a
  // string held the page's thread for a quarter of a second.
  textBlob: (name, type, ...args) => new Blob([session[name](...args)], { type: `${type};charset=utf-8` }),
  resultsCsv: () => {
    const whole = new Blob([results ?? new Blob([])], { type: 'text/csv;charset=utf-8' });
    results = null;
    return whole;
  },
  // The helper runs the warm-up's offline method and reads its share too;
  // what it answers is dropped.
  warmUp: (rows) => {
    let warming = null;
    let shared = false;
    const offerHelper = helper ? (job) => ((warming = runElsewhere(job)), true) : undefined;
    session.warmUp(rows, offerHelper, (estimates) => {
      shared = true;
      warming?.share(estimates);
    });
    // As after an analysis: a job always hears of its share's estimates.
    if (!shared) warming?.share(null);
  },
  drawChart: (key, width, height, ratio) => drawnAhead(key, width, height, ratio) ?? bitmap(`chart ${key}`, (canvas, r) => session.drawChart(key, canvas, r), width, height, ratio),
  drawAhead,
  // A capture removed may be the one drawn ahead (and the last one).
  removeCapture: (index) => {
    forgetAhead();
    return session.removeCapture(index);
  },
  liveDraw: (key, width, height, ratio) => bitmap(`live ${key}`, (canvas, r) => session.liveDraw(key, canvas, r), width, height, ratio),
  analyseFirst,
  analyse,
};

/** What of `result` is moved to the page rather than copied: a bitmap, bytes that fill their buffer. */
function transferable(result) {
  if (result?.bitmap instanceof ImageBitmap) return [result.bitmap];
  if (result instanceof Uint8Array && result.byteLength === result.buffer.byteLength) return [result.buffer];
  return [];
}

// A trap (a wasm RuntimeError: a panic, or memory run out) ends the
// module: its state may be half-changed, and every later call fails
// ("recursive use of an object", the object still borrowed). From the
// first one on, every call answers `trapped`, so that the page moves the
// workspace into a fresh worker (session.js) instead of calling a dead one.
let stopped = null;

/** Whether `error` says the module has stopped. */
const trap = (error) => error instanceof WebAssembly.RuntimeError || /recursive use of an object/.test(message(error));

async function answer({ id, name, args }) {
  try {
    if (loadError) throw new Error(`The analysis module failed to load: ${message(loadError)}`);
    if (stopped) throw stopped;
    let result;
    if (name in local) {
      result = await local[name](...args);
    } else {
      const member = session[name];
      result = typeof member === 'function' ? member.apply(session, args) : member;
    }
    postMessage({ id, result }, transferable(result));
  } catch (error) {
    if (!stopped && trap(error)) stopped = error;
    postMessage({ id, error: message(error), trapped: stopped !== null });
  } finally {
    if (name === 'addFile') prepareHelper();
  }
}

// One call at a time, in order, even while an analysis waits for the helper.
let queue = ready;
self.onmessage = ({ data }) => {
  queue = queue.then(() => answer(data));
};
