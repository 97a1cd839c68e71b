// The analysis, off the main thread: this worker holds the one Session (the
// wasm core) and answers the page's calls one at a time, in order. Charts
// are drawn here by Rust on offscreen canvases and sent back as bitmaps, so
// the page's thread only shows results and never waits on a computation.

import init, { Session } from './pkg/attitude_lab.js';

let session = null;
let loadError = null;
const ready = init().then(
  () => { session = new Session(); },
  (error) => { loadError = error; },
);

const message = (error) => (error instanceof Error ? error.message : String(error));

/**
 * A chart drawn at `width`×`height` device pixels: `{bitmap, frames}`, its
 * ImageBitmap and where its panels lie (see Session.drawChart).
 */
function bitmap(draw, width, height, ratio) {
  const canvas = new OffscreenCanvas(Math.max(1, width), Math.max(1, height));
  const frames = draw(canvas, ratio) ?? [];
  return { bitmap: canvas.transferToImageBitmap(), frames };
}

// Calls that need the worker's side: canvases and progress messages.
const local = {
  drawChart: (key, width, height, ratio) => bitmap((canvas, r) => session.drawChart(key, canvas, r), width, height, ratio),
  liveDraw: (key, width, height, ratio) => bitmap((canvas, r) => session.liveDraw(key, canvas, r), width, height, ratio),
  analyse: () => session.analyse((stage, fraction) => postMessage({ progress: { stage, fraction } })),
};

self.onmessage = async ({ data: { id, name, args } }) => {
  await ready;
  try {
    if (loadError) throw new Error(`The analysis module failed to load: ${message(loadError)}`);
    let result;
    if (name in local) {
      result = local[name](...args);
    } else {
      const member = session[name];
      result = typeof member === 'function' ? member.apply(session, args) : member;
    }
    postMessage({ id, result }, result?.bitmap instanceof ImageBitmap ? [result.bitmap] : []);
  } catch (error) {
    postMessage({ id, error: message(error) });
  }
};
