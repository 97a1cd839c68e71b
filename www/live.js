// The live panel: connect, counters, recording, and the live plots and the
// board in 3D, redrawn on every animation frame that has new data.

import { openPort, serialAvailable, unavailableReason } from './serial.js';
import { drawInto } from './session.js';

/**
 * Wires the live panel. `session` is the worker's Session (every call a
 * promise); `onCapture(index, name)` runs after a recording was added to the
 * captures. Returns `{connected()}`: whether a board is streaming.
 */
export function setupLive({ session, elements, onCapture }) {
  const { connect, disconnect, rezero, baud, support, message, counters, recordCount, recordRole, recordStart, recordStop, section, sensorsCanvas, attitudeCanvas, boardCanvas } = elements;
  let connection = null;
  let dirty = false;
  // One drawing and one status request in flight at a time: frames that
  // come while the worker is busy are skipped, not queued.
  let drawing = false;
  let asking = false;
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

  const added = async (index, why) => {
    if (index === undefined || index === null) return false;
    const [name, captures] = await Promise.all([session.captureName(index), session.captures()]);
    say(`${why}: recorded ${name} (${captures[index].rows} samples) and added it to the captures. It is kept in this page only: download it (CSV) or save the workspace to keep it (leaving the page asks first until then).`);
    onCapture(index, name);
    return true;
  };

  let segmentsSeen = 1;
  // Whether the recording under way was asked for until Stop (a count of 0).
  let untilStop = false;
  const renderCounters = async () => {
    const status = await session.liveStatus(performance.now());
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
      // A stream whose last column holds timestamps (another sketch's) is read as such: said here.
      'sample-rate': `${status.sampleRateHz.toFixed(1)} Hz${status.timeColumn === 'timestamp' ? ' (times from timestamps)' : ''}`,
      samples: String(status.samples),
      invalid: String(status.invalid) + (status.overlong ? ` (${status.overlong} overlong)` : ''),
      'frames-per-second': framesPerSecond.toFixed(0),
      recording,
      // Once disconnected the counts stay as they ended; the stream is no longer waited for.
      stream: connection === null
        ? 'disconnected'
        : status.stalledS !== null
        ? `stalled: no data for ${status.stalledS.toFixed(0)} s — is the board still sending?`
        : stream + (status.segments > 1 ? ` (segment ${status.segments})` : ''),
    };
    for (const [key, value] of Object.entries(values)) counters.querySelector(`[data-counter="${key}"]`).textContent = value;
    counters.querySelector('[data-counter="stream"]').classList.toggle('error', connection !== null && status.stalledS !== null);
    recordStop.disabled = status.recorded === null;
  };

  const frame = (now) => {
    if (!connection) return;
    if (dirty && !drawing) {
      dirty = false;
      drawing = true;
      Promise.all([
        drawInto(session, sensorsCanvas, 'live-sensors', 'liveDraw'),
        drawInto(session, attitudeCanvas, 'live-attitude', 'liveDraw'),
        drawInto(session, boardCanvas, 'live-board', 'liveDraw'),
      ]).then(
        () => { framesDrawn += 1; },
        (error) => say(`The live plots failed: ${error.message ?? error}`, true),
      ).finally(() => { drawing = false; });
    }
    if (now - frameWindowStart >= 1000) {
      framesPerSecond = (framesDrawn * 1000) / (now - frameWindowStart);
      framesDrawn = 0;
      frameWindowStart = now;
    }
    if (!asking) {
      asking = true;
      // One that fails (the module stopped, say) is asked again next frame.
      renderCounters().catch(() => {}).finally(() => { asking = false; });
    }
    requestAnimationFrame(frame);
  };

  const onData = (bytes) => {
    // A recording until Stop ends by itself only when the page's room for captures is full.
    session.liveFeed(bytes, performance.now()).then((index) => added(index, untilStop ? 'The page\'s room for captures is full, so the recording stopped' : 'Done')).catch(
      (error) => say(error.message ?? String(error), true),
    );
    dirty = true;
  };

  const onEnd = async (error) => {
    connection = null;
    setConnected(false);
    try {
      const kept = await session.liveDisconnect();
      await renderCounters();
      if (error) {
        const what = `The board was disconnected (${error.message ?? error})`;
        if (!(await added(kept, what))) say(`${what}. Everything recorded before is kept in the captures.`, true);
        else message.classList.add('error');
      } else if (!(await added(kept, 'Disconnected'))) {
        say('Disconnected.');
      }
    } catch (failure) {
      say(`Disconnected: ${failure.message ?? failure}`, true);
    }
  };

  connect.addEventListener('click', async () => {
    say('Choose the board\'s port…');
    try {
      segmentsSeen = 1;
      await session.liveStart();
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

  rezero.addEventListener('click', async () => {
    try {
      await session.liveRezero();
      say('Hold the board still: the live attitude restarts from the next second of samples.');
    } catch (error) {
      say(error.message ?? String(error), true);
    }
  });

  recordStart.addEventListener('click', async () => {
    const count = Math.max(0, Math.floor(Number(recordCount.value) || 0));
    try {
      await session.liveRecord(count, recordRole.value);
      untilStop = count === 0;
      const most = untilStop ? (await session.liveStatus(performance.now()))?.recordTarget : null;
      say(count > 0 ? `Recording ${count} samples…` : `Recording until Stop${most ? ` (at most ${most} samples: the page's room for captures)` : ''}…`);
      recordStop.disabled = false;
    } catch (error) {
      say(error.message ?? String(error), true);
    }
  });

  recordStop.addEventListener('click', async () => {
    try {
      if (!(await added(await session.liveStopRecording(), 'Stopped'))) say('Stopped before any sample arrived: nothing recorded.');
    } catch (error) {
      say(error.message ?? String(error), true);
    }
  });

  // Recording while the Stop button can stop it (the counters say so).
  return { connected: () => connection !== null, recording: () => connection !== null && !recordStop.disabled };
}
