// The page's handle on the analysis worker: every Session method, called by
// name, answers a promise. Byte arrays are handed over, not copied; a File
// goes as a handle, and the worker reads it.

import { beforeSending, changeRecord, changes, kept } from './changes.js';

/** What the worker was doing in call `name` with `args`, for a message. */
function doing(name, args) {
  if (name === 'addFile' || name === 'attachTruth') return `reading ${args[name === 'addFile' ? 0 : 1]}`;
  if (name.startsWith('analyse') || name === 'tables') return 'analysing';
  if (name === 'drawChart' || name === 'drawAhead') return `drawing the ${args[0]} chart`;
  if (name === 'setSetting') return `setting ${args[0]}`;
  if (name === 'liveFeed') return 'reading the board\'s stream';
  return `running ${name}`;
}

/**
 * Starts the worker. `onProgress({stage, fraction})` hears what a long call
 * is computing. The result is a proxy: `await session.captures()`; and
 * `session.restart()`, which moves the whole workspace into a fresh worker.
 *
 * When the analysis module traps (a panic, or its memory run out), it
 * cannot go on: the workspace is made again in a fresh worker from the
 * calls that made it (the files read again, the settings set again; a
 * live recording from its text, one in progress from its start and the
 * bytes fed since), the call that trapped left out, and
 * `onRecovered({text, changed})` hears what happened (`changed`: whether
 * the call that trapped was one that changes the workspace). The calls
 * waiting then fail with that text (their errors' `recovered` is true).
 */
export function startSession({ onProgress = () => {}, onRecovered = () => {} } = {}) {
  const pending = new Map();
  let next = 0;
  let worker = null;
  // While the workspace is made again: a promise that then settles.
  let recovering = null;
  const spawn = () => {
    const fresh = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
    fresh.addEventListener('message', ({ data }) => {
      if (fresh !== worker) return;
      if (data.progress) {
        onProgress(data.progress);
        return;
      }
      const call = pending.get(data.id);
      pending.delete(data.id);
      if (data.error === undefined) {
        call?.resolve(data.result);
        return;
      }
      const error = new Error(data.error);
      if (!data.trapped) {
        call?.reject(error);
        return;
      }
      error.trapped = true;
      // While the workspace is made again, its own call that trapped.
      if (recovering) call?.reject(error);
      else recover(call, error);
    });
    fresh.addEventListener('error', (event) => {
      if (fresh !== worker) return;
      const error = new Error(`The analysis worker failed: ${event.message ?? 'unknown error'}`);
      for (const call of pending.values()) call.reject(error);
      pending.clear();
    });
    return fresh;
  };
  worker = spawn();
  /** Posts call `name` to the worker now. */
  const send = (name, args) => new Promise((resolve, reject) => {
    const id = ++next;
    pending.set(id, { name, args, resolve, reject });
    const transfer = args.filter((a) => a instanceof Uint8Array && a.byteLength === a.buffer.byteLength).map((a) => a.buffer);
    worker.postMessage({ id, name, args }, transfer);
  });
  /** Puts a fresh worker in place of the one in use. */
  const replace = () => {
    const old = worker;
    worker = spawn();
    old.terminate();
  };

  // What made the workspace, to make it again after a trap (see changes.js).
  const record = changeRecord(send);

  /**
   * Makes the workspace again in a fresh worker after `trapped` (a call,
   * if known) answered that the module stopped with `error`; the calls
   * still waiting fail once it is done.
   */
  const recover = (trapped, error) => {
    const waiting = [...pending.values()];
    pending.clear();
    const changed = trapped !== undefined && changes(trapped.name);
    const what = trapped ? ` while ${doing(trapped.name, trapped.args)}` : '';
    replace();
    recovering = (async () => {
      const failed = await record.replay(replace, trapped?.args);
      const restored = failed.length === 0
        ? 'a fresh one has read your files again and set your settings again: the workspace is as it was before'
        : `a fresh one has read your files again and set your settings again, except ${failed.join('; ')}`;
      return `The analysis module stopped${what} (${error.message}); ${restored}${changed ? ', without that step' : ''}.`;
    })().catch((failure) => `The analysis module stopped${what} (${error.message}), and could not be made again: ${failure.message ?? failure}. Reload the page and add your files again.`);
    recovering.then((text) => {
      recovering = null;
      const failure = new Error(text);
      // Shown by `onRecovered`.
      failure.recovered = true;
      trapped?.reject(failure);
      for (const call of waiting) call.reject(failure);
      onRecovered({ text, changed });
    });
  };

  const call = async (name, args) => {
    // Calls that come while the workspace is made again wait for the fresh worker.
    while (recovering) await recovering;
    if (!kept(name)) return send(name, args);
    // Kept before it is sent: its bytes are handed over (a live chunk is
    // kept only while a recording is in progress: see changes.js).
    const before = changes(name) ? beforeSending(args) : args;
    record.sending(name, args);
    let result;
    try {
      result = await send(name, args);
    } catch (error) {
      // Not one failed as the module stopped: the record made it again, or left it out.
      if (!error.recovered) record.failed(name, args);
      throw error;
    }
    record.keep(name, before, result);
    return result;
  };
  // A wasm module's memory only grows: after a big capture is removed, the
  // workspace moves (as a saved workspace) into a new worker, and the old
  // one's memory goes back to the browser.
  const restart = async () => {
    // Its bytes pass from the old worker to the new one moved, not copied
    // or encoded here: a million rows' workspace as a string held this
    // thread 0.25 s.
    const saved = await call('saveWorkspace', []);
    replace();
    await send('addFile', ['workspace.attitudelab', saved]);
  };
  return new Proxy({}, {
    get: (_, name) => {
      if (name === 'then') return undefined;
      if (name === 'restart') return restart;
      return (...args) => call(name, args);
    },
  });
}

/** The canvas's CSS box in device pixels, and the device pixel ratio. */
export function canvasSize(canvas) {
  const ratio = window.devicePixelRatio || 1;
  return { width: Math.max(1, Math.round(canvas.clientWidth * ratio)), height: Math.max(1, Math.round(canvas.clientHeight * ratio)), ratio };
}

/**
 * Has the worker draw chart `key` (with `method`, `drawChart` or
 * `liveDraw`) at `canvas`'s CSS size in device pixels, and shows it there.
 * Answers where its panels lie: `[{left, right, top, bottom, start, end}]`
 * in device pixels and s.
 */
export async function drawInto(session, canvas, key, method = 'drawChart') {
  const { width, height, ratio } = canvasSize(canvas);
  const { bitmap, frames } = await session[method](key, width, height, ratio);
  if (canvas.width !== width) canvas.width = width;
  if (canvas.height !== height) canvas.height = height;
  // Shown as it is, not copied: a 2D canvas would copy the bitmap in
  // (drawImage) and again when the page is painted, on the main thread.
  canvas.getContext('bitmaprenderer').transferFromImageBitmap(bitmap);
  return frames;
}
