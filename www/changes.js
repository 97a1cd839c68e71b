// The record of the calls that made the workspace what it is, so that a
// fresh worker can be given the same workspace after the analysis module
// traps (see session.js): the files as the browser's handles on them (read
// again from disk), a truth's bytes as a copy, a live recording as its CSV
// and its role, a recording in progress as its start and the bytes fed
// since (a copy, in blocks: some 1.2 KB a second at 30 Hz), every setting.

// The calls that change the workspace: each that succeeds is kept.
const CHANGES = new Set(['loadSample', 'addFile', 'attachTruth', 'removeTruth', 'removeCapture', 'setRole', 'select', 'setCalibration', 'setSetting', 'liveStart', 'liveDisconnect']);
// The calls whose answer may be the index of a live recording just added.
const RECORDINGS = new Set(['liveFeed', 'liveStopRecording', 'liveDisconnect']);
// Settings that only say what is shown, each set on its own: among the
// settings set in a row, only the last of each is kept (the cursor and the
// zoom change at every move).
const VIEW_SETTINGS = new Set(['cursor', 'view']);

// A recording's bytes are kept in blocks of this many: a chunk the serial
// port gives is some tens of bytes, and an object each would take several
// times its bytes.
const BLOCK_BYTES = 1 << 16;

/** The bytes a recording in progress was fed (answered), kept in blocks. */
class FedBytes {
  constructor() {
    this.blocks = [];
    this.current = new Uint8Array(BLOCK_BYTES);
    this.fill = 0;
  }

  append(bytes) {
    for (let from = 0; from < bytes.length;) {
      const count = Math.min(bytes.length - from, BLOCK_BYTES - this.fill);
      this.current.set(bytes.subarray(from, from + count), this.fill);
      this.fill += count;
      from += count;
      if (this.fill === BLOCK_BYTES) {
        this.blocks.push(this.current);
        this.current = new Uint8Array(BLOCK_BYTES);
        this.fill = 0;
      }
    }
  }

  /** Copies of the bytes in order, a block at most each (sending hands them over). */
  *pieces() {
    for (const block of this.blocks) yield block.slice();
    if (this.fill > 0) yield this.current.slice(0, this.fill);
  }
}

/** Whether call `name` changes the workspace. */
export const changes = (name) => CHANGES.has(name);

/** Whether call `name` is kept, may add a live recording to keep, or starts one. */
export const kept = (name) => CHANGES.has(name) || RECORDINGS.has(name) || name === 'liveRecord';

/**
 * An empty record. `send(name, args)` posts a call to the worker in use
 * now (a promise of its answer). Returns `{sending, keep, failed, replay}`:
 *
 * - `sending(name, args)` as call `name` is sent with `args` (before its
 *   bytes are handed over): a recording begun, the bytes it is fed, its
 *   end asked for, so that a recording in progress is made again with
 *   every chunk the old worker was sent, the one it trapped on left out;
 * - `keep(name, args, result)` after call `name` with `args` answered
 *   `result`: `args` as they were before the call was sent (its bytes are
 *   handed over then: see `beforeSending`);
 * - `failed(name, args)` after call `name` with `args` failed;
 * - `replay(replace, trapped)` makes the workspace again with every change
 *   kept, in a fresh worker (`trapped`: the arguments of the call that
 *   trapped, if known, left out of a recording in progress); a change that
 *   traps it again is left out (`replace()` then puts another fresh worker
 *   in place) and the rest made anew. Answers what could not be made
 *   again: `["label (why)"]`.
 */
