// The page's handle on the analysis worker: every Session method, called by
// name, answers a promise. Byte arrays are handed over, not copied.

/**
 * Starts the worker. `onProgress({stage, fraction})` hears what a long call
 * is computing. The result is a proxy: `await session.captures()`.
 */
export function startSession({ onProgress = () => {} } = {}) {
  const worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
  const pending = new Map();
  let next = 0;
  worker.addEventListener('message', ({ data }) => {
    if (data.progress) {
      onProgress(data.progress);
      return;
    }
    const call = pending.get(data.id);
    pending.delete(data.id);
    if (data.error !== undefined) call?.reject(new Error(data.error));
    else call?.resolve(data.result);
  });
  worker.addEventListener('error', (event) => {
    const error = new Error(`The analysis worker failed: ${event.message ?? 'unknown error'}`);
    for (const call of pending.values()) call.reject(error);
    pending.clear();
  });
  const call = (name, args) => new Promise((resolve, reject) => {
    const id = ++next;
    pending.set(id, { resolve, reject });
    const transfer = args.filter((a) => a instanceof Uint8Array && a.byteLength === a.buffer.byteLength).map((a) => a.buffer);
    worker.postMessage({ id, name, args }, transfer);
  });
  return new Proxy({}, { get: (_, name) => (name === 'then' ? undefined : (...args) => call(name, args)) });
}

/**
 * Has the worker draw chart `key` (with `method`, `drawChart` or
 * `liveDraw`) at `canvas`'s CSS size in device pixels, and shows it there.
 */
export async function drawInto(session, canvas, key, method = 'drawChart') {
  const ratio = window.devicePixelRatio || 1;
  const width = Math.max(1, Math.round(canvas.clientWidth * ratio));
  const height = Math.max(1, Math.round(canvas.clientHeight * ratio));
  const bitmap = await session[method](key, width, height, ratio);
  if (canvas.width !== width) canvas.width = width;
  if (canvas.height !== height) canvas.height = height;
  const context = canvas.getContext('2d');
  context.clearRect(0, 0, width, height);
  context.drawImage(bitmap, 0, 0);
  bitmap.close();
}
