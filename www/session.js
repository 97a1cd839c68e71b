// The page's handle on the analysis worker: every Session method, called by
// name, answers a promise. Byte arrays are handed over, not copied; a File
// goes as a handle, and the worker reads it.

/**
 * Starts the worker. `onProgress({stage, fraction})` hears what a long call
 * is computing. The result is a proxy: `await session.captures()`; and
 * `session.restart()`, which moves the whole workspace into a fresh worker.
 */
export function startSession({ onProgress = () => {} } = {}) {
  const pending = new Map();
  let next = 0;
  let worker = null;
  const spawn = () => {
    const fresh = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
    fresh.addEventListener('message', ({ data }) => {
      if (data.progress) {
        onProgress(data.progress);
        return;
      }
      const call = pending.get(data.id);
      pending.delete(data.id);
      if (data.error !== undefined) call?.reject(new Error(data.error));
      else call?.resolve(data.result);
    });
    fresh.addEventListener('error', (event) => {
      const error = new Error(`The analysis worker failed: ${event.message ?? 'unknown error'}`);
      for (const call of pending.values()) call.reject(error);
      pending.clear();
    });
    return fresh;
  };
  worker = spawn();
  const call = (name, args) => new Promise((resolve, reject) => {
    const id = ++next;
    pending.set(id, { resolve, reject });
    const transfer = args.filter((a) => a instanceof Uint8Array && a.byteLength === a.buffer.byteLength).map((a) => a.buffer);
    worker.postMessage({ id, name, args }, transfer);
  });
  // A wasm module's memory only grows: after a big capture is removed, the
  // workspace moves (as a saved workspace) into a new worker, and the old
  // one's memory goes back to the browser.
  const restart = async () => {
    // Its bytes pass from the old worker to the new one moved, not copied
    // or encoded here: a million rows' workspace as a string held this
    // thread 0.25 s.
    const saved = await call('saveWorkspace', []);
    const old = worker;
    worker = spawn();
    old.terminate();
    await call('addFile', ['workspace.attitudelab', saved]);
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