export function changeRecord(send) {
  // `{name, setting, label, args()}` for each change kept, in the order
  // they ran (or `{label, run()}`: a recording in progress).
  const record = [];
  // The recording in progress, from its start sent: `{args, fed, at,
  // inflight, stop, entry}`: the bytes fed and answered, the clock of the
  // last, and the chunks sent and not answered yet, `{args, bytes, at}`
  // (`args`: the call's own array, to know the one that trapped).
  let recording = null;
  // The call that trapped, left out when the recording is made again.
  let trappedArgs = null;
  // The recording made again ended during a replay (its answer, kept once
  // the replay is done: the record does not change while it runs).
  let endedInReplay;

  /** The recording made again in the fresh worker: begun, fed, ended as asked. */
  const replayRecording = (begun) => async () => {
    // Its start was what trapped: it never began.
    if (begun.args === trappedArgs) {
      endedInReplay = null;
      return;
    }
    await send('liveRecord', begun.args);
    // Whether the recording ended with the bytes fed.
    const feed = async (bytes, at) => {
      const index = await send('liveFeed', [bytes, at]);
      if (typeof index === 'number') endedInReplay = index;
      return typeof index === 'number';
    };
    for (const piece of begun.fed.pieces()) if (await feed(piece, begun.at)) return;
    // Those sent and not answered, but the one that trapped: fed now, so kept as fed.
    for (const chunk of begun.inflight.splice(0).filter((c) => c.args !== trappedArgs)) {
      begun.fed.append(chunk.bytes);
      begun.at = chunk.at;
      if (await feed(chunk.bytes.slice(), chunk.at)) return;
    }
    if (begun.stop) endedInReplay = await send(begun.stop, []);
  };

  /** Chunk `args` of the recording in progress answered (`fed`) or refused. */
  const settle = (args, fed) => {
    const at = recording ? recording.inflight.findIndex((chunk) => chunk.args === args) : -1;
    if (at < 0) return;
    const [chunk] = recording.inflight.splice(at, 1);
    if (fed) {
      recording.fed.append(chunk.bytes);
      recording.at = chunk.at;
    }
  };

  /** The recording in progress ended as capture `index` (or with nothing). */
  const recorded = (index) => {
    const at = recording ? record.indexOf(recording.entry) : -1;
    if (at >= 0) record.splice(at, 1);
    recording = null;
    if (typeof index === 'number') keepRecording(index);
  };

  const sending = (name, args) => {
    if (name === 'liveRecord') {
      const begun = { args, fed: new FedBytes(), at: 0, inflight: [], stop: null };
      begun.entry = { label: 'the live recording in progress', run: replayRecording(begun) };
      record.push(begun.entry);
      recording = begun;
    } else if (name === 'liveFeed' && recording && !recording.stop) {
      recording.inflight.push({ args, bytes: args[0].slice(), at: args[1] });
    } else if ((name === 'liveStopRecording' || name === 'liveDisconnect') && recording) {
      recording.stop = name;
    }
  };

  const failed = (name, args) => {
    // A recording refused (no room, no stream) never began.
    if (name === 'liveRecord' && recording?.args === args) recorded(null);
    if (name === 'liveFeed') settle(args, false);
  };

  /** Keeps change `name` with `args`. */
  const keepChange = (name, args) => {
    if (name === 'setSetting') {
      // Set in a row: the same setting's last value stands for the earlier.
      for (let i = record.length - 1; i >= 0 && record[i].name === 'setSetting'; i--) {
        const earlier = record[i].setting;
        if (earlier === args[0] && (i === record.length - 1 || VIEW_SETTINGS.has(earlier))) {
          record.splice(i, 1);
          break;
        }
      }
    }
    const bytes = name === 'attachTruth';
    record.push({
      name,
      setting: name === 'setSetting' ? args[0] : undefined,
      label: name === 'addFile' ? args[0] : name === 'attachTruth' ? `the truth ${args[1]}` : name === 'setSetting' ? `the setting ${args[0]}=${args[1]}` : name,
      // A truth's bytes go as bytes again; a file (a Blob) the worker reads.
      args: async () => (bytes ? [args[0], args[1], new Uint8Array(await args[2].arrayBuffer())] : args),
    });
  };

  /** Keeps the live recording added at `index`: its text, name and role. */
  const keepRecording = (index) => {
    const text = Promise.all([send('captureName', [index]), send('textBlob', ['captureCsv', 'text/csv', index]), send('captures', [])]);
    const entry = { name: 'addFile', label: `the live recording ${index + 1}`, args: async () => (await text).slice(0, 2) };
    record.push(entry);
    // Read back as a file, its role is guessed again: it is set as recorded.
    record.push({ name: 'setRole', label: `the live recording's role`, args: async () => [index, (await text)[2][index].role] });
    text.then(([name]) => { entry.label = name; }, () => {});
  };

  const keep = (name, args, result) => {
    // A saved workspace opened replaces the whole workspace: what made the
    // one before is moot, but for the board's stream and a recording in
    // progress, which go on in it.
    if (name === 'addFile' && result?.kind === 'workspace') {
      const live = record.filter((entry) => entry.name === 'liveStart' || entry.name === 'liveDisconnect' || entry === recording?.entry);
      record.splice(0, record.length, ...live);
    }
    if (CHANGES.has(name)) keepChange(name, args);
    if (name === 'liveFeed') settle(args, true);
    if (RECORDINGS.has(name)) {
      // The recording in progress ended here: it is kept as its text.
      const ends = recording && (typeof result === 'number' || name !== 'liveFeed');
      if (ends) recorded(result);
      else if (typeof result === 'number') keepRecording(result);
    }
  };

  const replay = async (replace, trapped = null) => {
    trappedArgs = trapped;
    endedInReplay = undefined;
    const stoppedAgain = [];
    const skipped = new Set();
    let failed = [];
    for (let done = false; !done;) {
      done = true;
      failed = [];
      for (let i = 0; i < record.length; i++) {
        if (skipped.has(i)) continue;
        try {
          if (record[i].run) await record[i].run();
          else await send(record[i].name, await record[i].args());
        } catch (again) {
          if (again.trapped) {
            skipped.add(i);
            stoppedAgain.push(`${record[i].label} (it stopped the module again)`);
            replace();
            done = false;
            break;
          }
          failed.push(`${record[i].label} (${again.message})`);
        }
      }
    }
    for (const i of [...skipped].sort((a, b) => b - a)) record.splice(i, 1);
    // The recording made again ended, or could not be made again.
    if (recording && (endedInReplay !== undefined || !record.includes(recording.entry))) recorded(endedInReplay ?? null);
    return [...stoppedAgain, ...failed];
  };

  return { sending, keep, failed, replay };
}

/** `args` as a change keeps them: bytes, which sending hands over, copied. */
export function beforeSending(args) {
  return args.map((a) => (a instanceof Uint8Array ? new Blob([a]) : a));
}
