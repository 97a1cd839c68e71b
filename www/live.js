// The live panel: connect, counters, recording, and the live plots redrawn
// on every animation frame that has new data.

import { drawOnCanvas } from './charts.js';
import { openPort, serialAvailable, unavailableReason } from './serial.js';

/**
 * Wires the live panel. `session` is the wasm Session; `onCapture(index)`
 * runs after a recording was added to the captures.
 */
export function setupLive({ session, elements, onCapture }) {
  const { connect, disconnect, rezero, baud, support, message, counters, recordCount, recordRole, recordStart, recordStop, section, sensorsCanvas, attitudeCanvas } = elements;
  let connection = null;
  let dirty = false;
  let framesDrawn = 0;
  let framesPerSecond = 0;
  let frameWindowStart = performance.now();

  const say = (text, isError = false) => {
    message.textContent = text;
    message.classList.toggle('error', isError);
  };

  if (!serialAvailable()) {
    connect.disabled = true;
    support.textContent = unavailableReason();
  } else {
    support.textContent = 'Connect the board by USB, click Connect board and choose its port. Hold it still for a second: the live attitude starts from there.';
  }

  const setConnected = (connected) => {
    connect.disabled = connected || !serialAvailable();
    disconnect.disabled = !connected;
    rezero.disabled = !connected;
    baud.disabled = connected;
    recordStart.disabled = !connected;
    recordStop.disabled = true;
  };
  setConnected(false);

  const added = (index, why) => {
    if (index === undefined || index === null) return false;
    say(`${why}: recorded ${session.captureName(index)} (${session.captures()[index].rows} samples) and added it to the captures.`);
    onCapture(index);
    return true;
  };

  let segmentsSeen = 1;
  const renderCounters = () => {
    const status = session.liveStatus(performance.now());
    if (!status) return;
    if (status.segments > segmentsSeen) {
      segmentsSeen = status.segments;
      say(`The board restarted (its stream header came again): segment ${status.segments} begins; the live attitude settles again and the recording goes on, with a note where it happened.`);
    }
    const stream = status.header ?? (status.settled ? 'no stream header' : 'hold the board still…');
    const recording = status.recorded === null
      ? 'not recording'
      : `recording: ${status.recorded}${status.recordTarget ? ` / ${status.recordTarget}` : ''} samples`;
    const values = {
      'lines-per-second': status.linesPerSecond.toFixed(0),
      'sample-rate': `${status.sampleRateHz.toFixed(1)} Hz`,
      samples: String(status.samples),
      invalid: String(status.invalid) + (status.overlong ? ` (${status.overlong} overlong)` : ''),
      'frames-per-second': framesPerSecond.toFixed(0),
      recording,
      stream: status.stalledS !== null
        ? `stalled: no data for ${status.stalledS.toFixed(0)} s — is the board still sending?`
        : stream + (status.segments > 1 ? ` (segment ${status.segments})` : ''),
    };
    for (const [key, value] of Object.entries(values)) counters.querySelector(`[data-counter="${key}"]`).textContent = value;
    counters.querySelector('[data-counter="stream"]').classList.toggle('error', status.stalledS !== null);
    recordStop.disabled = status.recorded === null;
  };

  const frame = (now) => {
    if (!connection) return;
    if (dirty) {
      dirty = false;
      try {
        drawOnCanvas(sensorsCanvas, (canvas, ratio) => session.liveDraw('live-sensors', canvas, ratio));
        drawOnCanvas(attitudeCanvas, (canvas, ratio) => session.liveDraw('live-attitude', canvas, ratio));
        framesDrawn += 1;
      } catch (error) {
        say(`The live plots failed: ${error.message ?? error}`, true);
      }
    }
    if (now - frameWindowStart >= 1000) {
      framesPerSecond = (framesDrawn * 1000) / (now - frameWindowStart);
      framesDrawn = 0;
      frameWindowStart = now;
    }
    renderCounters();
    requestAnimationFrame(frame);
  };

  const onData = (bytes) => {
    try {
      added(session.liveFeed(bytes, performance.now()), 'Done');
    } catch (error) {
      say(error.message ?? String(error), true);
    }
    dirty = true;
  };

  const onEnd = (error) => {
    connection = null;
    setConnected(false);
    const kept = session.liveDisconnect();
    renderCounters();
    if (error) {
      const what = `The board was disconnected (${error.message ?? error})`;
      if (!added(kept, what)) say(`${what}. Everything recorded before is kept in the captures.`, true);
      else message.classList.add('error');
    } else if (!added(kept, 'Disconnected')) {
      say('Disconnected.');
    }
  };

  connect.addEventListener('click', async () => {
    say('Choose the board\'s port…');
    try {
      segmentsSeen = 1;
      session.liveStart();
      connection = await openPort({ baudRate: Number(baud.value), onData, onEnd });
    } catch (error) {
      connection = null;
      setConnected(false);
      say(error.name === 'NotFoundError' ? 'No port was chosen.' : `Could not open the port: ${error.message ?? error}`, error.name !== 'NotFoundError');
      return;
    }
    setConnected(true);
    section.hidden = false;
    say(`Connected at ${baud.value} baud.`);
    framesDrawn = 0;
    frameWindowStart = performance.now();
    requestAnimationFrame(frame);
  });

  disconnect.addEventListener('click', () => connection?.close());

  rezero.addEventListener('click', () => {
    try {
      session.liveRezero();
      say('Hold the board still: the live attitude restarts from the next second of samples.');
    } catch (error) {
      say(error.message ?? String(error), true);
    }
  });

  recordStart.addEventListener('click', () => {
    const count = Math.max(0, Math.floor(Number(recordCount.value) || 0));
    try {
      session.liveRecord(count, recordRole.value);
      say(count > 0 ? `Recording ${count} samples…` : 'Recording until Stop…');
      recordStop.disabled = false;
    } catch (error) {
      say(error.message ?? String(error), true);
    }
  });

  recordStop.addEventListener('click', () => {
    if (!added(session.liveStopRecording(), 'Stopped')) say('Stopped before any sample arrived: nothing recorded.');
  });
}
